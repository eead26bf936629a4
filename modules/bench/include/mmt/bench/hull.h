#pragma once
// `mmt bench hull`: visual hulls and shape from silhouette across time against the synthetic
// world's truth, and what their accuracy costs in time.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"
#include "mmt/model/turntable.h"

namespace mmt::bench {

struct BenchHullOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::vector<std::string> subjects;  // default: the scene's first; {"all"}: every subject
  std::string strategy = "csp";
  double refined_miss_fraction = 0.0;  // model::TurntableOptions::refined_miss_fraction
  int points = model::TurntableOptions::kDefaultPoints;  // points each turntable pair's alignment uses per direction
  std::filesystem::path cache = "runs/cache";  // synthesised captures (reused between runs)
  int repeats = 7;  // hull timings: medians over this many runs, octree and dense alternating
  // Sweeps on the first subject: voxel size of one frame's hull (time, IoU, surface distance) and
  // CSP count (time and rotation error of pairs aligned from no guess), written as CSV and VTK
  // charts (PNG, needs an X display) into sweep_dir and sweep_dir/images. Empty: no sweeps.
  std::filesystem::path sweep_dir;
  std::vector<double> sweep_voxels_m = {0.020, 0.010, 0.0078125, 0.005, 0.0025};
  int sweep_pairs = 8;
  // "true": the capture's rig. "calibrated": first the turntable figures on the capture's rig, then
  // on the rig mmt calibrates for the same cameras from calibration_scene's board sequence (mmt bench
  // calibrate's, default calibration.yaml); the metrics are the calibrated rig's, with true_rig.<key>
  // and moved.<key> (calibrated minus true) beside them, and the calibration's own errors.
  std::string rig = "true";
  std::filesystem::path calibration_scene;
  int threads = 0;
  bool progress = true;
};

// Metrics for the first subject (names of issue 4): rot_err_deg_mean, rot_err_deg_max,
// loop_drift_deg, trans_err_mm_mean, hull_iou, refined_iou, refined_dist_mm_mean,
// refined_dist_mm_p95 (over the part of the true surface silhouettes can see), hull_ms, dense_ms
// (frame 0, all cameras, the 2 m cube at 256^3, octree and plain dense grid in the same run), and
// more (rot_err_deg_chain_mean, loop_drift_mm, refined_dist_mm_mean_all, refined_dist_mm_p95_all,
// visible_fraction, ambiguous_pairs, dense_over_hull). With several subjects each one's figures are
// repeated under "<subject>.<key>".
BenchReport BenchHull(const BenchHullOptions& options);

}  // namespace mmt::bench
