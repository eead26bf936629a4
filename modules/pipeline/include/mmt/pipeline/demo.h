#pragma once
// The main job on the built-in synthetic default. It grows with the pipeline: today it builds the
// studio rig and the default subject, exercises every joint, writes the motion as BVH, reads it
// back onto the model, and renders the skeleton in the rig (snapshot PNG and MP4 video); a report
// (report.md, demo.json) gives every figure and timing. Every file lands in one run folder
// together with the configuration that produced it (config.json).

#include <filesystem>
#include <string>

#include "mmt/core/report.h"

namespace mmt::pipeline {

struct DemoOptions {
  std::filesystem::path out_dir = "runs/demo";
  bool quick = false;          // small preset for tests: fewer frames, smaller video
  int frames_per_joint = 30;   // exercise length per joint (quick: 8)
  double fps = 30.0;
  bool render = true;          // snapshot and video through VTK (needs an X display: xvfb-run -a)
  int video_width = 960;       // quick: 320
  int video_height = 720;      // quick: 240

  void Check() const;          // throws mmt::Error naming the field
};

struct DemoResult {
  BenchReport report;            // stage "demo"; metrics include ok, bvh_roundtrip_err_m
  std::filesystem::path report_md;
};

DemoResult RunDemo(const DemoOptions& options);

}  // namespace mmt::pipeline
