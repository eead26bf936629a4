#pragma once
// `mmt bench mesh`: surface meshes against the synthetic world's true surface, from the true
// occupancy (the true rest mesh voxelised) and from the models `mmt model build` makes; a sweep
// of target edge length and smoothing against distance and time (docs/mesh.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/mesh/surface.h"

namespace mmt::bench {

struct BenchMeshOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::vector<std::string> subjects = {"all"};
  std::filesystem::path cache = "runs/cache";
  std::filesystem::path model_dir = "runs/bench_model";  // estimated models, <scene>/<subject> (skipped when missing)
  double voxel_m = 0.005;  // the true occupancy's voxel
  mesh::SurfaceOptions surface;
  std::filesystem::path sweep_dir;  // empty: no sweep
  std::vector<double> sweep_edges_m = {0.006, 0.008, 0.015, 0.02};
  std::vector<int> sweep_smoothing = {3, 6};  // CGAL smooth_shape iterations
  std::vector<int> sweep_angle_area = {1, 3};  // CGAL angle_and_area_smoothing iterations (Ceres)
  std::vector<int> sweep_remesh = {2, 3, 5};  // isotropic remeshing iterations
  std::vector<double> sweep_pre_collapse = {0.0, 0.3};  // our collapse before remeshing (0: CGAL alone)
  std::vector<double> sweep_blur = {0.4, 0.8, 1.0};
  int threads = 0;
  bool progress = true;
};

// Metrics (from the true occupancy; pooled over subjects): dist_mm_mean, dist_mm_max,
// min_angle_ok_fraction (the worst subject), closed_manifold (1 when every mesh is),
// self_intersections (sum), bend_volume_change (the largest in size of the signed limb volume
// changes with an elbow or knee bent 90 degrees), ms_total (mean per subject); the same from the
// estimated models as <key>_estimated; per subject "<subject>.<key>". The three iso-surface
// extractors on the first subject's true occupancy, before remeshing (with the sweep): iso.<method>.ms,
// iso.<method>.faces, iso.<method>.dist_mm_mean / dist_mm_max, iso.<method>.closed_manifold,
// iso.<method>.degenerate_faces (area below 1e-12 m^2).
BenchReport BenchMesh(const BenchMeshOptions& options);

}  // namespace mmt::bench
