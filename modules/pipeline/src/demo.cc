#include "mmt/pipeline/demo.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/retarget.h"
#include "mmt/eval/turntable_eval.h"
#include "mmt/model/turntable.h"
#include "mmt/pipeline/bench_synth.h"
#include "mmt/synth/synthesize.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"
#include "mmt/viz/video.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

void DemoOptions::Check() const {
  if (out_dir.empty()) throw Error("demo options: out_dir: empty");
}

namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

void WritePngAtomic(const fs::path& path, const cv::Mat& bgr) {
  AtomicOutputFile out(path);
  if (!cv::imwrite(out.temp_path().string(), bgr)) throw Error(path.string() + ": cannot write");
  out.Commit();
}

}  // namespace

DemoResult RunDemo(const DemoOptions& in) {
  DemoOptions o = in;
  o.Check();
  if (o.scene.empty()) o.scene = synth::DefaultScenePath(o.quick ? "quick" : "paper");
  fs::create_directories(o.out_dir);
  Timer total;
  const synth::Scene scene = synth::LoadScene(o.scene);

  BenchReport rep;
  rep.stage = "demo";
  rep.scene = o.scene.string();
  rep.SetConfig("quick", o.quick);
  rep.SetConfig("render", o.render);
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  rep.SetConfig("version", VersionString());
  {
    nlohmann::ordered_json cfg;
    cfg["command"] = "mmt demo";
    cfg["scene"] = o.scene.string();
    for (const auto& [k, v] : rep.config) std::visit([&](const auto& x) { cfg[k] = x; }, v);
    WriteFileAtomic(o.out_dir / "config.json", cfg.dump(2) + "\n");
    WriteFileAtomic(o.out_dir / "scene.yaml", scene.text);
  }
  std::vector<std::string> files = {"config.json", "scene.yaml"};

  // 1. The synthetic capture: every subject, sequence and camera.
  Timer t;
  synth::SynthOptions so;
  so.out = o.out_dir / "captures";
  so.threads = o.threads;
  const synth::SynthStats st = synth::Synthesize(scene, so);
  rep.SetMetric("subjects", st.subjects);
  rep.SetMetric("sequences", st.sequences);
  rep.SetMetric("frames", st.frames);
  rep.SetMetric("views", st.views + st.views_skipped);
  rep.SetTiming("synth", t.ElapsedMs());
  rep.SetTiming("synth_subjects", st.ms_subjects);
  rep.SetTiming("synth_render", st.ms_render);
  rep.SetTiming("synth_write", st.ms_write);
  files.push_back("captures/");

  // 2. Each subject (columns) from two cameras (rows), turntable frame 0 or the first sequence's,
  //    cropped to the middle half of the image where the subject stands.
  t.Reset();
  const synth::SequenceSpec& first = scene.sequences.front();
  const int cam_b = scene.rig.num_cameras > 2 ? scene.rig.num_cameras / 4 : scene.rig.num_cameras - 1;
  std::vector<cv::Mat> rows;
  for (int k : {0, cam_b}) {
    std::vector<cv::Mat> tiles;
    for (const synth::SubjectSpec& s : scene.subjects) {
      char cam[16];
      std::snprintf(cam, sizeof(cam), "cam%02d", k);
      cv::Mat img = cv::imread(capture::ColorPath(so.out / s.name, first.name, cam, 0).string());
      if (img.empty()) throw Error("demo: missing rendered image of " + s.name);
      img = img(cv::Rect(img.cols / 4, 0, img.cols / 2, img.rows)).clone();
      cv::putText(img, s.name + " " + cam, cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.25 + 0.35 * img.cols / 320.0,
                  cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
      tiles.push_back(img);
    }
    cv::Mat row;
    cv::hconcat(tiles, row);
    rows.push_back(row);
  }
  cv::Mat subjects;
  cv::vconcat(rows, subjects);
  WritePngAtomic(o.out_dir / "subjects.png", subjects);
  files.push_back("subjects.png");

  // 3. A video of the second sequence (a motion, when there is one) from camera 0.
  const synth::SequenceSpec& shown = scene.sequences.size() > 1 ? scene.sequences.back() : first;
  const fs::path cap0 = so.out / scene.subjects.front().name;
  {
    viz::VideoWriter video(o.out_dir / (shown.name + "_cam00.mp4"), scene.rig.width, scene.rig.height, scene.fps);
    for (int f = 0; f < shown.frames; ++f) {
      cv::Mat bgr = cv::imread(capture::ColorPath(cap0, shown.name, "cam00", f).string()), rgb;
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      viz::RgbImage frame{rgb.cols, rgb.rows, std::vector<uint8_t>(rgb.data, rgb.data + rgb.total() * 3)};
      video.Add(frame);
    }
    video.Close();
    rep.SetConfig("video_codec", std::string(video.codec()));
  }
  files.push_back(shown.name + "_cam00.mp4");
  rep.SetTiming("pictures", t.ElapsedMs());

  // 4. The true motion of that sequence read back from its BVH onto the subject's model.
  t.Reset();
  {
    const fs::path truth = capture::TruthDir(cap0) / shown.name;
    const body::BodyModel model = body::MakeBodyModel(scene.subjects.front().dims, scene.subjects.front().name);
    const std::vector<body::Pose> back = motion::RetargetToModel(motion::ReadBvh(truth / "motion.bvh"), model);
    std::vector<std::string> lines;
    for (const auto l : SplitLines(ReadTextFile(truth / "poses.csv"))) lines.emplace_back(l);
    double err = 0;
    for (size_t f = 0; f + 1 < lines.size() && f < back.size(); ++f) {
      body::Pose p;
      size_t pos = 0;
      const std::string& l = lines[f + 1];
      for (int c = 0; c < 2 + body::kNumDof; ++c) {
        const size_t comma = l.find(',', pos);
        const std::string cell = l.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        if (c >= 2) p[c - 2] = std::stod(cell);
        pos = comma + 1;
      }
      err = std::max(err, body::MaxJointSiteDistance(model, p, back[f]));
    }
    rep.SetMetric("bvh_roundtrip_err_m", err);
  }
  rep.SetTiming("motion_roundtrip", t.ElapsedMs());

  // 5. The VTK view of the first subject's capture.
  if (o.render) {
    t.Reset();
    viz::CaptureViewOptions vo;
    vo.capture = cap0;
    vo.sequence = first.name;
    const viz::CaptureView view = viz::BuildCaptureView(vo);
    viz::RenderSnapshot(view.scene, view.camera, 1280, 896, o.out_dir / "snapshot.png");
    files.push_back("snapshot.png");
    rep.SetTiming("snapshot", t.ElapsedMs());
  }

  // 6. Shape from silhouette across time on the first subject's turntable: the motions, the
  //    refined hull, and their accuracy against the truth.
  const synth::SequenceSpec* turntable = nullptr;
  for (const auto& q : scene.sequences) {
    if (q.type == "turntable" && !turntable) turntable = &q;
  }
  eval::TurntableAccuracy acc;
  if (turntable) {
    t.Reset();
    const capture::CaptureFolder cap(cap0);
    model::TurntableOptions to;
    to.sequence = turntable->name;
    to.threads = o.threads;
    const model::TurntableResult r = model::BuildTurntableModel(cap, to);
    const fs::path model_dir = o.out_dir / "model" / scene.subjects.front().name;
    model::WriteTurntableModel(r, to, model_dir);
    files.push_back("model/" + scene.subjects.front().name + "/turntable/");
    rep.SetTiming("turntable_model", t.ElapsedMs());
    t.Reset();
    acc = eval::EvaluateTurntable(cap, r, to);
    rep.SetMetric("rot_err_deg_mean", acc.rot_err_deg_mean);
    rep.SetMetric("loop_drift_deg", acc.loop_drift_deg);
    rep.SetMetric("hull_iou", acc.hull_iou);
    rep.SetMetric("refined_iou", acc.refined_iou);
    rep.SetMetric("refined_dist_mm_mean", acc.refined_dist_visible.mean * 1e3);
    rep.SetTiming("turntable_evaluation", t.ElapsedMs());
    if (o.render) {
      const viz::HullView hv = viz::BuildHullView(r.refined, &r.refined_surface, cap.rig(), 0);
      viz::RenderSnapshot(hv.scene, hv.camera, 900, 900, o.out_dir / "refined_hull.png");
      files.push_back("refined_hull.png");
    }
  }

  // 7. Throughput of the synthetic world on this scene (a short run of the bench).
  t.Reset();
  BenchSynthOptions bo;
  bo.scene = o.scene;
  bo.frames = o.quick ? 2 : 5;
  bo.repeats = o.quick ? 1 : 3;
  bo.threads = o.threads;
  const BenchReport bench = BenchSynth(bo);
  rep.SetMetric("synth_frames_per_s", bench.Metric("frames_per_s"));
  rep.SetMetric("effects_unnamed_overhead", bench.Metric("effects_unnamed_overhead"));
  rep.SetTiming("bench_synth", t.ElapsedMs());

  rep.SetTiming("total", total.ElapsedMs());
  rep.SetMetric("ok", 1.0);
  files.push_back("demo.json");
  files.push_back("report.md");

  std::string md = "# mmt demo\n\n";
  md += "The built-in synthetic default, as far as the pipeline exists today (" + VersionString() + ").\n\n";
  md += "Scene `" + o.scene.string() + "`: " + std::to_string(st.subjects) + " subjects, " + std::to_string(scene.rig.num_cameras) +
        " cameras at " + std::to_string(scene.rig.width) + "x" + std::to_string(scene.rig.height) + ", " +
        std::to_string(scene.sequences.size()) + " sequences each, " + std::to_string(st.frames) + " frames, " +
        std::to_string(st.views + st.views_skipped) + " views (" + std::to_string(st.views_skipped) +
        " already complete from an earlier run).\n\n";
  if (o.render) md += "![the first subject's capture in VTK](snapshot.png)\n\n";
  md += "![every subject from two cameras](subjects.png)\n\nVideo: `" + shown.name + "_cam00.mp4`.\n\n";
  md += "| figure | value |\n|---|---|\n";
  md += "| synthetic world, frames per second (" + std::to_string(scene.rig.num_cameras) +
        " views, colour+mask+depth+labels, in memory) | " +
        Fmt("%.1f", rep.Metric("synth_frames_per_s")) + " |\n";
  md += "| cost of effects the scene does not name (pipeline / bare renderer) | " +
        Fmt("%.3f", rep.Metric("effects_unnamed_overhead")) + " |\n";
  md += "| true motion, BVH round trip, max joint/site error | " + Fmt("%.3g", rep.Metric("bvh_roundtrip_err_m")) + " m |\n";
  if (turntable && o.quick) {
    md += "| (the quick scene's turntable: 4 cameras at 160x120 and 60 degrees a frame, far too coarse for alignment; these figures only show "
          "that the stage runs) | |\n";
  }
  if (turntable) {
    md += "| turntable (" + scene.subjects.front().name + ", csp, loop closure): rotation error per frame, mean | " +
          Fmt("%.3f", acc.rot_err_deg_mean) + " deg |\n";
    md += "| turntable: drift over the revolution before loop closure | " + Fmt("%.3f", acc.loop_drift_deg) + " deg |\n";
    md += "| IoU with the true volume: one frame's hull / the refined hull | " + Fmt("%.3f", acc.hull_iou) + " / " +
          Fmt("%.3f", acc.refined_iou) + " |\n";
    md += "| refined hull to the true surface (the part silhouettes see), mean / 95th percentile | " +
          Fmt("%.2f", acc.refined_dist_visible.mean * 1e3) + " / " + Fmt("%.2f", acc.refined_dist_visible.p95 * 1e3) + " mm |\n";
  }
  md += "\n";
  if (turntable && o.render) md += "![the refined hull of the first subject, from all turntable views](refined_hull.png)\n\n";
  md += "| step | ms |\n|---|---|\n";
  for (const auto& [k, v] : rep.timings_ms) md += "| " + k + " | " + Fmt("%.1f", v) + " |\n";
  md += "\nFiles:";
  for (const auto& f : files) md += " `" + f + "`";
  md += "\n";
  WriteJson(rep, o.out_dir / "demo.json");
  WriteFileAtomic(o.out_dir / "report.md", md);
  return {rep, o.out_dir / "report.md"};
}

}  // namespace mmt::pipeline
