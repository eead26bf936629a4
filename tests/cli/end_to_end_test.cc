// The long end-to-end runs of the command line: mmt model build (then track, bench track and view
// on its folder), the quick demo, and mmt bench all --quick. scripts/test.sh runs them (label e2e)
// on the Release build, the rest of the suite on the instrumented one (docs/reliability.md).

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "../support/json_metrics.h"
#include "../support/mmt_command.h"
#include "../support/model_checks.h"
#include "../support/temp_dir.h"
#include "mmt/body/model_io.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/text.h"
#include "mmt/hull/hull_io.h"
#include "mmt/model/kinematic.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/raster/mesh_io.h"

namespace mmt {
namespace {

using testing::CommandResult;
using testing::HasNumericMetrics;
using testing::Mmt;

// mmt model build on a small scene (8 cameras at 256x192, a 15-frame turntable, 12-frame
// exercises, whose swings of up to ~70 degrees a frame the 80-degree search follows, as in the
// quick demo): a model folder that reads back, every part has points, and mmt view renders it.
TEST(Cli, ModelBuildWritesAModelFolder) {
  testing::TempDir dir;
  const auto scene = dir / "small.yaml";
  WriteFileAtomic(scene,
                  "name: small_model\nseed: 5\nfps: 30\n"
                  "rig: {cameras: 8, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 240, width: 256, height: 192}\n"
                  "subjects:\n  - {name: subject1, base: subject1, cell_m: 0.012, target_edge_m: 0.02}\n"
                  "sequences:\n  - {name: turntable, type: turntable, frames: 15}\n  - {name: exercise, type: exercises, frames: 12}\n"
                  "  - {name: throw, type: throw, frames: 8}\n");
  // Laid out as mmt bench track expects its cache and model folders, so it reuses both below.
  const CommandResult s = Mmt("synth --scene " + scene.string() + " --out " + (dir / "cache" / "small_model").string());
  ASSERT_EQ(s.code, 0) << s.out;
  const auto cap = dir / "cache" / "small_model" / "subject1";
  const auto out = dir / "models" / "small_model" / "subject1";
  // The quick demo's model settings (QuickModelOptions): one round, 400 + 60 points, 8 iterations,
  // an 8 mm refined hull, 400 points in each turntable pair's alignment.
  const CommandResult m = Mmt(
      "model build --capture " + cap.string() + " --out " + out.string() +
      " --alternations 1 --base-points 400 --moving-points 60 --solver-iterations 8 --refined-voxel 8mm --turntable-points 400 --evaluate --json " +
      (dir / "m.json").string());
  ASSERT_EQ(m.code, 0) << m.out;
  const model::KinematicModel km = testing::ExpectModelFolderReadsBack(out);
  EXPECT_EQ(km.voxels.Count(), hull::ReadOccupancy(out / "turntable" / "refined_hull.occ").Count());
  EXPECT_TRUE(std::filesystem::exists(out / "turntable" / "refined_hull.ply"));
  const auto jj = nlohmann::json::parse(ReadTextFile(out / "joints.json"));
  for (int j = 0; j < body::kNumJoints; ++j) EXPECT_TRUE(jj["joints"].contains(body::JointTable(j).name));
  const auto mj = nlohmann::json::parse(ReadTextFile(dir / "m.json"));
  for (const char* k : {"joint_err_mm_mean", "joint_err_mm_max", "hinge_err_deg_mean", "label_accuracy"}) {
    ASSERT_TRUE(mj["metrics"].contains(k)) << k;
    EXPECT_TRUE(std::isfinite(mj["metrics"][k].get<double>())) << k;
  }
  // At 1.5 cm a pixel, one round and 60 points a frame the model is coarse, but joints and parts
  // are where they belong.
  EXPECT_GT(mj["metrics"]["label_accuracy"].get<double>(), 0.85);
  EXPECT_LT(mj["metrics"]["joint_err_mm_mean"].get<double>(), 40.0);
  // mmt model evaluate reads the folder back and finds the same label accuracy.
  const CommandResult e = Mmt("model evaluate --capture " + cap.string() + " --model " + out.string());
  ASSERT_EQ(e.code, 0) << e.out;
  const size_t at = e.out.find("label accuracy ");
  ASSERT_NE(at, std::string::npos) << e.out;
  EXPECT_NEAR(std::stod(e.out.substr(at + 15)), mj["metrics"]["label_accuracy"].get<double>(), 1e-3) << e.out;
  const CommandResult v = Mmt("view " + out.string() + " --snapshot " + (dir / "v.png").string() + " --size 400");
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_FALSE(cv::imread((dir / "v.png").string()).empty());

  // The model tracks the throw: a BVH of every frame, residuals, poses and a summary beside it,
  // and joints within 4 cm of the truth (a coarse model at 1.5 cm a pixel).
  const auto bvh = dir / "track" / "throw.bvh";
  const CommandResult t = Mmt("track --capture " + cap.string() + " --sequence throw --model " + out.string() + " --out " + bvh.string());
  ASSERT_EQ(t.code, 0) << t.out;
  EXPECT_EQ(motion::ReadBvh(bvh).num_frames(), 8);
  for (const char* f : {"throw.residuals.csv", "throw.poses.csv", "throw.json"}) EXPECT_TRUE(std::filesystem::exists(dir / "track" / f)) << f;
  const size_t mp = t.out.find("MPJPE ");
  ASSERT_NE(mp, std::string::npos) << t.out;
  EXPECT_LT(std::stod(t.out.substr(mp + 6)), 40.0) << t.out;
  const auto tj = nlohmann::json::parse(ReadTextFile(dir / "track" / "throw.json"));
  EXPECT_EQ(tj["frames"], 8);
  // mmt bench track on the same folders: the keys issue 6 names, against truth.
  const CommandResult b = Mmt("bench track --scene " + scene.string() +
                              " --effects-scene none --subjects subject1 --motions throw"
                              " --cache " +
                              (dir / "cache").string() + " --model-dir " + (dir / "models").string() +
                              " --compare hierarchical,all_at_once --no-sweep --json " + (dir / "t.json").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const auto bj = nlohmann::json::parse(ReadTextFile(dir / "t.json"));
  EXPECT_EQ(bj["stage"], "track");
  ASSERT_TRUE(HasNumericMetrics(bj, {"mpjpe_mm", "angle_err_deg", "mpjpe_mm_estimated_model", "lost_frames", "ms_per_frame",
                                     "strategy.hierarchical.mpjpe_mm", "strategy.all_at_once.mpjpe_mm"}));
  EXPECT_LT(bj["metrics"]["mpjpe_mm"].get<double>(), 25.0);  // the true model
  EXPECT_LT(bj["metrics"]["mpjpe_mm_estimated_model"].get<double>(), 40.0);
  EXPECT_GT(bj["metrics"]["ms_per_frame"].get<double>(), 0.0);

  // mmt mesh: a closed, labelled surface mesh of the model (every part on it).
  const CommandResult me = Mmt("mesh --model " + out.string() + " --json " + (dir / "mesh.json").string());
  ASSERT_EQ(me.code, 0) << me.out;
  raster::MeshAttributes attr;
  const raster::TriangleMesh mesh = raster::ReadPly(out / "mesh.ply", &attr);
  const raster::ManifoldReport mr = raster::CheckManifold(mesh);
  EXPECT_TRUE(mr.closed && mr.manifold && mr.oriented);
  ASSERT_EQ(attr.vertex_uchar["part"].size(), mesh.vertices.size());
  ASSERT_EQ(attr.face_uchar["part"].size(), mesh.faces.size());
  ASSERT_EQ(attr.vertex_float["skin_weight0"].size(), mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    EXPECT_NEAR(attr.vertex_float["skin_weight0"][v] + attr.vertex_float["skin_weight1"][v], 1.0f, 1e-5f);
  }
  std::array<int, body::kNumParts> on_mesh{};
  for (uint8_t p : attr.vertex_uchar["part"]) ++on_mesh[p];
  for (int p = 0; p < body::kNumParts; ++p) EXPECT_GT(on_mesh[p], 0) << body::PartName(p);
  const auto mj2 = nlohmann::json::parse(ReadTextFile(dir / "mesh.json"));
  EXPECT_EQ(mj2["metrics"]["closed_manifold"], 1);
  EXPECT_EQ(mj2["metrics"]["self_intersections"], 0);
  // mmt view of the mesh, skinned into a frame of the tracked throw: by part and by the weight of
  // the right elbow (two different pictures); a joint that does not exist and a frame past the
  // motion's end are one clear line each.
  const std::string posed = " --motion " + bvh.string() + " --frame 5 --size 400 --snapshot ";
  const CommandResult vp = Mmt("view " + (out / "mesh.ply").string() + " --color part" + posed + (dir / "mesh_part.png").string());
  ASSERT_EQ(vp.code, 0) << vp.out;
  const CommandResult vw = Mmt("view " + out.string() + " --mesh --color weight --joint elbow_r" + posed + (dir / "mesh_weight.png").string());
  ASSERT_EQ(vw.code, 0) << vw.out;
  const cv::Mat part_png = cv::imread((dir / "mesh_part.png").string()), weight_png = cv::imread((dir / "mesh_weight.png").string());
  ASSERT_FALSE(part_png.empty());
  ASSERT_FALSE(weight_png.empty());
  ASSERT_EQ(part_png.size(), weight_png.size());
  EXPECT_GT(cv::norm(part_png, weight_png, cv::NORM_L1) / part_png.total(), 1.0);
  const CommandResult vj = Mmt("view " + out.string() + " --mesh --color weight --joint wrist_l --snapshot " + (dir / "x.png").string());
  EXPECT_EQ(vj.code, 1);
  EXPECT_NE(vj.out.find("--joint 'wrist_l'"), std::string::npos) << vj.out;
  const CommandResult vf = Mmt("view " + out.string() + " --mesh --motion " + bvh.string() + " --frame 99 --snapshot " + (dir / "x.png").string());
  EXPECT_EQ(vf.code, 1);
  EXPECT_NE(vf.out.find("throw.bvh"), std::string::npos) << vf.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.png"));

  // A capture without the exercises: one line naming the missing sequence, no model written.
  const CommandResult bad = Mmt("model build --capture " + cap.string() + " --out " + (dir / "m2").string() + " --exercise-prefix ex_");
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("no exercise sequence 'ex_shoulder_l'"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "m2" / "model.yaml"));
}

// The main job's quick preset end to end: every stage runs and writes its files, demo.json has the
// issue's keys; mmt view opens the run folder; mmt transfer on the run's model measures the foot
// skate of a motion whose feet slide by a known amount, and retargeting removes it.
TEST(Cli, DemoQuickTransferAndRunView) {
  testing::TempDir dir;
  const auto run = dir / "run";
  const CommandResult d = Mmt("demo --quick --out " + run.string() + " --json " + (dir / "d.json").string());
  ASSERT_EQ(d.code, 0) << d.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "d.json"));
  ASSERT_TRUE(HasNumericMetrics(j, {"ok", "minutes_total", "mpjpe_mm", "psnr_db", "foot_skate_mm_s", "foot_skate_mm_s_retargeted"}));
  EXPECT_EQ(j["metrics"]["ok"].get<double>(), 1.0);
  // Small but meaningful (issue 22): 8 cameras at 256x192 track a second of each motion within a
  // few centimetres (12.8 mm measured), and the throw plants its feet, so the foot skate is measured
  // (104 mm/s as captured, 0.3 mm/s retargeted) and its ratio formed.
  EXPECT_LT(j["metrics"]["mpjpe_mm"].get<double>(), 40.0);
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), 15.0);
  EXPECT_GT(j["metrics"]["foot_skate_mm_s"].get<double>(), 10.0) << "planted frames, and the transfer's feet slide on them";
  EXPECT_LT(j["metrics"]["foot_skate_mm_s_retargeted"].get<double>(), 0.5 * j["metrics"]["foot_skate_mm_s"].get<double>());
  for (const char* f : {"config.json", "scene.yaml", "report.md", "demo.json", "subjects.png", "model/subject1/model.yaml", "model/subject1/mesh.ply",
                        "track/subject1_throw.bvh", "track/subject1_kungfu.bvh", "transfer/subject1_throw/transfer_rig0.mp4",
                        "transfer/subject1_throw/transfer_orbit.mp4", "transfer/subject1_throw/figure6.png",
                        "transfer/subject1_kungfu/motion_retargeted.bvh", "transfer/subject1_kungfu/render_orbit/render.json"}) {
    EXPECT_TRUE(std::filesystem::exists(run / f)) << f;
  }
  EXPECT_GT(std::filesystem::file_size(run / "transfer/subject1_throw/transfer_rig0.mp4"), 0u);
  const auto cfg = nlohmann::json::parse(ReadTextFile(run / "config.json"));
  EXPECT_TRUE(cfg.contains("reproduce"));
  EXPECT_NE(ReadTextFile(run / "report.md").find("figure6.png"), std::string::npos);

  // mmt view of the run folder, headless; a transfer it does not have is refused by name.
  const auto snap = dir / "run.png";
  const CommandResult v = Mmt("view " + run.string() + " --sequence subject1_throw --frame 2 --snapshot " + snap.string() + " --size 900");
  ASSERT_EQ(v.code, 0) << v.out;
  const cv::Mat img = cv::imread(snap.string());
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  const CommandResult bad = Mmt("view " + run.string() + " --sequence subject9_walk --snapshot " + (dir / "x.png").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("subject9_walk"), std::string::npos) << bad.out;

  // A performer swaying sideways on rigid legs: its feet slide with the root, 3 cm either way at
  // 0.5 Hz, while low and slow (planted by the contact test). Played on the run's estimated model of
  // the same subject (proportions within a few cm) the feet slide at about the root's mean speed,
  // 4 A f = 60 mm/s; retargeted, they must stay put.
  const auto truth = run / "captures" / "subject1" / "truth";
  const body::BodyModel performer = body::ReadBodyModel(truth / "model.yaml");
  std::vector<body::Pose> sway;
  const double fps = 30, amp = 0.03, hz = 0.5;
  for (int f = 0; f < 60; ++f) {
    body::Pose p = body::RestPose(performer);
    p[0] += amp * std::sin(2 * M_PI * hz * f / fps);
    sway.push_back(p);
  }
  const auto bvh = dir / "sway.bvh";
  motion::WriteBvh(motion::ModelMotionToClip(performer, sway, 1.0 / fps), bvh);
  const auto tout = dir / "transfer";
  const CommandResult t =
      Mmt("transfer --model " + (run / "model" / "subject1").string() + " --source " + (run / "captures" / "subject1" / "turntable").string() +
          " --motion " + bvh.string() + " --performer-model " + truth.string() + " --camera rig:0 --frames 60 --no-charts --out " + tout.string());
  ASSERT_EQ(t.code, 0) << t.out;
  const auto tj = nlohmann::json::parse(ReadTextFile(tout / "transfer.json"));
  ASSERT_TRUE(HasNumericMetrics(tj, {"foot_skate_mm_s", "foot_skate_mm_s_retargeted", "planted_s"}));
  EXPECT_GT(tj["metrics"]["planted_s"].get<double>(), 3.0);  // both feet, nearly the whole 2 s
  EXPECT_NEAR(tj["metrics"]["foot_skate_mm_s"].get<double>(), 4 * amp * hz * 1000, 15.0);
  EXPECT_LT(tj["metrics"]["foot_skate_mm_s_retargeted"].get<double>(), 0.5 * tj["metrics"]["foot_skate_mm_s"].get<double>());
  EXPECT_LT(tj["metrics"]["foot_skate_mm_s_retargeted"].get<double>(), 10.0);
  EXPECT_TRUE(std::filesystem::exists(tout / "render_rig0" / "video.mp4"));
  const CommandResult missing =
      Mmt("transfer --model " + (dir / "none").string() + " --source " + (run / "captures" / "subject1" / "turntable").string() + " --motion " +
          bvh.string() + " --out " + (dir / "t2").string());
  EXPECT_EQ(missing.code, 1);
  EXPECT_NE(missing.out.find("model.yaml"), std::string::npos) << missing.out;
}

