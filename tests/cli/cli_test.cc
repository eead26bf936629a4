// The mmt executable end to end: help, version, motion info/convert, rig, bench JSON, bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <unistd.h>
#include <array>
#include <csignal>
#include <cstdio>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "../support/analytic_scene.h"
#include "../support/json_metrics.h"
#include "../support/mmt_command.h"
#include "../support/model_checks.h"
#include "../support/paths.h"
#include "../support/realdata.h"
#include "../support/temp_dir.h"
#include "mmt/body/exercise.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/rig.h"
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

std::filesystem::path WriteExerciseBvh(const testing::TempDir& dir, int frames_per_joint) {
  const body::BodyModel m = body::DefaultBodyModel();
  std::vector<body::Pose> poses;
  for (int j = 0; j < body::kNumJoints; ++j) {
    for (const auto& p : body::ExerciseMotion(m, j, frames_per_joint)) poses.push_back(p);
  }
  const auto path = dir / "exercise.bvh";
  motion::WriteBvh(motion::ModelMotionToClip(m, poses, 1.0 / 25), path);
  return path;
}

TEST(Cli, HelpListsTheSubcommands) {
  const CommandResult r = Mmt("--help");
  EXPECT_EQ(r.code, 0);
  for (const char* cmd : {"demo", "motion", "rig", "bench"}) EXPECT_NE(r.out.find(cmd), std::string::npos) << cmd;
  const CommandResult m = Mmt("motion info --help");
  EXPECT_EQ(m.code, 0);
  EXPECT_NE(m.out.find("--json"), std::string::npos);
  EXPECT_NE(Mmt("motion convert --help").out.find("--to-model"), std::string::npos);
}

