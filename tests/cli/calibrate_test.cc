// mmt calibrate and mmt rig import end to end, against the synthetic world's
// exact rig: the board sequence of datasets_synthetic/scenes/calibration.yaml
// rendered by mmt bench calibrate
// (--write-images), calibrated again from the image files by the commands a
// user runs, and the results compared with the true rig the bench wrote beside
// the images.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../support/mmt_command.h"
#include "../support/temp_dir.h"
#include "mmt/capture/png.h"
#include "mmt/capture/rig.h"
#include "mmt/core/rotation.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::Mmt;

nlohmann::json Metrics(const fs::path& json) { return nlohmann::json::parse(std::ifstream(json))["metrics"]; }

// One rendering for the three steps (ctest runs every test case in a process of
// its own): 80 board poses, the coarse floor board's view and then the fine
// carried board shown ten times to each camera.
TEST(CalibrateCli, BoardImagesOfTheBenchCalibratedAgainByTheCommands) {
  ::mmt::testing::TempDir dir;
  const fs::path images = dir.path() / "images";
  const auto bench =
      Mmt("bench calibrate --views 80 --no-sweep --write-images " + images.string() + " --json " + (dir.path() / "bench.json").string());
  ASSERT_EQ(bench.code, 0) << bench.out;
  const nlohmann::json m = Metrics(dir.path() / "bench.json");
  for (const char* key : {"focal_err_pct", "principal_err_px", "rot_err_deg", "pos_err_mm", "rms_px", "ms_total", "floor_board_cameras"})
    ASSERT_TRUE(m.contains(key)) << key;
  EXPECT_GE(m["floor_board_cameras"].get<double>(), 2.0);  // the world needs the floor board seen
  EXPECT_TRUE(fs::exists(images / "floor_points.yaml"));
  // 80 poses and 0.2 px of corner noise: the worst camera within about twice
  // what the sweep of docs/calibration.md measured with the coarse board alone
  // there (0.32 degrees, 3.3 mm, 0.09 %, 3.1 px); the residuals at the noise's
  // size (a corner's error is 2-D: sqrt(2) x 0.2 px, and the detector's own).
  EXPECT_LT(m["rot_err_deg"].get<double>(), 0.6);
  EXPECT_LT(m["pos_err_mm"].get<double>(), 7.0);
  EXPECT_LT(m["focal_err_pct"].get<double>(), 0.3);
  EXPECT_LT(m["principal_err_px"].get<double>(), 6.0);
  EXPECT_GT(m["rms_px"].get<double>(), 0.2);
  EXPECT_LT(m["rms_px"].get<double>(), 0.6);

  {
    SCOPED_TRACE("mmt calibrate intrinsics");
    const fs::path out = dir.path() / "cam00_est.yaml";
    const auto r =
        Mmt("calibrate intrinsics --images '" + (images / "cam00" / "*.png").string() + "' --board checkerboard:17x12:55mm --distortion k1k2 --out " +
            out.string() + " --json " + (dir.path() / "cam00.json").string());
    ASSERT_EQ(r.code, 0) << r.out;
    // Views shown to other cameras are grey frames here, and the first holds
    // the floor board: dropped, with the reason.
    EXPECT_NE(r.out.find("dropped: no 17 x 12 checkerboard found"), std::string::npos) << r.out;
    const capture::Camera truth = capture::ReadRig(images / "cam00.yaml")[0];
    const capture::Camera est = capture::ReadRig(out)[0];
    EXPECT_NEAR(est.fx / truth.fx, 1.0, 0.01);
    EXPECT_NEAR(est.fy / truth.fy, 1.0, 0.01);
    EXPECT_NEAR(est.cx, truth.cx, 6.0);
    EXPECT_NEAR(est.cy, truth.cy, 6.0);
    EXPECT_NEAR(est.distortion[0], truth.distortion[0], 0.05);
    EXPECT_TRUE(fs::exists(dir.path() / "cam00_est_coverage.png"));
    const nlohmann::json mi = Metrics(dir.path() / "cam00.json");
    for (const char* key : {"rms_px", "images_used", "fx", "fy", "cx", "cy", "k1", "k2", "p1", "p2", "k3"}) EXPECT_TRUE(mi.contains(key)) << key;
  }

  SCOPED_TRACE("mmt calibrate rig");
  const capture::Rig truth = capture::ReadRig(images / "rig.yaml");
  std::string cameras;
  for (const capture::Camera& c : truth.cameras) cameras += (cameras.empty() ? "" : ",") + (images / (c.name + ".yaml")).string();
  const fs::path out = dir.path() / "rig_est.yaml";
  const auto r = Mmt("calibrate rig --cameras " + cameras + " --board-images '" + (images / "{camera}" / "*.png").string() +
                     "' --board checkerboard:17x12:55mm --floor-board checkerboard:9x6:100mm --floor-view 0 --out " + out.string() + " --json " +
                     (dir.path() / "rig.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find(": floor board found in"), std::string::npos) << r.out;
  // Without the view it lies in: refused before any image is read, nothing written.
  const fs::path refused = dir.path() / "refused.yaml";
  const auto no_view = Mmt("calibrate rig --cameras " + cameras + " --board-images '" + (images / "{camera}" / "*.png").string() +
                           "' --board checkerboard:17x12:55mm --floor-board checkerboard:9x6:100mm --out " + refused.string());
  EXPECT_EQ(no_view.code, 1) << no_view.out;
  EXPECT_NE(no_view.out.find("--floor-board: needs --floor-view"), std::string::npos) << no_view.out;
  EXPECT_FALSE(fs::exists(refused));
  // The floor board lies at the world's origin (its first corner), so the
  // calibrated world is the true one: each camera within 0.3 degrees and 10
  // mm of the truth, true intrinsics held.
  const capture::Rig est = capture::ReadRig(out);
  ASSERT_EQ(est.size(), truth.size());
  for (int k = 0; k < truth.size(); ++k) {
    EXPECT_LT(RotationAngleBetween(est[k].cam_from_world.rotation, truth[k].cam_from_world.rotation) * 180 / M_PI, 0.3) << truth[k].name;
    EXPECT_LT(1000 * (est[k].CenterInWorld() - truth[k].CenterInWorld()).norm(), 10.0) << truth[k].name;
  }
  const nlohmann::json mr = Metrics(dir.path() / "rig.json");
  EXPECT_LT(mr["rms_px"].get<double>(),
            0.5);  // the detector's own error on these images
  EXPECT_TRUE(fs::exists(dir.path() / "rig_est_targets.yaml"));
  const auto view = Mmt("view " + out.string() + " --snapshot " + (dir.path() / "rig.png").string() + " --size 640");
  ASSERT_EQ(view.code, 0) << view.out;
  EXPECT_GT(fs::file_size(dir.path() / "rig.png"), 10000u);
}

// Without the detector and without noise (the corners' exact projections), the
// intrinsics and the adjustment give back the true rig: what is left is the
// solver's tolerance, not the method's.
TEST(CalibrateCli, ExactCornersGiveBackTheTrueRig) {
  ::mmt::testing::TempDir dir;
  const auto bench = Mmt("bench calibrate --projected-corners --corner-noise 0 --distortion k1k2 --views 40 --no-sweep --json " +
                         (dir.path() / "bench.json").string());
  ASSERT_EQ(bench.code, 0) << bench.out;
  const nlohmann::json m = Metrics(dir.path() / "bench.json");
  EXPECT_LT(m["rot_err_deg"].get<double>(), 1e-4);
  EXPECT_LT(m["world_rot_err_deg"].get<double>(), 1e-4);
  EXPECT_LT(m["pos_err_mm"].get<double>(), 1e-3);
  EXPECT_LT(m["focal_err_pct"].get<double>(), 1e-5);
  EXPECT_LT(m["principal_err_px"].get<double>(), 1e-3);
  EXPECT_LT(m["rms_px"].get<double>(), 1e-4);
  EXPECT_EQ(m["detection_rms_px"].get<double>(), 0.0);
  // Every camera saw boards (the floor view, its own ten, its neighbours').
  EXPECT_GE(m["boards_found"].get<double>(), 8 * 6);
  // With 0.2 px of noise the same poses give errors of the size the covariance
  // predicts, not a bias: the worst camera's rotation under 3 standard
  // deviations of the worst one's (in the floor board's world).
  const auto noisy =
      Mmt("bench calibrate --projected-corners --distortion k1k2 --views 40 --no-sweep --json " + (dir.path() / "noisy.json").string());
  ASSERT_EQ(noisy.code, 0) << noisy.out;
  const nlohmann::json n = Metrics(dir.path() / "noisy.json");
  EXPECT_GT(n["world_rot_err_deg"].get<double>(), 0.0);
  EXPECT_LT(n["world_rot_err_deg"].get<double>(), 3 * n["world_rot_std_deg"].get<double>());
  EXPECT_NEAR(n["rms_px"].get<double>(), 0.2 * std::sqrt(2.0), 0.03);
}

// A calibration whose transforms are the inverse of what the format says is
// refused by the reprojection check, not written.
TEST(CalibrateCli, ImportRefusesAnInvertedCalibration) {
  ::mmt::testing::TempDir dir;
  ASSERT_EQ(Mmt("rig generate --out " + (dir.path() / "rig.yaml").string()).code, 0);
  const fs::path toml = dir.path() / "Calib.toml";
  ASSERT_EQ(Mmt("rig export " + (dir.path() / "rig.yaml").string() + " --to pose2sim --out " + toml.string()).code, 0);
  // Points on the floor and at 1 m, and their exact pixels in every camera; a
  // grey image each.
  const capture::Rig truth = capture::ReadRig(dir.path() / "rig.yaml");
  for (const capture::Camera& c : truth.cameras) {
    const std::vector<uint8_t> grey(static_cast<size_t>(c.width) * c.height, 128);
    capture::WritePng(dir.path() / (c.name + ".png"), c.width, c.height, 1, grey.data());
  }
  std::ofstream pts(dir.path() / "points.yaml");
  pts.precision(17);
  pts << "points:\n";
  const std::vector<Eigen::Vector3d> xs = {{-0.5, -0.5, 0}, {0.5, -0.5, 0}, {0.5, 0.5, 0}, {-0.5, 0.5, 0}, {0, 0, 1}, {0.3, -0.2, 1.5}};
  for (size_t i = 0; i < xs.size(); ++i) pts << "  p" << i << ": [" << xs[i].x() << ", " << xs[i].y() << ", " << xs[i].z() << "]\n";
  pts << "cameras:\n";
  for (const capture::Camera& c : truth.cameras) {
    pts << "  " << c.name << ":\n";
    for (size_t i = 0; i < xs.size(); ++i) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.Project(xs[i], &px));
      pts << "    p" << i << ": [" << px.x() << ", " << px.y() << "]\n";
    }
  }
  pts.close();
  const auto good = Mmt("rig import --from pose2sim " + toml.string() + " --points " + (dir.path() / "points.yaml").string() + " --out " +
                        (dir.path() / "good.yaml").string());
  ASSERT_EQ(good.code, 0) << good.out;
  // The imported rig against the points, drawn on each camera's first board
  // image; and against the rig it came from (a round trip through Pose2Sim's
  // file: nothing moves).
  const auto check = Mmt("rig check " + (dir.path() / "good.yaml").string() + " --points " + (dir.path() / "points.yaml").string() + " --images '" +
                         (dir.path() / "{camera}.png").string() + "' --picture " + (dir.path() / "check.png").string() +
                         " --tile-height 120 --json " + (dir.path() / "check.json").string());
  ASSERT_EQ(check.code, 0) << check.out;
  EXPECT_LT(Metrics(dir.path() / "check.json")["rms_px"].get<double>(), 1e-6);
  EXPECT_GT(fs::file_size(dir.path() / "check.png"), 1000u);
  const auto cmp = Mmt("rig compare " + (dir.path() / "good.yaml").string() + " " + (dir.path() / "rig.yaml").string() + " --json " +
                       (dir.path() / "cmp.json").string());
  ASSERT_EQ(cmp.code, 0) << cmp.out;
  const nlohmann::json cm = Metrics(dir.path() / "cmp.json");
  EXPECT_LT(std::abs(cm["dfx_px.cam00"].get<double>()), 1e-9);
  EXPECT_LT(cm["centre_mm.cam03"].get<double>(), 1e-6);
  EXPECT_LT(cm["corner_px.cam07"].get<double>(), 1e-6);
  // Every camera's transform inverted in the file (translation and rotation of
  // world_from_cam).
  capture::Rig inverted = truth;
  for (capture::Camera& c : inverted.cameras) c.cam_from_world = c.cam_from_world.Inverse();
  capture::WriteRig(inverted, dir.path() / "inverted.yaml");
  const fs::path bad_toml = dir.path() / "Calib_inverted.toml";
  ASSERT_EQ(Mmt("rig export " + (dir.path() / "inverted.yaml").string() + " --to pose2sim --out " + bad_toml.string()).code, 0);
  const fs::path bad_out = dir.path() / "bad.yaml";
  const auto bad =
      Mmt("rig import --from pose2sim " + bad_toml.string() + " --points " + (dir.path() / "points.yaml").string() + " --out " + bad_out.string());
  EXPECT_NE(bad.code, 0) << bad.out;
  EXPECT_NE(bad.out.find("look inverted"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(bad_out));
}

}  // namespace
}  // namespace mmt