// mmt bench all at its quick size: every stage's JSON, the sweeps' CSVs and charts, the alignment
// table, and the summary block in the Markdown file (replaced, not appended, on a second run).
TEST(Cli, BenchAllQuick) {
  testing::TempDir dir;
  const auto docs = dir / "docs";
  const auto md = dir / "benchmarks.md";
  WriteFileAtomic(md, "# Benchmarks\n\nText before.\n");
  const std::string common = " --out-dir " + docs.string() + " --benchmarks-md " + md.string() + " --cache " + (dir / "cache").string() +
                             " --model-dir " + (dir / "models").string();
  const CommandResult r = Mmt("bench all --quick" + common);
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* stage : {"motion", "synth", "hull", "align", "model", "track", "mesh", "render"}) {
    const auto j = nlohmann::json::parse(ReadTextFile(docs / ("bench_" + std::string(stage) + ".json")));
    EXPECT_FALSE(j["metrics"].empty()) << stage;
  }
  for (const char* f : {"hull_voxel_sweep.csv", "model_sweep.csv", "track_sweep.csv", "mesh_sweep.csv", "alignment_table.md", "bench_all_summary.csv",
                        "images/hull_voxel_sweep.png", "images/track_sweep.png", "images/render_fig5.png"}) {
    EXPECT_TRUE(std::filesystem::exists(docs / f)) << f;
  }
  const auto render = nlohmann::json::parse(ReadTextFile(docs / "bench_render.json"));
  EXPECT_GT(render["metrics"]["psnr_db"].get<double>(), render["metrics"]["psnr_voxel_db"].get<double>());
  const std::string text = ReadTextFile(md);
  EXPECT_EQ(text.rfind("# Benchmarks\n\nText before.\n", 0), 0u);
  EXPECT_NE(text.find("| track |"), std::string::npos) << text;
  // Again, one stage: the block is replaced, the rest of the file kept.
  const CommandResult again = Mmt("bench all --quick --stages synth" + common);
  ASSERT_EQ(again.code, 0) << again.out;
  const std::string text2 = ReadTextFile(md);
  size_t blocks = 0;
  for (size_t p = text2.find("<!-- bench all: begin -->"); p != std::string::npos; p = text2.find("<!-- bench all: begin -->", p + 1)) ++blocks;
  EXPECT_EQ(blocks, 1u);
  EXPECT_EQ(text2.find("| track |"), std::string::npos);
  EXPECT_NE(text2.find("| synth |"), std::string::npos);
  EXPECT_NE(text2.find("Text before."), std::string::npos);
  const CommandResult bad = Mmt("bench all --stages hull,warp" + common);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("warp"), std::string::npos) << bad.out;
}

