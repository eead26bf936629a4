#pragma once
// `mmt bench align`: the alignment strategies compared on the same turntable pairs of a synthetic
// scene, against the true platform motion.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"

namespace mmt::bench {

struct BenchAlignOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::string subject;  // default: the scene's first
  std::vector<std::string> strategies;  // default: every strategy
  int pairs = 10;  // pairs (t, t+1) from frame 0
  std::filesystem::path cache = "runs/cache";
  std::filesystem::path table;  // markdown table (and a CSV beside it); empty: none
  int threads = 0;
  bool progress = true;
};

// Per strategy, under "<strategy>.": rot_err_deg_mean, rot_err_deg_median, rot_err_deg_max,
// trans_err_mm_mean, ms_per_pair (median), iterations_mean, ambiguous_pairs. Every pair starts
// from no guess (identity) with the default starts, so the strategies see the same problem.
BenchReport BenchAlign(const BenchAlignOptions& options);

}  // namespace mmt::bench
