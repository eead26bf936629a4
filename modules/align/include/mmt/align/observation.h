#pragma once
// What rigid alignment sees of one frame: silhouettes and their distance transforms, colour
// images, the visual hull, its surface voxels and depth maps, and the Colored Surface Points.

#include <vector>

#include "mmt/capture/capture_folder.h"
#include "mmt/hull/csp.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::align {

struct ObserveOptions {
  hull::HullOptions hull;  // volume and voxel size of the per-frame hull
  hull::CspOptions csp;
  bool csps = true;  // compute CSPs (the silhouette and colour strategies need them)
};

struct FrameObservation {
  std::vector<capture::Camera> cameras;
  std::vector<Image8> masks, colors;
  std::vector<ImageF> distance;  // per camera: 0 inside the silhouette, else pixels to it
  hull::OccupancyGrid hull;
  hull::SurfaceCloud surface;  // surface voxels with outward normals and colours
  std::vector<ImageF> depth;  // the hull's depth per camera (visibility)
  std::vector<hull::Csp> csps;
  double ms_hull = 0, ms_surface = 0, ms_csp = 0, ms_distance = 0;
};

FrameObservation Observe(const std::vector<capture::Camera>& cameras, capture::FrameImages images, const ObserveOptions& options);

// Distance to the nearest silhouette pixel (0 on it), in pixels: the exact Euclidean transform,
// equal to the bit to OpenCV's DIST_MASK_PRECISE (sqrt(1e15) everywhere when the mask is empty).
ImageF SilhouetteDistance(const Image8& mask);

}  // namespace mmt::align
