#include "mmt/hull/coverage.h"

#include <algorithm>
#include <atomic>
#include <limits>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

namespace mmt::hull {

bool ClipRayToBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double* t0,
                  double* t1) {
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

bool RayHitsHull(const OccupancyGrid& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const Eigen::Vector3d lo = g.origin;
  const Eigen::Vector3d hi = g.origin + g.voxel * Eigen::Vector3d(g.nx, g.ny, g.nz);
  double t0, t1;
  if (!ClipRayToBox(o, d, lo, hi, &t0, &t1)) return false;
  // Voxel by voxel from the entry point.
  const Eigen::Vector3d p = (o + t0 * d - lo) / g.voxel;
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

std::vector<SilhouetteCoverage> ReprojectionCoverage(const OccupancyGrid& g, const std::vector<capture::Camera>& cameras,
                                                     const std::vector<const Image8*>& masks, int threads, std::vector<Image8>* labels) {
  if (cameras.size() != masks.size()) throw Error("coverage: one silhouette per camera");
  std::vector<SilhouetteCoverage> out(cameras.size());
  if (labels) labels->assign(cameras.size(), Image8());
  for (size_t k = 0; k < cameras.size(); ++k) {
    const capture::Camera& cam = cameras[k];
    const Image8& m = *masks[k];
    if (m.width != cam.width || m.height != cam.height) throw Error("coverage: silhouette " + std::to_string(k) + " does not match camera " + cam.name);
    std::atomic<int64_t> sil{0}, covered{0}, spill{0};
    Image8* lab = labels ? &(*labels)[k] : nullptr;
    if (lab) *lab = Image8(cam.width, cam.height, 1, kBackground);
    ParallelFor(cam.height, [&](int y) {
      int64_t s = 0, c = 0, sp = 0;
      for (int x = 0; x < cam.width; ++x) {
        const bool in = m.at(x, y) != 0;
        const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
        const bool hit = RayHitsHull(g, ray.origin, ray.direction);
        s += in;
        c += in && hit;
        sp += !in && hit;
        if (lab) lab->at(x, y) = in ? (hit ? kCovered : kUncovered) : (hit ? kSpill : kBackground);
      }
      sil += s;
      covered += c;
      spill += sp;
    }, threads);
    out[k].camera = cam.name;
    out[k].silhouette_pixels = sil;
    out[k].covered = covered;
    out[k].spill = spill;
  }
  return out;
}

}  // namespace mmt::hull
