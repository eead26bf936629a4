#pragma once
// Accuracy against the synthetic world's truth: volumes, surface distances, motions.

#include <Eigen/Core>
#include <vector>

#include "mmt/core/rigid.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/raster/mesh.h"

namespace mmt::eval {

// Voxels of `like`'s geometry whose centres lie inside a closed mesh (scanline parity along x).
hull::OccupancyGrid Voxelize(const raster::TriangleMesh& mesh, const hull::OccupancyGrid& like);

// Points spread uniformly over a mesh's area (seeded), with the mesh's face of each.
std::vector<Eigen::Vector3f> SampleSurface(const raster::TriangleMesh& mesh, int count, unsigned seed = 1);

struct DistanceStats {
  double mean = 0, median = 0, p95 = 0, max = 0;
  int count = 0;
};

// Distance from each query point to the nearest target point (FLANN kd-tree).
std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& queries, const std::vector<Eigen::Vector3f>& targets);
DistanceStats Summarize(std::vector<float> distances);

// Rotation error (degrees) between two motions, and their displacement error at a point (metres).
double RotationErrorDeg(const Rigid3d& estimate, const Rigid3d& truth);
double DisplacementError(const Rigid3d& estimate, const Rigid3d& truth, const Eigen::Vector3d& at);

}  // namespace mmt::eval
