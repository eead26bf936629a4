#pragma once
// Visual hulls in the VTK views: the exposed faces of the occupied voxels, coloured from the
// surface cloud when it has colours, and the rig's frusta.

#include <string>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/core/image.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/viz/offscreen.h"
#include "mmt/viz/scene.h"

namespace mmt::viz {

// Faces between occupied and empty voxels, two triangles each; coloured by the surface voxel they
// belong to when `surface` has colours for it (cameras saw it), else `color`.
MeshSet VoxelFaces(const hull::OccupancyGrid& grid, const hull::SurfaceCloud* surface,
                   const Eigen::Vector3d& color = Eigen::Vector3d(0.75, 0.75, 0.8));

struct HullView {
  Scene scene;
  ViewCamera camera;
};

// The hull, and the rig's frusta when `frusta_depth_m` > 0, seen from the direction of camera
// `from_camera` (raised a little), framing the hull's occupied box.
HullView BuildHullView(const hull::OccupancyGrid& grid, const hull::SurfaceCloud* surface, const capture::Rig& rig, int from_camera = 0,
                       double frusta_depth_m = 0.0);

// Every camera's image with the hull's reprojection over it (hull/coverage.h labels): covered
// silhouette in its own colours, uncovered silhouette in magenta and green stripes (they stand out
// on any image), spill blue, background dimmed; tiles of
// `tile_width` pixels in `columns` columns, each named.
RgbImage CoverageMosaic(const std::vector<Image8>& colors, const std::vector<Image8>& labels, const std::vector<std::string>& names, int columns = 4,
                        int tile_width = 320);

// A kinematic model: its voxels coloured by part (`part_colors`: one colour per surface point of
// `surface`, whose voxels index `grid`), the skeleton in the rest pose, joints as spheres and the
// hinge axes of elbows and knees as lines, seen from the front and a little to the side.
HullView BuildModelView(const hull::OccupancyGrid& grid, const hull::SurfaceCloud& surface,
                        const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& part_colors, const body::BodyModel& model);

// A surface mesh (already posed) with per-vertex colours, the skeleton in `pose` over it, a legend
// (lines split at '\n'), seen from the subject's front and a little to the side.
HullView BuildMeshView(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                       const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& colors, const body::BodyModel& model, const body::Pose& pose,
                       const std::string& legend);

// A colour map for values in [0, 1]: dark blue through teal and yellow-green to yellow
// (viridis-like, perceptually ordered), for weights.
Eigen::Matrix<uint8_t, 3, 1> WeightColor(double value);

}  // namespace mmt::viz
