#pragma once
// `mmt bench synth`: throughput of the synthetic world, and the proof that effects a scene does
// not name cost nothing.

#include <filesystem>

#include "mmt/core/report.h"

namespace mmt::bench {

struct BenchSynthOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  int frames = 10;  // frames of the first sequence, each rendered by every camera
  int repeats = 5;  // passes over the frames; timings are medians over every frame of
                    // every pass, pipeline and bare renderer alternating frame by frame
  int threads = 0;
  int sensor_cameras = 2;  // views of the sensor sweep (0: none)
};

// Metrics: frames_per_s (all K views of a frame: colour, mask, depth, labels, in memory, with the
// scene's effects), effects_unnamed_overhead (the scene without effects through the full pipeline,
// divided by the bare renderer on the same frames, same run), frames_per_s_bare, cameras, width,
// height, faces, write_ms_per_frame (PNG encoding and writing of one frame's outputs, median),
// frames_per_s_written (frames made by `mmt synth` with their files written: the scene's effects,
// the render and the writing, from the medians over the bench's frames). The sensor
// sweep (synth/sensor.h): sensor_psnr_db_<s> for s = point4, ss1, ss2, ss4, ss8 (the point-sample
// camera and the area sensor at that supersample, the scene's point spread, against supersample 16
// inside the body, mean over sensor_cameras views of the first frame) and sensor_ms_per_view_<s>
// (the render alone, median).
BenchReport BenchSynth(const BenchSynthOptions& options);

}  // namespace mmt::bench
