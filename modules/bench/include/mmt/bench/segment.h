#pragma once
// `mmt bench segment`: silhouettes from the background against the synthetic world's exact masks,
// for every method of ingest/segment.h, in the busy studio with shadows and noise.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/core/report.h"

namespace mmt::bench {

struct BenchSegmentOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/segment.yaml (needs the background effect)
  std::vector<std::string> methods;  // default: every method
  int frames = 0;  // frames of the first sequence scored (0: all); learned models see them all
  std::filesystem::path cache = "runs/cache";
  int threads = 0;
  bool progress = true;
};

// Metrics per method M (clean_plate without a suffix, others with _M): mask_iou (mean over every
// camera's frames), mask_iou.<camera>, mask_iou_min (the worst camera), ms_per_view (one thread:
// learning the background and classifying, over the views); mask_iou_synth: the synthetic world's
// own background subtraction (the masks it writes) for reference.
BenchReport BenchSegment(const BenchSegmentOptions& options);

}  // namespace mmt::bench
