#pragma once
// Colored Surface Points (Cheung, Baker, Kanade): for a silhouette-boundary pixel of camera k, the
// bounding edge is the part of its viewing ray inside every other camera's silhouette cone; the
// visual hull touches the true surface somewhere on it, and there the colours the other cameras
// see agree best. The CSP is the bounding-edge point of least colour variance across the cameras
// that see it (visibility from the hull's depth maps), with the mean of those colours.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/core/image.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::hull {

struct Csp {
  Eigen::Vector3f point = Eigen::Vector3f::Zero();
  Eigen::Matrix<uint8_t, 3, 1> color = Eigen::Matrix<uint8_t, 3, 1>::Zero();
  int camera = -1;  // whose boundary pixel it came from
  Eigen::Vector2f pixel = Eigen::Vector2f::Zero();
  float variance = 0;  // colour variance (8-bit levels squared) at the chosen point
  uint8_t views = 0;  // cameras whose colours were compared
  float edge_length = 0;  // length of the bounding edge (m)
};

struct CspOptions {
  int pixel_stride = 1;  // every n-th boundary pixel of each camera
  double coarse_step_m = 0.008;  // ray march that finds the bounding edge's intervals
  double fine_step_m = 0.001;  // sampling of the bounding edge for photo-consistency
  int min_views = 2;  // cameras besides the boundary camera that must see the point
  SilhouetteTest test = SilhouetteTest::kConservative;  // inside the other cones (visual_hull.h)
  double visibility_tolerance_m = 0.0;  // 0: 1.5 hull voxels
  int threads = 0;
};

struct CspStats {
  int boundary_pixels = 0;
  int bounding_edges = 0;  // non-empty
  int csps = 0;
  double ms = 0;
};

// `hull` is the visual hull of the same silhouettes (for the ray range and visibility); its surface
// and per-camera depth maps (SurfaceDepthMaps) are computed unless given.
std::vector<Csp> ComputeCsps(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks,
                             const std::vector<const Image8*>& colors, const OccupancyGrid& hull, const CspOptions& options = {},
                             CspStats* stats = nullptr, const std::vector<ImageF>* hull_depth = nullptr);

}  // namespace mmt::hull
