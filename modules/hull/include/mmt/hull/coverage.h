#pragma once
// How well a hull explains the silhouettes it was carved from: each pixel's ray is traversed
// through the occupancy grid (Amanatides-Woo); a silhouette pixel whose ray meets an occupied
// voxel is covered, a background pixel whose ray does is spill. A consistent calibration and
// segmentation cover every silhouette fully; what is left uncovered was carved away by another
// view (an error in that view's silhouette or calibration, or in this one's).

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/core/image.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::hull {

struct SilhouetteCoverage {
  std::string camera;
  int64_t silhouette_pixels = 0;
  int64_t covered = 0;  // silhouette pixels whose ray meets the hull
  int64_t spill = 0;  // background pixels whose ray meets the hull
  double coverage() const { return silhouette_pixels > 0 ? static_cast<double>(covered) / silhouette_pixels : NAN; }
  // Share of the hull's reprojection that falls outside the silhouette.
  double spill_fraction() const { return covered + spill > 0 ? static_cast<double>(spill) / (covered + spill) : 0.0; }
};

// Ray parameters [t0, t1] (t >= 0) inside an axis-aligned box; false when it misses.
bool ClipRayToBox(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double* t0,
                  double* t1);

// Whether the ray from `origin` along `direction` (unit) meets an occupied voxel.
bool RayHitsHull(const OccupancyGrid& grid, const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);

// Pixel classes of the optional per-camera label images.
enum CoverageLabel : uint8_t { kBackground = 0, kCovered = 1, kUncovered = 2, kSpill = 3 };

std::vector<SilhouetteCoverage> ReprojectionCoverage(const OccupancyGrid& grid, const std::vector<capture::Camera>& cameras,
                                                     const std::vector<const Image8*>& masks, int threads = 0, std::vector<Image8>* labels = nullptr);

}  // namespace mmt::hull
