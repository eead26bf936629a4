#include "mmt/hull/visual_hull.h"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <numeric>
#include <optional>

#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"

namespace mmt::hull {
namespace {

void AtomicSet(std::vector<uint64_t>& bits, size_t n) {
  std::atomic_ref<uint64_t>(bits[n >> 6]).fetch_or(uint64_t{1} << (n & 63), std::memory_order_relaxed);
}

enum class Verdict { kEmpty, kFull, kMixed, kNoInfo };

// One camera's silhouette probe with the summed-area table of the image it looks points up in.
struct CameraSilhouette {
  SilhouetteProbe probe;
  std::vector<uint32_t> sat;  // (w + 1) x (h + 1), sat[y][x] = foreground pixels above and left
  Eigen::Matrix<double, 3, 4> C;  // [R | t]: the corners' camera coordinates, through a lens

  CameraSilhouette(const capture::Camera& c, const Image8& m, SilhouetteTest test) : probe(c, m, test) {
    C.leftCols<3>() = c.cam_from_world.rotation;
    C.col(3) = c.cam_from_world.translation;
    const Image8& img = probe.mask();
    const int w = img.width, h = img.height;
    sat.assign(static_cast<size_t>(w + 1) * (h + 1), 0);
    for (int y = 0; y < h; ++y) {
      uint32_t row = 0;
      const uint8_t* in = &img.data[static_cast<size_t>(y) * w];
      const uint32_t* above = &sat[static_cast<size_t>(y) * (w + 1)];
      uint32_t* cur = &sat[static_cast<size_t>(y + 1) * (w + 1)];
      for (int x = 0; x < w; ++x) {
        row += in[x] != 0;
        cur[x + 1] = above[x + 1] + row;
      }
    }
  }
  uint32_t Foreground() const { return sat.back(); }
  uint32_t Sum(int x0, int y0, int x1, int y1) const {  // inclusive pixel ranges
    const int w = probe.mask().width + 1;
    return sat[static_cast<size_t>(y1 + 1) * w + x1 + 1] - sat[static_cast<size_t>(y0) * w + x1 + 1] - sat[static_cast<size_t>(y1 + 1) * w + x0] +
           sat[static_cast<size_t>(y0) * w + x0];
  }
  SilhouetteProbe::Sight PointSight(const Eigen::Vector3d& p) const { return probe.Test(p); }

