#pragma once
// The main job on the built-in synthetic default (mmt demo): the paper-setting scene (three
// subjects, eight cameras at 640x480; turntable, an exercise per joint, throw, kung fu) generated;
// a kinematic model of every subject (shape from silhouette across time, joints from the
// exercises) with its accuracy against the truth; meshes of the subjects rendered; subject 2's
// throw and subject 3's kung fu tracked with their own models; subject 1 rendered throwing and
// subject 2 doing kung fu (mmt transfer: foot skate measured and removed, rig camera 0 and an
// orbiting camera, videos beside the performer); report.md and demo.json with every stage's
// figures and timings. Every file lands in one run folder with the configuration that produced
// it (config.json, scene.yaml). The quick preset (demo_quick.yaml, one subject) transfers the subject's
// own motions onto itself, for tests.

#include <filesystem>
#include <string>

#include "mmt/core/report.h"
#include "mmt/model/kinematic.h"

namespace mmt::pipeline {

// The model build of the quick presets (mmt demo --quick, bench all --quick, notebook 004):
// 12-frame exercises searched 80 degrees a frame, one segmentation round, fewer points and solver
// iterations, an 8 mm refined hull, 400 points (not 800) in each turntable pair's alignment.
model::BuildOptions QuickModelOptions();

struct DemoOptions {
  std::filesystem::path out_dir = "runs/demo";
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/demo.yaml (quick: demo_quick.yaml)
  bool quick = false;  // the quick scene, for tests
  bool render = true;  // VTK snapshot (needs an X display: xvfb-run -a)
  int threads = 0;

  void Check() const;  // throws mmt::Error naming the field
};

struct DemoResult {
  BenchReport report;  // stage "demo"; metrics: ok, minutes_total, mpjpe_mm, psnr_db, foot_skate_mm_s,
                       // foot_skate_mm_s_retargeted, per-stage figures
  std::filesystem::path report_md;
};

DemoResult RunDemo(const DemoOptions& options);

}  // namespace mmt::pipeline
