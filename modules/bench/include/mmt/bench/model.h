#pragma once
// `mmt bench model`: kinematic models (turntable shape plus joints from the exercises) of the
// scene's subjects against the synthetic world's truth, clean and with the effects scene, and a
// sweep of what accuracy costs in time (docs/kinematic_model.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/model/kinematic.h"

namespace mmt::bench {

struct BenchModelOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::filesystem::path effects_scene;  // default: paper_effects.yaml beside it; "none": no effects run
  std::vector<std::string> subjects = {"all"};
  std::filesystem::path cache = "runs/cache";  // synthesised captures (reused between runs)
  std::filesystem::path model_dir = "runs/bench_model";  // models built, <scene>/<subject>
  model::BuildOptions build;
  // Sweep on the first subject's left joints (shoulder, elbow, hip, knee): refined voxel size,
  // model points per frame and solver iterations; CSV into sweep_dir, chart into sweep_dir/images.
  std::filesystem::path sweep_dir;
  std::vector<double> sweep_voxels_m = {0.010, 0.0075};
  std::vector<int> sweep_points = {100, 400};
  std::vector<int> sweep_iterations = {6, 12};
  int threads = 0;
  bool progress = true;
};

// Metrics: joint_err_mm_mean and joint_err_mm_max (over every joint of every subject, clean),
// hinge_err_deg_mean, label_accuracy (mean over subjects), ms_total (model build, mean per subject);
// the same with the effects as <key>_effects; per subject "<subject>.<key>" and
// "<subject>.joint_err_mm.<joint>", with effects under "<subject>.effects.".
BenchReport BenchModel(const BenchModelOptions& options);

}  // namespace mmt::bench
