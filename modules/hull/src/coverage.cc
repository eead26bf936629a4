#include "mmt/hull/coverage.h"

#include <algorithm>
#include <atomic>
#include <limits>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

namespace mmt::hull {

bool ClipRayToBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double* t0, double* t1) {
  double a = 0, b = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    double u = (lo[k] - o[k]) / d[k], w = (hi[k] - o[k]) / d[k];
    if (u > w) std::swap(u, w);
    a = std::max(a, u);
    b = std::min(b, w);
  }
  *t0 = a;
  *t1 = b;
  return a < b;
}

namespace {

// [lo, hi] lies on voxel boundaries inside the grid.
bool Traverse(const OccupancyGrid& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  double t0, t1;
  if (!ClipRayToBox(o, d, lo, hi, &t0, &t1)) return false;
  // Voxel by voxel (grid indices) from the entry point into [lo, hi] until the exit at t1.
  const Eigen::Vector3d p = (o + t0 * d - g.origin) / g.voxel;
  int idx[3], step[3], dims[3] = {g.nx, g.ny, g.nz};
  double next[3], delta[3];
  for (int a = 0; a < 3; ++a) {
    idx[a] = std::clamp(static_cast<int>(std::floor(p[a])), 0, dims[a] - 1);
    if (d[a] > 0) {
      step[a] = 1;
      delta[a] = g.voxel / d[a];
      next[a] = t0 + (idx[a] + 1 - p[a]) * delta[a];
    } else if (d[a] < 0) {
      step[a] = -1;
      delta[a] = -g.voxel / d[a];
      next[a] = t0 + (p[a] - idx[a]) * delta[a];
    } else {
      step[a] = 0;
      delta[a] = next[a] = std::numeric_limits<double>::infinity();
    }
  }
  while (true) {
    if (g.Get(idx[0], idx[1], idx[2])) return true;
    const int a = next[0] < next[1] ? (next[0] < next[2] ? 0 : 2) : (next[1] < next[2] ? 1 : 2);
    if (next[a] > t1) return false;
    idx[a] += step[a];
    if (idx[a] < 0 || idx[a] >= dims[a]) return false;
    next[a] += delta[a];
  }
}

// Corners of the box of occupied voxels (false for an empty grid).
bool OccupiedBox(const OccupancyGrid& g, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  Eigen::Vector3i a(g.nx, g.ny, g.nz), b(-1, -1, -1);
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t n = g.Index(i, j, k);
        if (g.bits[n >> 6] == 0) {
          i += 63 - static_cast<int>(n & 63);
          continue;
        }
        if (!g.Get(i, j, k)) continue;
        a = a.cwiseMin(Eigen::Vector3i(i, j, k));
        b = b.cwiseMax(Eigen::Vector3i(i, j, k));
      }
    }
  }
  if (b.x() < 0) return false;
  *lo = g.origin + g.voxel * a.cast<double>();
  *hi = g.origin + g.voxel * (b + Eigen::Vector3i::Ones()).cast<double>();
  return true;
}

}  // namespace

bool RayHitsHull(const OccupancyGrid& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  return Traverse(g, o, d, g.origin, g.origin + g.voxel * Eigen::Vector3d(g.nx, g.ny, g.nz));
}

std::vector<SilhouetteCoverage> ReprojectionCoverage(const OccupancyGrid& g, const std::vector<capture::Camera>& cameras,
                                                     const std::vector<const Image8*>& masks, int threads, std::vector<Image8>* labels) {
  if (cameras.size() != masks.size()) {
    throw Error("coverage: " + std::to_string(cameras.size()) + " cameras but " + std::to_string(masks.size()) + " silhouettes");
  }
  std::vector<SilhouetteCoverage> out(cameras.size());
  if (labels) labels->assign(cameras.size(), Image8());
  // Rays only need to cross the box of occupied voxels.
  Eigen::Vector3d lo, hi;
  const bool any = OccupiedBox(g, &lo, &hi);
  for (size_t k = 0; k < cameras.size(); ++k) {
    const capture::Camera& cam = cameras[k];
    if (!masks[k] || masks[k]->width != cam.width || masks[k]->height != cam.height) {
      throw Error("coverage: the silhouette of camera " + cam.name + " does not match its image size");
    }
    const Image8& m = *masks[k];
    std::atomic<int64_t> sil{0}, covered{0}, spill{0};
    Image8* lab = labels ? &(*labels)[k] : nullptr;
    if (lab) *lab = Image8(cam.width, cam.height, 1, kBackground);
    ParallelFor(
        cam.height,
        [&](int y) {
          int64_t s = 0, c = 0, sp = 0;
          for (int x = 0; x < cam.width; ++x) {
            const bool in = m.at(x, y) != 0;
            const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
            const bool hit = any && Traverse(g, ray.origin, ray.direction, lo, hi);
            s += in;
            c += in && hit;
            sp += !in && hit;
            if (lab) lab->at(x, y) = in ? (hit ? kCovered : kUncovered) : (hit ? kSpill : kBackground);
          }
          sil += s;
          covered += c;
          spill += sp;
        },
        threads);
    out[k].camera = cam.name;
    out[k].silhouette_pixels = sil;
    out[k].covered = covered;
    out[k].spill = spill;
  }
  return out;
}

}  // namespace mmt::hull