  // Every point of the box looks up a pixel of the range its projection spans. Without lens
  // distortion that is the range of the projected corners (a box projects to the convex hull of
  // its corners). Through a lens, the corners' pinhole images (normalised coordinates) bound the
  // box's pinhole image by a rectangle R, and the box's image lies in D(R), whose outline is the
  // image of R's four edges through the lens: D at R's corners and at its edges' midpoints, the
  // range grown by twice the largest bend of an edge (how far the midpoint's image lies from the
  // middle of its ends' images). Eight distortions of 2D points instead of twenty projections of
  // the box's corners and edges through the lens.
  // `whole` is set when every point of the box lies in front of the camera and inside its image.
  Verdict Classify(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int64_t* projections, bool* whole) const {
    *whole = false;
    double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
    auto extend = [&](const Eigen::Vector2d& px) {
      u0 = std::min(u0, px.x());
      u1 = std::max(u1, px.x());
      v0 = std::min(v0, px.y());
      v1 = std::max(v1, px.y());
    };
    // The corners' homogeneous images from one product: h(lo + d) = h(lo) + M d, each corner
    // adding some of the box's three edge vectors; M = K [R | t] without a lens (pixels), [R | t]
    // with one (normalised coordinates).
    const bool lens = probe.distorted();
    const Eigen::Matrix<double, 3, 4>& M = lens ? C : probe.projection();
    const Eigen::Vector3d base = M.leftCols<3>() * lo + M.col(3);
    const Eigen::Vector3d ex = M.col(0) * (hi.x() - lo.x()), ey = M.col(1) * (hi.y() - lo.y()), ez = M.col(2) * (hi.z() - lo.z());
    int behind = 0;
    for (int c = 0; c < 8; ++c) {
      Eigen::Vector3d h = base;
      if (c & 1) h += ex;
      if (c & 2) h += ey;
      if (c & 4) h += ez;
      ++*projections;
      if (!(h.z() > 0)) {
        ++behind;
        continue;
      }
      extend(h.head<2>() / h.z());
    }
    if (behind == 8) return Verdict::kNoInfo;
    if (behind > 0) return Verdict::kMixed;
    double pad = 0.5;
    if (lens) {
      // (u0, v0)-(u1, v1) is R, in normalised coordinates; its corners in order around it.
      const capture::Camera& cam = probe.camera();
      const Eigen::Vector2d r[4] = {{u0, v0}, {u1, v0}, {u1, v1}, {u0, v1}};
      Eigen::Vector2d px[4];
      for (int c = 0; c < 4; ++c) px[c] = cam.PixelOf(cam.Distort(r[c]));
      u0 = v0 = 1e300;
      u1 = v1 = -1e300;
      double bend = 0;
      for (int c = 0; c < 4; ++c) {
        const int n = (c + 1) % 4;
        const Eigen::Vector2d mid = cam.PixelOf(cam.Distort(0.5 * (r[c] + r[n])));
        *projections += 2;
        extend(px[c]);
        extend(mid);
        bend = std::max(bend, (mid - 0.5 * (px[c] + px[n])).norm());
      }
      pad += 2.0 * bend;
    }
    const Image8& img = probe.mask();
    const int w = img.width, h = img.height;
    const int x0 = probe.PixelOf(u0 - pad), x1 = probe.PixelOf(u1 + pad), y0 = probe.PixelOf(v0 - pad), y1 = probe.PixelOf(v1 + pad);
    if (x1 < 0 || y1 < 0 || x0 >= w || y0 >= h) return Verdict::kNoInfo;
    const bool partial = x0 < 0 || y0 < 0 || x1 >= w || y1 >= h;
    *whole = !partial;
    const int cx0 = std::max(x0, 0), cy0 = std::max(y0, 0), cx1 = std::min(x1, w - 1), cy1 = std::min(y1, h - 1);
    const uint32_t fg = Sum(cx0, cy0, cx1, cy1);
    if (fg == 0) return partial ? Verdict::kMixed : Verdict::kEmpty;
    const uint32_t area = static_cast<uint32_t>(cx1 - cx0 + 1) * static_cast<uint32_t>(cy1 - cy0 + 1);
    if (fg == area) return Verdict::kFull;
    return Verdict::kMixed;
  }
};

// Cameras in a cell's active list carry this flag once counted among the cameras that see it.
constexpr int kSeen = 1 << 30;

struct Carver {
  OccupancyGrid* grid;
  const std::vector<CameraSilhouette>* tests;
  int allowed = 0;  // silhouettes a voxel may be outside of (HullOptions::max_miss_fraction)
  int min_views = 1;  // cameras that must see a voxel (HullOptions::min_views, at most the cameras used)
  std::atomic<int64_t> cells{0}, projections{0};  // totals, added once per top cell

  // A thread's counts of one top cell (per-cell atomic increments from both threads made two
  // threads slower than one: the counters' cache line went back and forth).
  struct Counts {
    int64_t cells = 0, projections = 0;
  };

  void Fill(int i0, int j0, int k0, int size) {
    const int i1 = std::min(i0 + size, grid->nx), j1 = std::min(j0 + size, grid->ny), k1 = std::min(k0 + size, grid->nz);
    for (int k = k0; k < k1; ++k) {
      for (int j = j0; j < j1; ++j) {
        for (int i = i0; i < i1; ++i) AtomicSet(grid->bits, grid->Index(i, j, k));
      }
    }
  }

  void Leaf(int i, int j, int k, int* active, int n, int misses, int seen, int64_t* proj) {
    if (i >= grid->nx || j >= grid->ny || k >= grid->nz) return;
    const Eigen::Vector3d c = grid->Center(i, j, k);
    for (int a = 0; a < n; ++a) {
      ++*proj;
      const SilhouetteProbe::Sight s = (*tests)[active[a] & ~kSeen].PointSight(c);
      if (s == SilhouetteProbe::Sight::kUnseen) continue;
      if (!(active[a] & kSeen)) ++seen;
      if (s == SilhouetteProbe::Sight::kOutside && ++misses > allowed) {
        std::swap(active[0], active[a]);  // the camera that carved it first for its neighbours
        return;
      }
    }
    if (seen >= min_views) AtomicSet(grid->bits, grid->Index(i, j, k));
  }

