#pragma once
// `mmt bench motion`: what reading, retargeting and forward kinematics of motion files cost.

#include <filesystem>

#include "mmt/core/report.h"

namespace mmt::bench {

struct BenchMotionOptions {
  std::filesystem::path file;  // BVH or AMC; empty = the built-in exercise motion (written to a temp BVH)
  std::filesystem::path asf;  // for AMC
  int repeats = 5;  // timings are medians over repeats
  std::filesystem::path scene;  // its first subject's model receives the motion (default: paper.yaml)
};

// Metrics: frames, joints, read_mb_per_s, retarget_us_per_frame, fk_us_per_pose,
// hinge_residual_deg_mean; timings_ms: read, retarget, fk (medians).
BenchReport BenchMotion(const BenchMotionOptions& options);

}  // namespace mmt::bench
