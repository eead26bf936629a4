#include "mmt/bench/segment.h"

#include <cstdio>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/ingest/segment.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"

namespace mmt::bench {
namespace fs = std::filesystem;

BenchReport BenchSegment(const BenchSegmentOptions& o) {
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("segment") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  if (!scene.effects.background) {
    throw InputError(scene_path.string(), 0, "effects.background", "bench segment needs the busy studio with clean plates (effects: background)");
  }
  const synth::SequenceSpec& seq = scene.sequences.front();
  if (seq.type == "turntable")
    throw InputError(scene_path.string(), 0, "sequences", "bench segment scores the first sequence, which must not be a turntable");
  const std::string subject = scene.subjects.front().name;
  std::vector<ingest::SegmentMethod> methods;
  if (o.methods.empty()) {
    for (const auto& m : ingest::SegmentMethods()) methods.push_back(m.method);
  } else {
    for (const auto& m : o.methods) methods.push_back(ingest::ParseSegmentMethod(m, "--methods"));
  }
  const fs::path cap_dir = pipeline::SyntheticCapture(scene, subject, {seq.name}, o.cache, o.threads, o.progress);
  const capture::CaptureFolder cap(cap_dir);
  const int frames = o.frames > 0 ? std::min(o.frames, seq.frames) : seq.frames;
  const int cams = cap.rig().size();

  struct Score {
    std::vector<double> iou_per_cam, ms_per_cam;
  };
  std::vector<Score> scores(methods.size(), Score{std::vector<double>(cams, 0.0), std::vector<double>(cams, 0.0)});
  std::vector<double> synth_iou(cams, 0.0);
  Progress progress("bench segment", static_cast<int64_t>(cams));
  if (!o.progress) progress.Finish();
  const ingest::SegmentOptions defaults;
  ParallelFor(
      cams,
      [&](int k) {
        const std::string& name = cap.rig()[k].name;
        std::vector<Image8> color, truth;
        for (int f = 0; f < seq.frames; ++f) color.push_back(capture::ReadColorImage(capture::ColorPath(cap_dir, seq.name, name, f)));
        for (int f = 0; f < frames; ++f) {
          truth.push_back(capture::ReadMaskImage(synth::TruthSequenceDir(cap_dir, seq.name) / name / "mask" / (capture::FrameName(f) + ".png")));
          synth_iou[k] += ingest::MaskIou(capture::ReadMaskImage(capture::MaskPath(cap_dir, seq.name, name, f)), truth[f]) / frames;
        }
        const Image8 plate = capture::ReadColorImage(ingest::DefaultPlatesDir(cap_dir, seq.name) / (name + ".png"));
        for (size_t m = 0; m < methods.size(); ++m) {
          ingest::SegmentOptions so = defaults;
          so.method = methods[m];
          Timer t;
          std::vector<Image8> masks;
          ingest::SegmentCamera(
              seq.frames, frames, [&](int f) -> const Image8& { return color[f]; }, &plate, so, nullptr,
              [&](int, const Image8& mask) { masks.push_back(mask); });
          scores[m].ms_per_cam[k] = t.ElapsedMs() / frames;
          double iou = 0;
          for (int f = 0; f < frames; ++f) iou += ingest::MaskIou(masks[f], truth[f]);
          scores[m].iou_per_cam[k] = iou / frames;
        }
        if (o.progress) progress.Advance();
      },
      o.threads);
  progress.Finish();

  BenchReport rep;
  rep.stage = "segment";
  rep.scene = scene_path.string();
  rep.SetConfig("subject", subject);
  rep.SetConfig("sequence", seq.name);
  rep.SetConfig("frames", static_cast<int64_t>(frames));
  rep.SetConfig("cameras", static_cast<int64_t>(cams));
  rep.SetConfig("width", static_cast<int64_t>(cap.rig()[0].width));
  rep.SetConfig("height", static_cast<int64_t>(cap.rig()[0].height));
  rep.SetConfig("noise_sigma", defaults.distance.noise_sigma);
  rep.SetConfig("low", defaults.distance.low);
  rep.SetConfig("high", defaults.distance.high);
  rep.SetConfig("shadow_min", defaults.distance.shadow_min);
  for (size_t m = 0; m < methods.size(); ++m) {
    const std::string name(ingest::SegmentMethodName(methods[m]));
    const std::string suffix = methods[m] == ingest::SegmentMethod::kCleanPlate ? "" : "_" + name;
    double mean = 0, lo = 1;
    for (int k = 0; k < cams; ++k) {
      mean += scores[m].iou_per_cam[k] / cams;
      lo = std::min(lo, scores[m].iou_per_cam[k]);
    }
    rep.SetMetric("mask_iou" + suffix, mean);
    rep.SetMetric("mask_iou_min" + suffix, lo);
    for (int k = 0; k < cams; ++k) rep.SetMetric("mask_iou" + suffix + "." + cap.rig()[k].name, scores[m].iou_per_cam[k]);
    rep.SetMetric("ms_per_view" + suffix, Median(scores[m].ms_per_cam));
  }
  double synth = 0;
  for (double v : synth_iou) synth += v / cams;
  rep.SetMetric("mask_iou_synth", synth);
  return rep;
}

}  // namespace mmt::bench