TEST(Cli, VersionAndUsageErrors) {
  const CommandResult v = Mmt("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_EQ(v.out.rfind("mmt 0.", 0), 0u) << v.out;
  EXPECT_NE(Mmt("").code, 0) << "a subcommand is required";
  EXPECT_NE(Mmt("frobnicate").code, 0);
  EXPECT_NE(Mmt("motion info").code, 0) << "FILE is required";
}

TEST(Cli, MotionInfoPrintsAndWritesJson) {
  testing::TempDir dir;
  const auto bvh = WriteExerciseBvh(dir, 10);
  const CommandResult r = Mmt("motion info " + bvh.string() + " --json " + (dir / "info.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("frames:     80"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fps:        25"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration:   3.200 s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("joints:     10"), std::string::npos) << r.out;  // nine parts and the neck
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "info.json"));
  for (const char* k : {"stage", "scene", "config", "metrics", "timings_ms"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["metrics"]["frames"], 80);
  EXPECT_EQ(j["metrics"]["joints"], 10);
  EXPECT_DOUBLE_EQ(j["metrics"]["fps"].get<double>(), 25.0);
}

TEST(Cli, MotionConvertToModelRoundTrips) {
  testing::TempDir dir;
  const auto bvh = WriteExerciseBvh(dir, 6);
  const auto out = dir / "model.bvh";
  const CommandResult r = Mmt("motion convert " + bvh.string() + " " + out.string() + " --to-model --json " + (dir / "c.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("retargeted 48 frames"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("hinge projection residual"), std::string::npos);
  const auto a = motion::ReadBvh(bvh), b = motion::ReadBvh(out);
  ASSERT_EQ(a.num_frames(), b.num_frames());
  double worst = 0;
  for (int f = 0; f < a.num_frames(); ++f) {
    const auto pa = motion::JointPositions(a, f), pb = motion::JointPositions(b, f);
    for (size_t j = 0; j < pa.size(); ++j) worst = std::max(worst, (pa[j] - pb[j]).norm());
  }
  EXPECT_LT(worst, 1e-4) << "centimetres";
}

TEST(Cli, RigGenerateAndInfo) {
  testing::TempDir dir;
  const auto rig = dir / "rig.yaml";
  ASSERT_EQ(Mmt("rig generate --out " + rig.string() + " --cameras 6 --radius 4").code, 0);
  const CommandResult r = Mmt("rig info " + rig.string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("6 cameras"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("cam05"), std::string::npos);
}

TEST(Cli, BenchMotionWritesTheFiveKeys) {
  testing::TempDir dir;
  const CommandResult r = Mmt("bench motion --repeats 1 --json " + (dir / "b.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "b.json"));
  EXPECT_EQ(j["stage"], "motion");
  EXPECT_GT(j["metrics"]["retarget_us_per_frame"].get<double>(), 0.0);
  EXPECT_TRUE(j["timings_ms"].contains("read"));
}

// Bad input: exit code 1 and one line naming the file (and line and field when there is one).
TEST(Cli, BadInputGetsOneClearLine) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "trunc.bvh", "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n");
  WriteFileAtomic(dir / "notes.txt", "hello");
  WriteFileAtomic(dir / "bad_rig.yaml", "%YAML:1.0\n---\nnum_cameras: 1\ncameras:\n  - { name: a, image_width: 640 }\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"motion info " + (dir / "missing.bvh").string(), "missing.bvh: no such file"},
      {"motion info " + (dir / "trunc.bvh").string(), "trunc.bvh:4: Hips: unexpected end of file"},
      {"motion info " + (dir / "notes.txt").string(), "notes.txt: unknown motion format '.txt'"},
      {"rig info " + (dir / "bad_rig.yaml").string(), "bad_rig.yaml:5: cameras[0].image_height: missing"},
      {"motion convert " + (dir / "trunc.bvh").string() + " " + (dir / "o.bvh").string(), "trunc.bvh:4"},
  };
  for (const auto& [args, expected] : cases) {
    const CommandResult r = Mmt(args);
    EXPECT_EQ(r.code, 1) << args << "\n" << r.out;
    EXPECT_EQ(r.out.rfind("mmt: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(expected), std::string::npos) << r.out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << "one line: " << r.out;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "o.bvh")) << "nothing written on failure";
}

TEST(Cli, SynthWritesCaptureFolders) {
  testing::TempDir dir;
  const std::string scene = std::string(::mmt::testing::SourceDir()) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult r = Mmt("synth --scene " + scene + " --out " + dir.path().string() + " --threads 2");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("views rendered"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "subject1/sequences/turntable/cam03/color/000005.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "subject1/truth/turntable/platform.csv"));
  const CommandResult again = Mmt("synth --scene " + scene + " --out " + dir.path().string());
  EXPECT_NE(again.out.find("0 views rendered"), std::string::npos) << again.out;
  const CommandResult bad = Mmt("synth --scene " + (dir / "missing.yaml").string() + " --out " + dir.path().string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("missing.yaml: cannot open file"), std::string::npos) << bad.out;
}

// A run killed at any moment leaves complete files only, and the rerun finishes the job.
TEST(Cli, KilledSynthLeavesOnlyCompleteFilesAndResumes) {
  testing::TempDir dir;
  const std::string scene = std::string(::mmt::testing::SourceDir()) + "/datasets_synthetic/scenes/quick.yaml";
  int kills = 0;
  for (int delay_ms : {300, 700, 1100}) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      execl(::mmt::testing::MmtExecutable(), ::mmt::testing::MmtExecutable(), "synth", "--scene", scene.c_str(), "--out", dir.path().c_str(),
            "--threads", "1", static_cast<char*>(nullptr));
      _exit(127);
    }
    usleep(delay_ms * 1000);
    if (kill(pid, SIGKILL) == 0) ++kills;
    int status = 0;
    waitpid(pid, &status, 0);
    // Every PNG present decodes completely.
    for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
      const std::string name = e.path().filename().string();
      if (e.path().extension() == ".png" && name[0] != '.') {
        EXPECT_FALSE(cv::imread(e.path().string(), cv::IMREAD_UNCHANGED).empty()) << e.path();
      }
    }
  }
  EXPECT_GT(kills, 0);
  const CommandResult r = Mmt("synth --scene " + scene + " --out " + dir.path().string());
  ASSERT_EQ(r.code, 0) << r.out;
  int temps = 0, colors = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir.path())) {
    temps += e.path().filename().string().find(".tmp-") != std::string::npos;
    colors += e.path().parent_path().filename() == "color";
  }
  EXPECT_EQ(temps, 0) << "stale temporary files are cleared";
  EXPECT_EQ(colors, 4 * (6 + 8 * 6 + 4 + 4)) << "every view of quick.yaml";
}

TEST(Cli, RealCmuFrameCounts) {
  MMT_REQUIRE_REALDATA(bvh, "cmu-mocap/01_01.bvh");
  const CommandResult b = Mmt("motion info " + bvh.string());
  ASSERT_EQ(b.code, 0) << b.out;
  EXPECT_NE(b.out.find("frames:     2752"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("fps:        120"), std::string::npos) << b.out;
  EXPECT_NE(b.out.find("joints:     31"), std::string::npos) << b.out;
  const CommandResult a = Mmt("motion info " + (bvh.parent_path() / "01_01.amc").string());
  ASSERT_EQ(a.code, 0) << a.out;
  EXPECT_NE(a.out.find("frames:     2751"), std::string::npos) << a.out;
  EXPECT_NE(a.out.find("duration:   22.925 s"), std::string::npos) << a.out;
}

// mmt hull and mmt model turntable on a capture folder of the analytic figure turning 12 degrees a
// frame (the paper's step).
TEST(Cli, HullAndTurntableModel) {
  testing::TempDir dir;
  const auto cams = testing::RingCameras();
  std::vector<Rigid3d> poses;
  for (int f = 0; f < 4; ++f) poses.push_back(testing::Turn(12.0 * f, {0.02, 0.01}));
  const auto cap = dir / "capture";
  testing::WriteAnalyticCapture(cap, cams, testing::Figure(), poses);

  const CommandResult h = Mmt("hull --capture " + cap.string() + " --sequence turntable --frame 2 --voxel 10mm --out " + (dir / "h.ply").string() +
                              " --grid " + (dir / "h.occ").string() + " --csp " + (dir / "c.ply").string() + " --json " + (dir / "h.json").string());
  ASSERT_EQ(h.code, 0) << h.out;
  const hull::SurfaceCloud s = hull::ReadSurfacePly(dir / "h.ply");
  EXPECT_GT(s.points.size(), 1000u);
  const hull::OccupancyGrid g = hull::ReadOccupancy(dir / "h.occ");
  EXPECT_DOUBLE_EQ(g.voxel, 0.01);
  // The capture names no volume: the cameras' common field of view above the floor is carved.
  const hull::HullVolume fov = hull::CommonFieldOfView(cams, 3);
  EXPECT_EQ(g.nx, static_cast<int>(std::lround((fov.max.x() - fov.min.x()) / 0.01)));
  EXPECT_DOUBLE_EQ(g.origin.z(), 0.0);
  EXPECT_NE(h.out.find("common field of view"), std::string::npos) << h.out;
  // Every surface voxel of the PLY is an occupied voxel of the grid.
  for (size_t i = 0; i < s.points.size(); i += 13) {
    const Eigen::Vector3d q = (s.points[i].cast<double>() - g.origin) / g.voxel;
    EXPECT_TRUE(g.Get(static_cast<int>(q.x()), static_cast<int>(q.y()), static_cast<int>(q.z())));
  }
  const auto hj = nlohmann::json::parse(ReadTextFile(dir / "h.json"));
  EXPECT_EQ(hj["stage"], "hull");
  EXPECT_GT(hj["metrics"]["csps"].get<double>(), 100.0);

  const CommandResult m = Mmt("model turntable --capture " + cap.string() + " --out " + (dir / "model").string() +
                              " --no-loop-closure --strategy csp --refined-voxel 10mm --json " + (dir / "m.json").string());
  ASSERT_EQ(m.code, 0) << m.out;
  const std::string motions = ReadTextFile(dir / "model/turntable/motions.csv");
  const auto lines = SplitLines(motions);
  ASSERT_EQ(lines.size(), 4u) << "header and three pairs";
  for (size_t p = 1; p < lines.size(); ++p) {
    // pair,from,to,angle_deg,...
    std::string line(lines[p]);
    for (int n = 0; n < 3; ++n) line = line.substr(line.find(',') + 1);
    EXPECT_NEAR(std::stod(line.substr(0, line.find(','))), 12.0, 0.3) << lines[p];
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "model/turntable/refined_hull.ply"));
  const auto mj = nlohmann::json::parse(ReadTextFile(dir / "m.json"));
  EXPECT_EQ(mj["metrics"]["frames"], 4);

  // A capture folder without the sequence: one line naming the folder and the field.
  const CommandResult bad = Mmt("model turntable --capture " + cap.string() + " --sequence walk --out " + (dir / "m2").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("sequence: no sequence 'walk'"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "m2" / "turntable"));
}

// mmt bench hull writes the keys issue 4 names (on the small scene, no sweeps).
TEST(Cli, BenchHullWritesItsKeys) {
  testing::TempDir dir;
  const std::string scene = std::string(::mmt::testing::SourceDir()) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult r =
      Mmt("bench hull --scene " + scene + " --no-sweep --repeats 1 --cache " + (dir / "cache").string() + " --json " + (dir / "b.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "b.json"));
  EXPECT_EQ(j["stage"], "hull");
  ASSERT_TRUE(HasNumericMetrics(j, {"rot_err_deg_mean", "rot_err_deg_max", "loop_drift_deg", "trans_err_mm_mean", "hull_iou", "refined_iou",
                                    "refined_dist_mm_mean", "refined_dist_mm_p95", "hull_ms", "dense_ms"}));
  EXPECT_GT(j["metrics"]["hull_iou"].get<double>(), 0.3);
  EXPECT_LE(j["metrics"]["hull_iou"].get<double>(), 1.0);
  EXPECT_GT(j["metrics"]["hull_ms"].get<double>(), 0.0);
}

// mmt bench mesh writes the keys issue 7 names (quick scene, true occupancy, no sweep), and the
// mesh of the true surface meets the topology goals.
TEST(Cli, BenchMeshWritesItsKeys) {
  testing::TempDir dir;
  const std::string scene = std::string(::mmt::testing::SourceDir()) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult r = Mmt("bench mesh --scene " + scene + " --no-sweep --cache " + (dir / "cache").string() + " --model-dir " +
                              (dir / "none").string() + " --json " + (dir / "b.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "b.json"));
  EXPECT_EQ(j["stage"], "mesh");
  ASSERT_TRUE(HasNumericMetrics(
      j, {"dist_mm_mean", "dist_mm_max", "min_angle_ok_fraction", "closed_manifold", "self_intersections", "bend_volume_change", "ms_total"}));
  EXPECT_EQ(j["metrics"]["closed_manifold"], 1);
  EXPECT_EQ(j["metrics"]["self_intersections"], 0);
  EXPECT_LT(j["metrics"]["dist_mm_mean"].get<double>(), 1.5);
  EXPECT_LT(std::abs(j["metrics"]["bend_volume_change"].get<double>()), 0.05);
}

// mmt bench render writes the keys issue 8 names (quick scene, true mesh and motion, no figure):
// the fast renderer reproduces the reference, beats the voxel baseline and leaves few holes. Then
// mmt render on the same capture writes frames, provenance, hole masks, a video and render.json,
// and bad input is one line naming the option.
TEST(Cli, RenderAndBenchRender) {
  testing::TempDir dir;
  const std::string scene = std::string(::mmt::testing::SourceDir()) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult b = Mmt("bench render --scene " + scene + " --frames 2 --source-frames 6 --no-figure --cache " + (dir / "cache").string() +
                              " --model-dir " + (dir / "none").string() + " --json " + (dir / "r.json").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "r.json"));
  EXPECT_EQ(j["stage"], "render");
  ASSERT_TRUE(HasNumericMetrics(
      j, {"psnr_db", "ssim", "psnr_voxel_db", "psnr_mesh_db", "psnr_ulr_db", "hole_fraction", "ms_per_frame", "ms_step1", "ms_step2", "ms_step3",
          "ms_step4", "reference_ms_per_frame", "psnr_superres_db", "ms_superres_solve", "ms_per_frame_superres", "superres_observed_fraction"}));
  EXPECT_LE(j["metrics"]["reference_max_diff"].get<double>(), 1.0);
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), j["metrics"]["psnr_voxel_db"].get<double>());
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), 18.0);
  EXPECT_GT(j["metrics"]["ssim"].get<double>(), 0.5);
  EXPECT_LT(j["metrics"]["hole_fraction"].get<double>(), 0.1);

  const auto cap = dir / "cache" / "quick" / "subject1";
  const std::string bvh = (cap / "truth" / "turntable" / "motion.bvh").string();
  const auto out = dir / "render";
  const CommandResult r =
      Mmt("render --truth --source " + (cap / "turntable").string() + " --motion " + bvh + " --camera orbit --frames 3 --n 4 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* sub : {"frames", "provenance", "holes"})
    for (int i = 0; i < 3; ++i) {
      const auto png = out / sub / ("00000" + std::to_string(i) + ".png");
      EXPECT_FALSE(cv::imread(png.string()).empty()) << png;
    }
  EXPECT_FALSE(std::filesystem::exists(out / "frames" / "000003.png"));
  EXPECT_GT(std::filesystem::file_size(out / "video.mp4"), 0u);
  const auto rj = nlohmann::json::parse(ReadTextFile(out / "render.json"));
  EXPECT_EQ(rj["metrics"]["frames"], 3);
  ASSERT_TRUE(HasNumericMetrics(rj, {"hole_fraction", "ms_per_frame", "ms_step1", "ms_step2", "ms_step3", "ms_step4"}));
  // What was asked (the settings away from their defaults) beside every setting as used, and the
  // job's phases.
  EXPECT_EQ(rj["requested"], nlohmann::json({{"n", "4"}}));
  EXPECT_EQ(rj["config"]["n"], 4);
  EXPECT_EQ(rj["config"]["weighting"], "paper");
  EXPECT_EQ(rj["config"]["antialias_edges"], 1);
  for (const char* phase : {"load", "sources", "setup", "frames"}) EXPECT_TRUE(rj["timings_ms"][phase].is_number()) << phase;
  // mmt render --list prints the registry: every setting with the option that sets it.
  const CommandResult list = Mmt("render --list");
  ASSERT_EQ(list.code, 0) << list.out;
  for (const char* s :
       {"weighting", "n", "antialias_edges", "--hard-silhouette", "psf_sigma_px", "depth_tolerance_m", "--depth-tolerance-m", "ulr", "textured_mesh"})
    EXPECT_NE(list.out.find(s), std::string::npos) << s << " in\n" << list.out;
  // Provenance: every body pixel a source fed names a camera of the rig (red = camera + 1).
  const cv::Mat prov = cv::imread((out / "provenance" / "000001.png").string());
  int fed = 0;
  for (int y = 0; y < prov.rows; ++y)
    for (int x = 0; x < prov.cols; ++x) {
      const cv::Vec3b p = prov.at<cv::Vec3b>(y, x);  // BGR
      if (p[0] != 255) continue;
      ++fed;
      EXPECT_GE(p[2], 1);
      EXPECT_LE(p[2], 4);
    }
  EXPECT_GT(fed, 100);
  // A synthetic capture: the exact images beside the frames, with PSNR in render.json.
  EXPECT_FALSE(cv::imread((out / "truth" / "000002.png").string()).empty());
  EXPECT_FALSE(cv::imread((out / "parts" / "000002.png").string()).empty());
  EXPECT_EQ(capture::ReadRig(out / "cameras.yaml").size(), 3);  // the virtual camera of every frame
  ASSERT_TRUE(HasNumericMetrics(rj, {"psnr_db", "ssim", "psnr_db.frame0"}));
  EXPECT_GT(rj["metrics"]["psnr_db"].get<double>(), 15.0);
  // mmt view of the render folder, headless: one frame's grid; a frame past the end is refused.
  const CommandResult v = Mmt("view " + out.string() + " --frame 1 --size 500 --snapshot " + (dir / "rv.png").string());
  ASSERT_EQ(v.code, 0) << v.out;
  EXPECT_FALSE(cv::imread((dir / "rv.png").string()).empty());
  const CommandResult v9 = Mmt("view " + out.string() + " --frame 9 --snapshot " + (dir / "rv9.png").string());
  EXPECT_EQ(v9.code, 1);
  EXPECT_NE(v9.out.find("--frame"), std::string::npos) << v9.out;

  const CommandResult bad =
      Mmt("render --truth --source " + (cap / "turntable").string() + " --motion " + bvh + " --camera rig:9 --out " + (dir / "bad").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("--camera rig:9"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad" / "render.json"));
  const CommandResult nomesh = Mmt("render --model " + (dir / "nomodel").string() + " --source " + (cap / "turntable").string() + " --motion " + bvh +
                                   " --out " + (dir / "bad2").string());
  EXPECT_EQ(nomesh.code, 1);
  EXPECT_NE(nomesh.out.find("model.yaml"), std::string::npos) << nomesh.out;
}

}  // namespace
}  // namespace mmt