// In the Release phase with the other model builds (134 s instrumented, 27 s in Release; the
// estimator runs under the sanitizers in the Articulated.* and Turntable.* tests).
// mmt model build end to end on the smallest capture it is made for, so that the whole build
// (turntable, every exercise, the assembled model, its labels and skin) runs under the sanitizers
// too (the quick-size build, Cli.ModelBuildWritesAModelFolder, runs on the Release build). Eight
// cameras at 160x120 (about 2.3 cm a pixel at the subject), an 8-frame turntable and 8-frame
// exercises, so an exercise turns its joint by up to about 90 degrees between frames (the default
// search; at 40 degrees the joints landed 21 cm off on average). With six cameras the joints land
// 13 cm off at this size.
TEST(Cli, ModelBuildOnATinyCapture) {
  testing::TempDir dir;
  const auto scene = dir / "tiny.yaml";
  WriteFileAtomic(scene,
                  "name: tiny_model\nseed: 11\nfps: 30\n"
                  "rig: {cameras: 8, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 150, width: 160, height: 120}\n"
                  "subjects:\n  - {name: subject1, base: subject1, cell_m: 0.015, target_edge_m: 0.025}\n"
                  "sequences:\n  - {name: turntable, type: turntable, frames: 8}\n  - {name: exercise, type: exercises, frames: 8}\n");
  const CommandResult s = Mmt("synth --scene " + scene.string() + " --out " + (dir / "cap").string());
  ASSERT_EQ(s.code, 0) << s.out;
  const auto cap = dir / "cap" / "subject1";
  const auto out = dir / "model";
  const CommandResult m = Mmt("model build --capture " + cap.string() + " --out " + out.string() +
                              " --alternations 1 --base-points 200 --moving-points 40 --solver-iterations 6 --refined-voxel 12mm"
                              " --turntable-points 200 --evaluate --json " +
                              (dir / "m.json").string());
  ASSERT_EQ(m.code, 0) << m.out;
  testing::ExpectModelFolderReadsBack(out);
  const auto mj = nlohmann::json::parse(ReadTextFile(dir / "m.json"));
  ASSERT_TRUE(HasNumericMetrics(mj, {"joint_err_mm_mean", "joint_err_mm_max", "label_accuracy"}));
  // Against the truth, at 2.3 cm a pixel: joints within about 2.5 pixels on average, most points
  // on their true part.
  EXPECT_LT(mj["metrics"]["joint_err_mm_mean"].get<double>(), 60.0);
  EXPECT_GT(mj["metrics"]["label_accuracy"].get<double>(), 0.85);
}

}  // namespace
}  // namespace mmt
