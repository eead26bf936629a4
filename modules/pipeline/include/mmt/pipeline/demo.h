#pragma once
// The main job on the built-in synthetic default. It grows with the pipeline; today it generates
// the paper-setting scene (three subjects, eight cameras at 640x480, turntable, exercises, throw,
// kung fu), renders a VTK snapshot of a capture folder, puts the subjects side by side from two
// cameras, writes a video of one sequence, checks the true motion's BVH round trip, models the
// first subject's turntable (SFSAT, loop closure, refined hull, accuracy against truth), and writes a
// report (report.md, demo.json) with every figure and timing. Every file lands in one run folder
// with the configuration that produced it (config.json).

#include <filesystem>
#include <string>

#include "mmt/core/report.h"

namespace mmt::pipeline {

struct DemoOptions {
  std::filesystem::path out_dir = "runs/demo";
  std::filesystem::path scene;   // default: datasets_synthetic/scenes/paper.yaml (quick: quick.yaml)
  bool quick = false;            // the quick scene, for tests
  bool render = true;            // VTK snapshot (needs an X display: xvfb-run -a)
  int threads = 0;

  void Check() const;            // throws mmt::Error naming the field
};

struct DemoResult {
  BenchReport report;            // stage "demo"; metrics include ok, views, bvh_roundtrip_err_m
  std::filesystem::path report_md;
};

DemoResult RunDemo(const DemoOptions& options);

}  // namespace mmt::pipeline
