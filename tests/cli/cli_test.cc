// The mmt executable end to end: help, version, motion info/convert, rig, bench JSON, bad input.

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <csignal>
#include <initializer_list>
#include <opencv2/imgcodecs.hpp>
#include <unistd.h>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "../support/analytic_scene.h"
#include "../support/mmt_command.h"
#include "../support/realdata.h"
#include "../support/temp_dir.h"
#include "mmt/body/exercise.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/rig.h"
#include "mmt/model/kinematic.h"
#include "mmt/hull/hull_io.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/text.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/raster/mesh_io.h"

namespace mmt {
namespace {

using testing::CommandResult;
using testing::Mmt;

// Whether the record's metrics hold every key, each a number (failures name the key).
bool HasNumericMetrics(const nlohmann::json& record, std::initializer_list<const char*> keys) {
  bool ok = true;
  for (const char* k : keys) {
    const bool good = record["metrics"].contains(k) && record["metrics"][k].is_number();
    EXPECT_TRUE(good) << k;
    ok = ok && good;
  }
  return ok;
}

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
  EXPECT_NE(r.out.find("joints:     9"), std::string::npos) << r.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "info.json"));
  for (const char* k : {"stage", "scene", "config", "metrics", "timings_ms"}) EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_EQ(j["metrics"]["frames"], 80);
  EXPECT_EQ(j["metrics"]["joints"], 9);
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
  const std::string scene = std::string(MMT_SOURCE_DIR) + "/datasets_synthetic/scenes/quick.yaml";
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
  const std::string scene = std::string(MMT_SOURCE_DIR) + "/datasets_synthetic/scenes/quick.yaml";
  int kills = 0;
  for (int delay_ms : {300, 700, 1100}) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      execl(MMT_EXECUTABLE, MMT_EXECUTABLE, "synth", "--scene", scene.c_str(), "--out", dir.path().c_str(), "--threads", "1",
            static_cast<char*>(nullptr));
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
  EXPECT_EQ(g.nx, 200);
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
  const CommandResult m = Mmt("model build --capture " + cap.string() + " --out " + out.string() +
                              " --alternations 1 --base-points 400 --moving-points 60 --solver-iterations 8 --refined-voxel 8mm --turntable-points 400 --search 80 --evaluate --json " + (dir / "m.json").string());
  ASSERT_EQ(m.code, 0) << m.out;
  const model::KinematicModel km = model::ReadKinematicModel(out);
  km.body.Check();
  std::array<int, body::kNumParts> count{};
  for (uint8_t l : km.labels) ++count[l];
  for (int p = 0; p < body::kNumParts; ++p) EXPECT_GT(count[p], 0) << body::PartName(p);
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
  const CommandResult b = Mmt("bench track --scene " + scene.string() + " --effects-scene none --subjects subject1 --motions throw"
                              " --cache " + (dir / "cache").string() + " --model-dir " + (dir / "models").string() +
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

// mmt bench hull writes the keys issue 4 names (on the small scene, no sweeps).
TEST(Cli, BenchHullWritesItsKeys) {
  testing::TempDir dir;
  const std::string scene = std::string(MMT_SOURCE_DIR) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult r = Mmt("bench hull --scene " + scene + " --no-sweep --repeats 1 --cache " + (dir / "cache").string() + " --json " +
                              (dir / "b.json").string());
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
  const std::string scene = std::string(MMT_SOURCE_DIR) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult r = Mmt("bench mesh --scene " + scene + " --no-sweep --cache " + (dir / "cache").string() + " --model-dir " +
                              (dir / "none").string() + " --json " + (dir / "b.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "b.json"));
  EXPECT_EQ(j["stage"], "mesh");
  ASSERT_TRUE(HasNumericMetrics(j, {"dist_mm_mean", "dist_mm_max", "min_angle_ok_fraction", "closed_manifold", "self_intersections",
                                    "bend_volume_change", "ms_total"}));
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
  const std::string scene = std::string(MMT_SOURCE_DIR) + "/datasets_synthetic/scenes/quick.yaml";
  const CommandResult b = Mmt("bench render --scene " + scene + " --frames 2 --source-frames 6 --no-figure --cache " + (dir / "cache").string() +
                              " --model-dir " + (dir / "none").string() + " --json " + (dir / "r.json").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "r.json"));
  EXPECT_EQ(j["stage"], "render");
  ASSERT_TRUE(HasNumericMetrics(j, {"psnr_db", "ssim", "psnr_voxel_db", "psnr_mesh_db", "psnr_ulr_db", "hole_fraction", "ms_per_frame", "ms_step1",
                                    "ms_step2", "ms_step3", "ms_step4", "reference_ms_per_frame"}));
  EXPECT_LE(j["metrics"]["reference_max_diff"].get<double>(), 1.0);
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), j["metrics"]["psnr_voxel_db"].get<double>());
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), 18.0);
  EXPECT_GT(j["metrics"]["ssim"].get<double>(), 0.5);
  EXPECT_LT(j["metrics"]["hole_fraction"].get<double>(), 0.1);

  const auto cap = dir / "cache" / "quick" / "subject1";
  const std::string bvh = (cap / "truth" / "turntable" / "motion.bvh").string();
  const auto out = dir / "render";
  const CommandResult r = Mmt("render --truth --source " + (cap / "turntable").string() + " --motion " + bvh + " --camera orbit --frames 3 --out " +
                              out.string());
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

  const CommandResult bad = Mmt("render --truth --source " + (cap / "turntable").string() + " --motion " + bvh + " --camera rig:9 --out " +
                                (dir / "bad").string());
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.out.find("--camera rig:9"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad" / "render.json"));
  const CommandResult nomesh = Mmt("render --model " + (dir / "nomodel").string() + " --source " + (cap / "turntable").string() + " --motion " + bvh +
                                   " --out " + (dir / "bad2").string());
  EXPECT_EQ(nomesh.code, 1);
  EXPECT_NE(nomesh.out.find("model.yaml"), std::string::npos) << nomesh.out;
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
  EXPECT_LT(j["metrics"]["mpjpe_mm"].get<double>(), 150.0);  // 8 cameras at 256x192: coarse, but tracked
  EXPECT_GT(j["metrics"]["psnr_db"].get<double>(), 15.0);
  for (const char* f : {"config.json", "scene.yaml", "report.md", "demo.json", "subjects.png", "model/subject1/model.yaml", "model/subject1/mesh.ply",
                        "track/subject1_throw.bvh", "track/subject1_kungfu.bvh", "transfer/subject1_throw/transfer_rig0.mp4",
                        "transfer/subject1_throw/transfer_orbit.mp4", "transfer/subject1_throw/figure6.png", "transfer/subject1_kungfu/motion_retargeted.bvh",
                        "transfer/subject1_kungfu/render_orbit/render.json"}) {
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
  const CommandResult t = Mmt("transfer --model " + (run / "model" / "subject1").string() + " --source " + (run / "captures" / "subject1" / "turntable").string() +
                              " --motion " + bvh.string() + " --performer-model " + truth.string() + " --camera rig:0 --frames 60 --no-charts --out " + tout.string());
  ASSERT_EQ(t.code, 0) << t.out;
  const auto tj = nlohmann::json::parse(ReadTextFile(tout / "transfer.json"));
  ASSERT_TRUE(HasNumericMetrics(tj, {"foot_skate_mm_s", "foot_skate_mm_s_retargeted", "planted_s"}));
  EXPECT_GT(tj["metrics"]["planted_s"].get<double>(), 3.0);  // both feet, nearly the whole 2 s
  EXPECT_NEAR(tj["metrics"]["foot_skate_mm_s"].get<double>(), 4 * amp * hz * 1000, 15.0);
  EXPECT_LT(tj["metrics"]["foot_skate_mm_s_retargeted"].get<double>(), 0.5 * tj["metrics"]["foot_skate_mm_s"].get<double>());
  EXPECT_LT(tj["metrics"]["foot_skate_mm_s_retargeted"].get<double>(), 10.0);
  EXPECT_TRUE(std::filesystem::exists(tout / "render_rig0" / "video.mp4"));
  const CommandResult missing = Mmt("transfer --model " + (dir / "none").string() + " --source " + (run / "captures" / "subject1" / "turntable").string() +
                                    " --motion " + bvh.string() + " --out " + (dir / "t2").string());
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

}  // namespace
}  // namespace mmt
