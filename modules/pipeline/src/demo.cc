#include "mmt/pipeline/demo.h"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "mmt/body/exercise.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/retarget.h"
#include "mmt/viz/offscreen.h"
#include "mmt/viz/video.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

void DemoOptions::Check() const {
  auto fail = [](const std::string& f, const std::string& w) { throw Error("demo options: " + f + ": " + w); };
  if (out_dir.empty()) fail("out_dir", "empty");
  if (frames_per_joint < 2) fail("frames_per_joint", "must be at least 2");
  if (!(fps > 0)) fail("fps", "must be positive");
  if (video_width < 16 || video_height < 16) fail("video size", "must be at least 16x16");
}

namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), f, v);
  return buf;
}

double MaxRigDifference(const capture::Rig& a, const capture::Rig& b) {
  double d = 0;
  for (int k = 0; k < a.size(); ++k) {
    d = std::max(d, (a[k].K() - b[k].K()).cwiseAbs().maxCoeff());
    d = std::max(d, (a[k].cam_from_world.Matrix() - b[k].cam_from_world.Matrix()).cwiseAbs().maxCoeff());
  }
  return d;
}

}  // namespace

DemoResult RunDemo(const DemoOptions& in) {
  DemoOptions o = in;
  if (o.quick) {
    o.frames_per_joint = std::min(o.frames_per_joint, 8);
    o.video_width = std::min(o.video_width, 320);
    o.video_height = std::min(o.video_height, 240);
  }
  o.Check();
  fs::create_directories(o.out_dir);
  Timer total;

  BenchReport rep;
  rep.stage = "demo";
  rep.scene = "built-in default: 8-camera studio at 640x480, default subject (1.75 m), exercise of every joint";
  rep.SetConfig("quick", o.quick);
  rep.SetConfig("frames_per_joint", static_cast<int64_t>(o.frames_per_joint));
  rep.SetConfig("fps", o.fps);
  rep.SetConfig("render", o.render);
  rep.SetConfig("video_width", static_cast<int64_t>(o.video_width));
  rep.SetConfig("video_height", static_cast<int64_t>(o.video_height));
  rep.SetConfig("version", VersionString());
  {
    nlohmann::ordered_json cfg;
    cfg["command"] = "mmt demo";
    cfg["version"] = VersionString();
    for (const auto& [k, v] : rep.config) std::visit([&](const auto& x) { cfg[k] = x; }, v);
    WriteFileAtomic(o.out_dir / "config.json", cfg.dump(2) + "\n");
  }

  // 1. The studio.
  Timer t;
  const capture::Rig rig = capture::GenerateRig();
  capture::WriteRig(rig, o.out_dir / "rig.yaml");
  const capture::Rig rig_back = capture::ReadRig(o.out_dir / "rig.yaml");
  rep.SetMetric("cameras", rig.size());
  rep.SetMetric("rig_roundtrip_max_abs_diff", MaxRigDifference(rig, rig_back));
  rep.SetTiming("rig", t.ElapsedMs());

  // 2. The subject exercises each joint in turn.
  t.Reset();
  const body::BodyModel model = body::DefaultBodyModel();
  std::vector<body::Pose> poses;
  std::vector<int> joint_of_frame;
  for (int j = 0; j < body::kNumJoints; ++j) {
    for (const body::Pose& p : body::ExerciseMotion(model, j, o.frames_per_joint)) {
      poses.push_back(p);
      joint_of_frame.push_back(j);
    }
  }
  const motion::MotionClip clip = motion::ModelMotionToClip(model, poses, 1.0 / o.fps);
  motion::WriteBvh(clip, o.out_dir / "motion.bvh");
  rep.SetMetric("frames", static_cast<double>(poses.size()));
  rep.SetTiming("motion_write", t.ElapsedMs());

  // 3. Read the BVH back onto the model: every joint and site must return where it was.
  t.Reset();
  motion::RetargetReport rr;
  const std::vector<body::Pose> back = motion::RetargetToModel(motion::ReadBvh(o.out_dir / "motion.bvh"), model, {}, &rr);
  double err = 0;
  for (size_t f = 0; f < poses.size(); ++f) err = std::max(err, body::MaxJointSiteDistance(model, poses[f], back[f]));
  rep.SetMetric("bvh_roundtrip_err_m", err);
  rep.SetTiming("motion_read_retarget", t.ElapsedMs());

  // 4. Pictures: a snapshot and a video of the skeleton in the studio.
  std::vector<std::string> files = {"config.json", "rig.yaml", "motion.bvh"};
  if (o.render) {
    t.Reset();
    viz::Scene base;
    viz::AddFloorGrid(4.0, 0.5, &base);
    viz::AddRig(rig, 0.5, &base);
    const viz::ViewCamera view;
    viz::OffscreenRenderer renderer(o.video_width, o.video_height);
    viz::VideoWriter video(o.out_dir / "skeleton.mp4", o.video_width, o.video_height, o.fps);
    Progress progress("render", static_cast<int64_t>(poses.size()));
    // Snapshot at the peak of the left elbow's exercise.
    const int snapshot_frame = static_cast<int>(body::kElbowL) * o.frames_per_joint + o.frames_per_joint / 2;
    for (size_t f = 0; f < poses.size(); ++f) {
      viz::Scene scene = base;
      viz::AddSkeleton(model, poses[f], viz::CategoryColor(3), &scene);
      scene.labels.push_back({std::string("exercise: ") + body::JointTable(joint_of_frame[f]).name + "   frame " +
                                  std::to_string(f + 1) + "/" + std::to_string(poses.size()),
                              10, 10, o.quick ? 10 : 18});
      const viz::RgbImage img = renderer.Render(scene, view);
      video.Add(img);
      if (static_cast<int>(f) == snapshot_frame) viz::WritePng(img, o.out_dir / "snapshot.png");
      progress.Advance();
    }
    progress.Finish();
    video.Close();
    rep.SetMetric("video_frames", video.frames());
    rep.SetConfig("video_codec", std::string(video.codec()));
    rep.SetTiming("render", t.ElapsedMs());
    files.push_back("snapshot.png");
    files.push_back("skeleton.mp4");
  }

  rep.SetTiming("total", total.ElapsedMs());
  rep.SetMetric("ok", 1.0);
  files.push_back("demo.json");
  files.push_back("report.md");

  // 5. The report.
  std::string md = "# mmt demo\n\n";
  md += "The built-in synthetic default, as far as the pipeline exists today (" + VersionString() + ").\n\n";
  md += "- Studio: " + std::to_string(rig.size()) + " cameras at 640x480 on a 3.5 m circle, 1.3 m high (`rig.yaml`).\n";
  md += "- Subject: the default 22-DOF body model (1.75 m), every joint exercised in turn, " +
        std::to_string(poses.size()) + " frames at " + Fmt("%.0f", o.fps) + " fps (`motion.bvh`).\n\n";
  if (o.render) md += "![skeleton in the studio](snapshot.png)\n\nVideo: `skeleton.mp4`.\n\n";
  md += "| figure | value |\n|---|---|\n";
  md += "| rig file round trip, max abs difference | " + Fmt("%.3g", rep.Metric("rig_roundtrip_max_abs_diff")) + " |\n";
  md += "| BVH round trip, max joint/site error | " + Fmt("%.3g", err) + " m |\n";
  md += "| frames | " + std::to_string(poses.size()) + " |\n\n";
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