  // `active` holds the n cameras that may still carve inside this cell or whose sight of it is
  // undecided, `misses` the cameras whose silhouette the whole cell is outside of, `seen` the
  // cameras known to see all of it (those in `active` among them carry kSeen); `scratch` has room
  // for the active lists of every deeper level (no allocation per cell); `counts` are the thread's.
  // A camera that carves a cell or voxel away moves to the front of `active`, so its neighbours
  // (processed next, from the same list) try it first; the verdicts do not depend on the order.
  void Process(int i0, int j0, int k0, int size, int* active, int n, int misses, int seen, int* scratch, Counts* counts) {
    if (i0 >= grid->nx || j0 >= grid->ny || k0 >= grid->nz) return;
    int64_t proj = 0;
    ++counts->cells;
    if (size <= 2) {
      // Testing the (up to) eight voxel centres costs what classifying the cell would.
      for (int c = 0; c < (size == 2 ? 8 : 1); ++c) Leaf(i0 + (c & 1), j0 + ((c >> 1) & 1), k0 + ((c >> 2) & 1), active, n, misses, seen, &proj);
      counts->projections += proj;
      return;
    }
    const Eigen::Vector3d lo = grid->origin + grid->voxel * Eigen::Vector3d(i0, j0, k0);
    const Eigen::Vector3d hi =
        grid->origin + grid->voxel * Eigen::Vector3d(std::min(i0 + size, grid->nx), std::min(j0 + size, grid->ny), std::min(k0 + size, grid->nz));
    // Box of the voxel centres this cell holds (its tests only need to cover those).
    const Eigen::Vector3d clo = lo + Eigen::Vector3d::Constant(0.5 * grid->voxel);
    const Eigen::Vector3d chi = hi - Eigen::Vector3d::Constant(0.5 * grid->voxel);
    int* still = scratch;
    int m = 0, undecided = 0;  // undecided: cameras in `still` not yet known to see the whole cell
    for (int a = 0; a < n; ++a) {
      const int cam = active[a] & ~kSeen;
      bool whole = false;
      const Verdict v = (*tests)[cam].Classify(clo, chi, &proj, &whole);
      if (whole && !(active[a] & kSeen)) ++seen;
      if (v == Verdict::kEmpty && ++misses > allowed) {
        std::swap(active[0], active[a]);
        counts->projections += proj;
        return;
      }
      if (v == Verdict::kMixed) {
        still[m++] = whole ? (cam | kSeen) : active[a];
        if (!whole && !(active[a] & kSeen)) ++undecided;
      }
    }
    counts->projections += proj;
    if (seen + undecided < min_views) return;  // no voxel here is seen by enough cameras
    if (m == 0) {
      Fill(i0, j0, k0, size);
      return;
    }
    const int h = size / 2;
    for (int c = 0; c < 8; ++c) {
      Process(i0 + ((c & 1) ? h : 0), j0 + ((c & 2) ? h : 0), k0 + ((c & 4) ? h : 0), h, still, m, misses, seen, scratch + m, counts);
    }
  }
};

// "cam00, cam01 and cam02", at most eight names and a count of the rest.
std::string NameList(const std::vector<std::string>& names) {
  std::string out;
  const size_t shown = std::min<size_t>(names.size(), 8);
  for (size_t i = 0; i < shown; ++i) out += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  if (shown < names.size()) out += " and " + std::to_string(names.size() - shown) + " more";
  return out;
}

std::vector<CameraSilhouette> MakeTests(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks, const HullOptions& o,
                                        HullStats* stats) {
  if (cameras.size() != masks.size())
    throw Error("visual hull: " + std::to_string(cameras.size()) + " cameras but " + std::to_string(masks.size()) + " silhouettes");
  if (!(o.voxel_m > 0)) throw Error("visual hull: voxel size must be positive");
  if (!(o.volume.max.array() > o.volume.min.array()).all()) throw Error("visual hull: empty volume");
  for (size_t k = 0; k < cameras.size(); ++k) {
    if (!masks[k] || masks[k]->width != cameras[k].width || masks[k]->height != cameras[k].height || masks[k]->channels != 1) {
      throw Error("visual hull: silhouette " + std::to_string(k) + " does not match camera " + cameras[k].name + "'s image size");
    }
  }
  // Each camera's dilated silhouette and summed-area table, side by side (a tenth of a 256^3 carve
  // of eight views made one after another).
  std::vector<std::optional<CameraSilhouette>> made(cameras.size());
  ParallelFor(
      static_cast<int>(cameras.size()), [&](int k) { made[k].emplace(cameras[k], *masks[k], o.test); }, o.threads);
  std::vector<CameraSilhouette> tests;
  tests.reserve(cameras.size());
  std::vector<std::string> empty, full;
  for (size_t k = 0; k < cameras.size(); ++k) {
    CameraSilhouette& t = *made[k];
    const uint32_t pixels = static_cast<uint32_t>(masks[k]->width) * static_cast<uint32_t>(masks[k]->height);
    if (t.Foreground() == pixels) full.push_back(cameras[k].name);
    if (t.Foreground() == 0) empty.push_back(cameras[k].name);
    if (t.Foreground() == 0 && o.ignore_empty_silhouettes) {
      if (stats) {
        stats->cameras_ignored.push_back(static_cast<int>(k));
        stats->notes.push_back("camera " + cameras[k].name + ": empty silhouette, ignored");
      }
      continue;
    }
    tests.push_back(std::move(t));
  }
  // Silhouettes that say nothing would carve nothing away: a hull filling the whole box, silently.
  if (!full.empty()) {
    throw Error("visual hull: the silhouette of " + NameList(full) + " covers the whole image (a mask with no background is no silhouette)");
  }
  if (tests.empty() && !cameras.empty()) {
    throw Error("visual hull: the silhouettes of every camera (" + NameList(empty) + ") are empty: no subject to carve (masks all background?)");
  }
  return tests;
}

int AllowedMisses(const HullOptions& o, size_t cameras) {
  if (!(o.max_miss_fraction >= 0.0 && o.max_miss_fraction < 1.0)) throw Error("visual hull: max_miss_fraction must be in [0, 1)");
  return static_cast<int>(std::floor(o.max_miss_fraction * static_cast<double>(cameras)));
}

// HullOptions::min_views for the cameras used: at most their number (said in the notes when that
// lowers it).
int MinViews(const HullOptions& o, size_t cameras, HullStats* stats) {
  if (o.min_views < 0) throw Error("visual hull: min_views must not be negative");
  const int used = static_cast<int>(cameras);
  if (o.min_views > used && used > 0) {
    if (stats)
      stats->notes.push_back("min_views " + std::to_string(o.min_views) + " but " + std::to_string(used) +
                             " cameras used: a voxel needs all of them");
    return used;
  }
  return o.min_views;
}

OccupancyGrid EmptyGrid(const HullOptions& o) {
  const Eigen::Vector3d size = o.volume.max - o.volume.min;
  const int nx = std::max(1, static_cast<int>(std::lround(size.x() / o.voxel_m)));
  const int ny = std::max(1, static_cast<int>(std::lround(size.y() / o.voxel_m)));
  const int nz = std::max(1, static_cast<int>(std::lround(size.z() / o.voxel_m)));
  return OccupancyGrid(o.volume.min, o.voxel_m, nx, ny, nz);
}

}  // namespace

SilhouetteProbe::SilhouetteProbe(const capture::Camera& camera, const Image8& mask, SilhouetteTest test)
    : camera_(&camera), conservative_(test == SilhouetteTest::kConservative), distorted_(camera.HasDistortion()), mask_(&mask) {
  P_.leftCols<3>() = camera.K() * camera.cam_from_world.rotation;
  P_.col(3) = camera.K() * camera.cam_from_world.translation;
  if (conservative_) {
    const int w = mask.width, h = mask.height;
    dilated_ = Image8(w, h, 1, 0);
    for (int y = 0; y < h; ++y) {
      const uint8_t* a = &mask.data[static_cast<size_t>(y) * w];
      const uint8_t* b = &mask.data[static_cast<size_t>(std::min(y + 1, h - 1)) * w];
      uint8_t* out = &dilated_.data[static_cast<size_t>(y) * w];
      for (int x = 0; x + 1 < w; ++x) out[x] = a[x] | a[x + 1] | b[x] | b[x + 1];
      out[w - 1] = a[w - 1] | b[w - 1];
    }
  }
}

// Behind the camera or beyond its image: unconstrained.
bool SilhouetteProbe::Inside(const Eigen::Vector3d& p) const { return Test(p) != Sight::kOutside; }

OccupancyGrid::OccupancyGrid(const Eigen::Vector3d& o, double v, int x, int y, int z) : origin(o), voxel(v), nx(x), ny(y), nz(z) {
  const size_t n = static_cast<size_t>(x) * y * z;
  // 2^32 voxels (512 MB of bits; a 2 m box at 1.3 mm) is far beyond what a hull needs and what a
  // carve finishes in minutes: more is a voxel size or volume typed wrong.
  if (x < 1 || y < 1 || z < 1 || n > (size_t{1} << 32)) {
    throw Error("occupancy grid of " + std::to_string(x) + " x " + std::to_string(y) + " x " + std::to_string(z) +
                " voxels: more than 2^32 (a larger voxel or a smaller volume)");
  }
  bits.assign((n + 63) / 64, 0);
}

size_t OccupancyGrid::Count() const {
  size_t n = 0;
  for (uint64_t w : bits) n += std::popcount(w);
  return n;
}

OccupancyGrid CarveHull(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks, const HullOptions& o,
                        HullStats* stats) {
  Timer timer;
  HullStats local;
  HullStats& st = stats ? *stats : local;
  const std::vector<CameraSilhouette> tests = MakeTests(cameras, masks, o, &st);
  OccupancyGrid grid = EmptyGrid(o);
  Carver carver{&grid, &tests, AllowedMisses(o, tests.size()), MinViews(o, tests.size(), &st)};
  std::vector<int> all(tests.size());
  std::iota(all.begin(), all.end(), 0);
  int size = 1;
  while (size < std::max({grid.nx, grid.ny, grid.nz})) size *= 2;
  // Top cells handed to threads: split until there are enough to share.
  struct Cell {
    int i, j, k, size;
  };
  std::vector<Cell> cells = {{0, 0, 0, size}};
  while (cells.size() < 64 && cells.front().size > 4) {
    std::vector<Cell> next;
    for (const Cell& c : cells) {
      const int h = c.size / 2;
      for (int q = 0; q < 8; ++q) {
        const Cell d{c.i + ((q & 1) ? h : 0), c.j + ((q & 2) ? h : 0), c.k + ((q & 4) ? h : 0), h};
        if (d.i < grid.nx && d.j < grid.ny && d.k < grid.nz) next.push_back(d);
      }
    }
    cells = std::move(next);
  }
  int depth = 1;
  for (int sz = size; sz > 1; sz /= 2) ++depth;
  ParallelFor(
      static_cast<int>(cells.size()),
      [&](int n) {
        std::vector<int> scratch(all.size() * (depth + 1));
        std::vector<int> top = all;  // reordered as cameras carve (Process)
        Carver::Counts counts;
        carver.Process(cells[n].i, cells[n].j, cells[n].k, cells[n].size, top.data(), static_cast<int>(top.size()), 0, 0, scratch.data(), &counts);
        carver.cells += counts.cells;
        carver.projections += counts.projections;
      },
      o.threads);
  st.cells_visited = carver.cells;
  st.projections = carver.projections;
  st.ms = timer.ElapsedMs();
  return grid;
}

OccupancyGrid CarveHullDense(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks, const HullOptions& o,
                             HullStats* stats) {
  Timer timer;
  HullStats local;
  HullStats& st = stats ? *stats : local;
  const std::vector<CameraSilhouette> tests = MakeTests(cameras, masks, o, &st);
  OccupancyGrid grid = EmptyGrid(o);
  std::atomic<int64_t> projections{0};
  const int allowed = AllowedMisses(o, tests.size());
  const int min_views = MinViews(o, tests.size(), &st);
  ParallelFor(
      grid.nz,
      [&](int k) {
        int64_t proj = 0;
        for (int j = 0; j < grid.ny; ++j) {
          for (int i = 0; i < grid.nx; ++i) {
            const Eigen::Vector3d c = grid.Center(i, j, k);
            bool inside = true;
            int misses = 0, seen = 0;
            for (const CameraSilhouette& t : tests) {
              ++proj;
              const SilhouetteProbe::Sight s = t.PointSight(c);
              if (s == SilhouetteProbe::Sight::kUnseen) continue;
              ++seen;
              if (s == SilhouetteProbe::Sight::kOutside && ++misses > allowed) {
                inside = false;
                break;
              }
            }
            if (inside && seen >= min_views) AtomicSet(grid.bits, grid.Index(i, j, k));
          }
        }
        projections += proj;
      },
      o.threads);
  st.cells_visited = static_cast<int64_t>(grid.nx) * grid.ny * grid.nz;
  st.projections = projections;
  st.ms = timer.ElapsedMs();
  return grid;
}

HullVolume CommonFieldOfView(const std::vector<capture::Camera>& cameras, int min_views) {
  if (cameras.empty()) throw Error("common field of view: no cameras");
  const int need = std::clamp(min_views, 1, static_cast<int>(cameras.size()));
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (const auto& c : cameras) {
    lo = lo.cwiseMin(c.CenterInWorld());
    hi = hi.cwiseMax(c.CenterInWorld());
  }
  const double margin = std::max(2.0, (hi - lo).norm());
  Eigen::Vector3d box_lo = lo - Eigen::Vector3d::Constant(margin), box_hi = hi + Eigen::Vector3d::Constant(margin);
  box_lo.z() = 0.0;
  box_hi.z() = std::max(hi.z(), 0.0) + margin;
  // A lens's polynomial folds back far outside the image: a point counts as seen only within the
  // largest normalised radius of the image's border (plus a tenth).
  std::vector<double> r2_max(cameras.size(), 1e300);
  for (size_t k = 0; k < cameras.size(); ++k) {
    const auto& c = cameras[k];
    if (!c.HasDistortion()) continue;
    double r2 = 0;
    for (int s = 0; s <= 16; ++s) {
      const double f = s / 16.0;
      for (const Eigen::Vector2d& px : {Eigen::Vector2d(f * (c.width - 1), 0), Eigen::Vector2d(f * (c.width - 1), c.height - 1),
                                        Eigen::Vector2d(0, f * (c.height - 1)), Eigen::Vector2d(c.width - 1, f * (c.height - 1))}) {
        r2 = std::max(r2, c.Undistort(c.DistortedOf(px)).squaredNorm());
      }
    }
    r2_max[k] = 1.21 * r2;
  }
  auto seen_by = [&](const Eigen::Vector3d& p) {
    int n = 0;
    for (size_t k = 0; k < cameras.size(); ++k) {
      const auto& c = cameras[k];
      const Eigen::Vector3d q = c.cam_from_world.rotation * p + c.cam_from_world.translation;
      if (!(q.z() > 1e-6)) continue;
      if (q.head<2>().squaredNorm() / (q.z() * q.z()) > r2_max[k]) continue;
      Eigen::Vector2d px;
      if (c.Project(p, &px) && c.InImage(px)) ++n;
    }
    return n;
  };
  constexpr int kSamples = 48;
  const Eigen::Vector3d step = (box_hi - box_lo) / kSamples;
  std::vector<Eigen::Vector3d> found_lo(kSamples, Eigen::Vector3d::Constant(1e300)), found_hi(kSamples, Eigen::Vector3d::Constant(-1e300));
  ParallelFor(kSamples, [&](int k) {
    for (int j = 0; j < kSamples; ++j) {
      for (int i = 0; i < kSamples; ++i) {
        const Eigen::Vector3d p = box_lo + step.cwiseProduct(Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
        if (seen_by(p) < need) continue;
        found_lo[k] = found_lo[k].cwiseMin(p);
        found_hi[k] = found_hi[k].cwiseMax(p);
      }
    }
  });
  Eigen::Vector3d flo = Eigen::Vector3d::Constant(1e300), fhi = Eigen::Vector3d::Constant(-1e300);
  for (int k = 0; k < kSamples; ++k) {
    flo = flo.cwiseMin(found_lo[k]);
    fhi = fhi.cwiseMax(found_hi[k]);
  }
  if (!(fhi.array() >= flo.array()).all()) {
    throw Error("common field of view: no point above the floor near the cameras is seen by " + std::to_string(need) + " of the " +
                std::to_string(cameras.size()) + " cameras (do they look at one place? is the world Z up with the floor at z = 0?)");
  }
  HullVolume v;
  v.min = (flo - step).cwiseMax(box_lo);
  v.max = (fhi + step).cwiseMin(box_hi);
  v.min.z() = 0.0;
  return v;
}

double Iou(const OccupancyGrid& a, const OccupancyGrid& b) {
  if (a.nx != b.nx || a.ny != b.ny || a.nz != b.nz) throw Error("IoU of grids of different sizes");
  size_t inter = 0, uni = 0;
  for (size_t w = 0; w < a.bits.size(); ++w) {
    inter += std::popcount(a.bits[w] & b.bits[w]);
    uni += std::popcount(a.bits[w] | b.bits[w]);
  }
  return uni ? static_cast<double>(inter) / uni : 1.0;
}

HullVolume CaptureVolume(const capture::CaptureFolder& capture, int min_views, bool* from_field_of_view) {
  if (from_field_of_view) *from_field_of_view = !capture.has_volume();
  if (!capture.has_volume()) return CommonFieldOfView(capture.rig().cameras, min_views);
  HullVolume v;
  v.min = capture.volume_min();
  v.max = capture.volume_max();
  return v;
}

}  // namespace mmt::hull
