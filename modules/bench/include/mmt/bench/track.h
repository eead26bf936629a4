#pragma once
// `mmt bench track`: markerless motion capture of the scene's motions against the synthetic
// world's truth, with the true model and with the model `mmt model build` makes, clean and with
// the effects scene; the strategies side by side; sweeps of what accuracy costs in time
// (docs/tracking.md).

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/model/kinematic.h"
#include "mmt/track/track.h"

namespace mmt::bench {

struct BenchTrackOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::filesystem::path effects_scene;  // default: <scene>_effects.yaml; "none": no effects run
  std::vector<std::string> subjects = {"subject2", "subject3"};
  std::vector<std::string> motions = {"throw", "kungfu", "walk"};
  std::filesystem::path cache = "runs/cache";
  // Estimated models: <model_dir>/<scene name>/<subject>, built by mmt model build's code when
  // missing (or always with rebuild_models), then reused.
  std::filesystem::path model_dir = "runs/bench_model";
  bool rebuild_models = false;
  bool estimated = true;  // the estimated-model runs (clean and effects)
  model::BuildOptions build;
  track::TrackOptions track;
  int max_frames = -1;  // per motion (-1: all)
  // Every strategy on these motions (true model, clean).
  std::vector<std::string> compare_strategies;  // empty: all
  std::vector<std::string> compare_motions = {"throw"};
  // Sweeps on the first subject's first motion (true model, clean): iterations, the solver's step
  // tolerance, model points and image scale, one curve per strategy; CSV into sweep_dir, chart into sweep_dir/images.
  std::filesystem::path sweep_dir;
  std::vector<std::string> sweep_strategies = {"hierarchical", "all_at_once", "hierarchical_ceres"};
  std::vector<int> sweep_iterations = {2, 4, 12};
  // 0: every iteration taken, the default before 2026-12-24, drawn beside each strategy's default.
  std::vector<double> sweep_step_tolerances = {0, 0.003, 0.03};
  std::vector<int> sweep_points = {300, 600, 2400};
  std::vector<double> sweep_scales = {0.25, 0.5};
  int sweep_frames = 30;
  int threads = 0;
  bool progress = true;
};

// Metrics: mpjpe_mm and angle_err_deg (true model, clean), mpjpe_mm_estimated_model (estimated
// model, clean), mpjpe_mm_effects (estimated model, effects), lost_frames (all runs),
// ms_per_frame (median over the clean true-model runs: cues and fit, images loaded apart);
// per run "<subject>.<motion>.<run>.<key>"; per strategy "strategy.<name>.<key>".
BenchReport BenchTrack(const BenchTrackOptions& options);

}  // namespace mmt::bench
