// Rig calibration against exact ground truth: the paper's studio, a board moved through its capture
// volume (corners projected through the true lenses, Gaussian noise of a stated sigma added) and
// points of known coordinates; the poses found again to the tolerances stated per test. The hard
// cases: coplanar points, a view one camera alone saw, a camera that cannot be posed, a board seen
// edge-on.

#include "mmt/calib/rig_calibration.h"

#include <gtest/gtest.h>

#include <random>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"

namespace mmt::calib {
namespace {

using capture::Camera;
using capture::Rig;

Rig StudioRig() {
  Rig rig = capture::GenerateRig();  // 8 cameras, 640 x 480, f 600
  for (int k = 0; k < rig.size(); ++k) {
    rig.cameras[k].distortion = {-0.12 + 0.01 * k, 0.05, 0.0004, -0.0003, 0, 0, 0, 0};
    rig.cameras[k].cx += 1.5 * k - 4;
  }
  return rig;
}

// The world a board-only calibration recovers: the floor view's board frame turned about x.
Rigid3d CalibratedWorldFromTrueWorld(const Rigid3d& world_from_floor_board) {
  const Rigid3d calworld_from_board(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), Eigen::Vector3d::Zero());
  return calworld_from_board * world_from_floor_board.Inverse();
}

struct Synthetic {
  BoardObservations obs;
  std::vector<Rigid3d> world_from_board;
};

// `views` board poses: view 0 lying on the floor at the centre (printed side up), the rest standing
// in the capture volume (centre within 0.9 m, 0.4 to 1.6 m high) turned to a random azimuth and
// tilted up to 30 degrees. A camera sees a view when it faces the printed side at under 70 degrees
// and every corner falls in its image; corners then get N(0, sigma) pixels of noise.
Synthetic MakeBoardViews(const Rig& rig, const BoardSpec& board, int views, double sigma, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, sigma);
  const std::vector<Eigen::Vector3d> corners = board.Corners();
  const Eigen::Vector3d half(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  Synthetic s;
  s.obs.board = board;
  s.obs.detections.assign(rig.size(), {});
  for (int v = 0; v < views; ++v) {
    Rigid3d pose;
    if (v == 0) {
      const Eigen::Matrix3d r = Eigen::Vector3d(1, -1, -1).asDiagonal();  // z into the floor
      pose = Rigid3d(r, Eigen::Vector3d(0.05, -0.03, 0) - r * half);
    } else {
      const double az = M_PI * u(rng);
      // Stands upright: board x horizontal, board y down, z (away from the printed side) along the azimuth.
      const Eigen::Vector3d z(std::cos(az), std::sin(az), 0), y(0, 0, -1);
      Eigen::Matrix3d r;
      r.col(0) = y.cross(z);
      r.col(1) = y;
      r.col(2) = z;
      r = AngleAxisToRotation<double>(Eigen::Vector3d(0.5 * u(rng), 0.5 * u(rng), 0.3 * u(rng))) * r;
      const double rad = 0.9 * std::sqrt(0.5 + 0.5 * u(rng)), phi = M_PI * u(rng);
      const Eigen::Vector3d centre(rad * std::cos(phi), rad * std::sin(phi), 1.0 + 0.6 * u(rng));
      pose = Rigid3d(r, centre - r * half);
    }
    s.world_from_board.push_back(pose);
    for (int k = 0; k < rig.size(); ++k) {
      const Camera& c = rig[k];
      BoardDetection d;
      const Eigen::Vector3d in_board = pose.Inverse() * c.CenterInWorld();
      const double facing = -in_board.z() / in_board.norm();
      bool inside = facing > std::cos(70 * M_PI / 180);
      std::vector<Eigen::Vector2d> px;
      for (size_t i = 0; i < corners.size() && inside; ++i) {
        Eigen::Vector2d p;
        inside = c.Project(pose * corners[i], &p) && p.x() > 5 && p.y() > 5 && p.x() < c.width - 6 && p.y() < c.height - 6;
        px.push_back(p + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      if (inside) {
        for (size_t i = 0; i < corners.size(); ++i) d.ids.push_back(static_cast<int>(i));
        d.pixels = px;
      }
      s.obs.detections[k].push_back(d);
    }
  }
  return s;
}

double RotErrDeg(const Camera& a, const Camera& b) { return RotationAngleBetween(a.cam_from_world.rotation, b.cam_from_world.rotation) * 180 / M_PI; }
double PosErrMm(const Camera& a, const Camera& b) { return 1000 * (a.CenterInWorld() - b.CenterInWorld()).norm(); }

// The comparison's figures on rigs changed by known amounts: a camera turned 0.1 degrees about its
// y axis, and the same camera with its principal point moved by f x 0.1 degrees in u as well, which
// the images hardly tell apart (the ray error falls to what the turn changes towards the image's
// edges).
TEST(RigCalibration, CompareRigsMeasuresRotationAndRays) {
  const Rig truth = StudioRig();
  const RigErrors same = CompareRigs(truth, truth, true);
  EXPECT_LT(same.max_rot_err_deg, 1e-9);
  EXPECT_LT(same.max_ray_err_deg, 1e-9);
  EXPECT_LT(same.max_pos_err_mm, 1e-9);
  const double turn = 0.1 * M_PI / 180;
  Rig turned = truth;
  Camera& c = turned.cameras[3];
  const Eigen::Vector3d centre = c.CenterInWorld();
  c.cam_from_world.rotation = AngleAxisToRotation<double>(Eigen::Vector3d(0, turn, 0)) * c.cam_from_world.rotation;
  c.cam_from_world.translation = -c.cam_from_world.rotation * centre;
  const RigErrors e = CompareRigs(turned, truth, false);
  EXPECT_NEAR(e.rot_err_deg[3], 0.1, 1e-9);
  EXPECT_NEAR(e.ray_err_deg[3], 0.1, 1e-6);  // every ray turns with the camera
  EXPECT_LT(e.pos_err_mm[3], 1e-9);
  EXPECT_LT(e.rot_err_deg[2], 1e-9);
  // Turning about y moves the image by about f x turn in u: the principal point moved with it.
  Rig both = turned;
  both.cameras[3].cx -= both.cameras[3].fx * std::tan(turn);
  const RigErrors b = CompareRigs(both, truth, false);
  EXPECT_NEAR(b.rot_err_deg[3], 0.1, 1e-9);
  EXPECT_NEAR(b.principal_err_px[3], truth.cameras[3].fx * std::tan(turn), 1e-9);
  EXPECT_LT(b.ray_err_deg[3], 0.03);  // what is left (0.022): the turn's change of scale towards the edges
  EXPECT_GT(b.ray_err_deg[3], 1e-4);
}

TEST(RigCalibration, BoardSeenBySeveralCamerasRecoversThePaperRig) {
  const Rig truth = StudioRig();
  const BoardSpec board = ParseBoardSpec("checkerboard:7x5:60mm");
  const Synthetic s = MakeBoardViews(truth, board, 40, 0.2, 7);
  const RigCalibrationResult r = CalibrateRig(truth, &s.obs, nullptr);
  EXPECT_EQ(r.floor_view, 0);  // the floor view is the one every camera saw
  // In the world the floor board fixes (its own pose seen with noise: a common error of every camera).
  const Rigid3d to_cal = CalibratedWorldFromTrueWorld(s.world_from_board[0]);
  Rig want = truth;
  for (Camera& c : want.cameras) c.cam_from_world = c.cam_from_world * to_cal.Inverse();
  const RigErrors world = CompareRigs(r.rig, want, false);
  // The cameras relative to one another (the estimate aligned to the truth by their centres).
  const RigErrors relative = CompareRigs(r.rig, want, true);
  std::printf("world: %.4f deg %.2f mm; relative: %.4f deg %.2f mm (worst camera)\n", world.max_rot_err_deg, world.max_pos_err_mm,
              relative.max_rot_err_deg, relative.max_pos_err_mm);
  for (int k = 0; k < truth.size(); ++k) {
    // The covariance's standard deviations are of the size of the errors (within a factor of 5).
    EXPECT_LT(world.rot_err_deg[k], 5 * r.uncertainty[k].rotation_deg.norm() + 0.002) << truth[k].name;
    EXPECT_GT(r.uncertainty[k].centre_mm.norm(), 0.01);
  }
  EXPECT_LT(world.max_rot_err_deg, 0.15) << "degrees, sigma 0.2 px";
  EXPECT_LT(world.max_pos_err_mm, 10.0) << "mm, sigma 0.2 px";
  EXPECT_LT(relative.max_rot_err_deg, 0.05) << "degrees, sigma 0.2 px";
  EXPECT_LT(relative.max_pos_err_mm, 3.0) << "mm, sigma 0.2 px";
  // The noise as the residuals see it: a corner's error is 2-D, so sqrt(2) sigma.
  EXPECT_NEAR(r.rms_all_px, std::sqrt(2.0) * 0.2, 0.03);
}

// A second board lying on the floor (a coarse one, where the carried board is too fine to be found
// lying there) fixes the world as points: its corners at their places on the floor (z = 0, the
// first at the origin), the carried board's views pose the cameras to one another, and the rig
// comes out in the true world, not the carried board's.
TEST(RigCalibration, AFloorBoardFixesTheWorldAsKnownPoints) {
  const Rig truth = StudioRig();
  Synthetic s = MakeBoardViews(truth, ParseBoardSpec("checkerboard:7x5:60mm"), 40, 0.2, 7);
  for (int k = 0; k < truth.size(); ++k) s.obs.detections[k][0] = BoardDetection();  // view 0 shows the floor board instead
  const BoardSpec floor_board = ParseBoardSpec("checkerboard:6x4:150mm");
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.2);
  std::vector<std::string> names;
  std::vector<BoardDetection> found(truth.size());
  int seen = 0;
  for (int k = 0; k < truth.size(); ++k) {
    names.push_back(truth[k].name);
    const std::vector<Eigen::Vector3d> corners = floor_board.Corners();
    for (size_t i = 0; i < corners.size(); ++i) {
      Eigen::Vector2d p;
      if (!truth[k].Project(WorldFromFloorBoard() * corners[i], &p) || !truth[k].InImage(p)) continue;
      found[k].ids.push_back(static_cast<int>(i));
      found[k].pixels.push_back(p + Eigen::Vector2d(noise(rng), noise(rng)));
    }
    seen += found[k].found();
  }
  ASSERT_GE(seen, 3);
  const PointObservations floor = FloorBoardPoints(floor_board, names, found);
  ASSERT_EQ(floor.points.size(), 24u);
  EXPECT_EQ(floor.points.at("floor000"), Eigen::Vector3d::Zero());
  EXPECT_LT((floor.points.at("floor001") - Eigen::Vector3d(0.15, 0, 0)).norm(), 1e-12);  // along the columns
  EXPECT_LT((floor.points.at(FloorPointName(6)) - Eigen::Vector3d(0, -0.15, 0)).norm(), 1e-12);  // against the rows
  for (const auto& [name, x] : floor.points) EXPECT_EQ(x.z(), 0.0) << name;
  EXPECT_EQ(static_cast<int>(floor.pixels.size()), seen);

  const RigCalibrationResult r = CalibrateRig(truth, &s.obs, &floor);
  EXPECT_FALSE(r.view_used[0]);
  const RigErrors world = CompareRigs(r.rig, truth, false), relative = CompareRigs(r.rig, truth, true);
  std::printf("floor board seen by %d cameras; world: %.4f deg %.2f mm; relative: %.4f deg %.2f mm (worst camera)\n", seen, world.max_rot_err_deg,
              world.max_pos_err_mm, relative.max_rot_err_deg, relative.max_pos_err_mm);
  // As the floor view of the same board fixes it (BoardSeenBySeveralCamerasRecoversThePaperRig).
  EXPECT_LT(world.max_rot_err_deg, 0.15) << "degrees, sigma 0.2 px";
  EXPECT_LT(world.max_pos_err_mm, 10.0) << "mm, sigma 0.2 px";
  EXPECT_LT(relative.max_rot_err_deg, 0.05) << "degrees, sigma 0.2 px";
  EXPECT_LT(relative.max_pos_err_mm, 3.0) << "mm, sigma 0.2 px";
}

TEST(RigCalibration, RefinedIntrinsicsComeBack) {
  const Rig truth = StudioRig();
  const Synthetic s = MakeBoardViews(truth, ParseBoardSpec("checkerboard:7x5:60mm"), 40, 0.1, 11);
  Rig start = truth;
  for (Camera& c : start.cameras) {
    c.fx *= 1.01;
    c.fy *= 0.99;
    c.cx += 4;
    c.distortion[0] *= 0.8;
  }
  RigCalibrationOptions o;
  o.refine_intrinsics = true;
  const RigCalibrationResult r = CalibrateRig(start, &s.obs, nullptr, o);
  // Boards 3.5 m from the cameras fill a tenth of their view: the focal lengths and principal points
  // come back to within four of the standard deviations the covariance reports, the 1 % focal error
  // to under 0.3 %. (The distortion is weakly observed here; the residuals show the fit.)
  for (int k = 0; k < truth.size(); ++k) {
    const Eigen::Vector4d& sd = r.uncertainty[k].intrinsics_px;
    EXPECT_LT(std::abs(r.rig[k].fx - truth[k].fx), 4 * sd(0)) << truth[k].name;
    EXPECT_LT(std::abs(r.rig[k].fy - truth[k].fy), 4 * sd(1)) << truth[k].name;
    EXPECT_LT(std::abs(r.rig[k].cx - truth[k].cx), 4 * sd(2)) << truth[k].name;
    EXPECT_LT(std::abs(r.rig[k].cy - truth[k].cy), 4 * sd(3)) << truth[k].name;
    EXPECT_LT(std::abs(r.rig[k].fx / truth[k].fx - 1), 3e-3) << truth[k].name;
    EXPECT_EQ(r.rig[k].distortion[4], 0.0) << "a coefficient the model holds at zero stays zero";
    std::printf("%s: fx %+.2f (sd %.2f) cx %+.2f (sd %.2f) px\n", truth[k].name.c_str(), r.rig[k].fx - truth[k].fx, sd(0), r.rig[k].cx - truth[k].cx,
                sd(2));
  }
  EXPECT_NEAR(r.rms_all_px, std::sqrt(2.0) * 0.1, 0.02);
}

// Points of the floor (all z = 0: the coplanar case PnP must handle) seen by every camera.
PointObservations FloorPoints(const Rig& rig, double sigma, unsigned seed, double lift = 0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  PointObservations obs;
  int i = 0;
  for (double x : {-1.0, -0.3, 0.4, 1.1})
    for (double y : {-0.9, 0.2, 1.0}) obs.points["f" + std::to_string(i++)] = Eigen::Vector3d(x, y, i == 5 ? lift : 0.0);
  for (const Camera& c : rig.cameras)
    for (const auto& [name, x] : obs.points) {
      Eigen::Vector2d px;
      if (c.Project(x, &px) && c.InImage(px)) obs.pixels[c.name][name] = px + Eigen::Vector2d(noise(rng), noise(rng));
    }
  return obs;
}

TEST(RigCalibration, CoplanarAndNearlyCoplanarPointsPoseEveryCamera) {
  const Rig truth = StudioRig();
  for (double lift : {0.0, 0.05}) {  // all on the floor; one of twelve 5 cm up (the walkway's case)
    SCOPED_TRACE(lift);
    const PointObservations obs = FloorPoints(truth, 0.0, 3, lift);
    const RigCalibrationResult r = CalibrateRig(truth, nullptr, &obs);
    for (int k = 0; k < truth.size(); ++k) {
      EXPECT_LT(RotErrDeg(r.rig[k], truth[k]), 1e-6) << truth[k].name;
      EXPECT_LT(PosErrMm(r.rig[k], truth[k]), 1e-4) << truth[k].name;
    }
    EXPECT_LT(r.rms_all_px, 1e-6);
  }
  // With 0.5 px of noise: twelve points 3.5 m away, where a pixel is 6 mm across.
  const PointObservations noisy = FloorPoints(truth, 0.5, 5, 0.05);
  const RigCalibrationResult r = CalibrateRig(truth, nullptr, &noisy);
  // The errors are within three of the standard deviations the covariance reports.
  for (int k = 0; k < truth.size(); ++k) {
    EXPECT_LT(RotErrDeg(r.rig[k], truth[k]), 3 * r.uncertainty[k].rotation_deg.norm()) << truth[k].name;
    EXPECT_LT(PosErrMm(r.rig[k], truth[k]), 3 * r.uncertainty[k].centre_mm.norm()) << truth[k].name;
    EXPECT_LT(PosErrMm(r.rig[k], truth[k]), 40.0) << truth[k].name;
  }
}

TEST(RigCalibration, ACameraThatSeesNoneOfThePointsIsNamed) {
  const Rig truth = StudioRig();
  PointObservations obs = FloorPoints(truth, 0.0, 3);
  obs.pixels.erase("cam05");
  try {
    CalibrateRig(truth, nullptr, &obs);
    ADD_FAILURE() << "posed a camera that saw nothing";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera cam05 sees none of the points"), std::string::npos) << e.what();
  }
}

TEST(RigCalibration, AViewOneCameraAloneSawHelpsButCannotPoseAnotherCamera) {
  const Rig truth = StudioRig();
  const BoardSpec board = ParseBoardSpec("checkerboard:7x5:60mm");
  Synthetic s = MakeBoardViews(truth, board, 25, 0.1, 21);
  // A view seen by cam02 alone: kept, its board posed through cam02.
  int alone = -1;
  for (int v = 1; v < 25 && alone < 0; ++v)
    if (s.obs.detections[2][v].found()) alone = v;
  ASSERT_GE(alone, 0);
  for (int k = 0; k < truth.size(); ++k)
    if (k != 2) s.obs.detections[k][alone] = {};
  const RigCalibrationResult r = CalibrateRig(truth, &s.obs, nullptr);
  EXPECT_TRUE(r.view_used[alone]);
  const Rigid3d to_cal = CalibratedWorldFromTrueWorld(s.world_from_board[0]);
  for (int k = 0; k < truth.size(); ++k) {
    Camera want = truth[k];
    want.cam_from_world = truth[k].cam_from_world * to_cal.Inverse();
    EXPECT_LT(RotErrDeg(r.rig[k], want), 0.15) << truth[k].name;  // as with every view shared (above)
  }
  // cam06 keeps only views it alone saw (the floor view taken away too): no way to pose it.
  Synthetic lonely = MakeBoardViews(truth, board, 25, 0.1, 21);
  for (int v = 0; v < 25; ++v) {
    if (!lonely.obs.detections[6][v].found()) continue;
    if (v == 0) {
      lonely.obs.detections[6][v] = {};
      continue;
    }
    for (int k = 0; k < truth.size(); ++k)
      if (k != 6) lonely.obs.detections[k][v] = {};
  }
  try {
    CalibrateRig(truth, &lonely.obs, nullptr);
    ADD_FAILURE() << "posed cam06 from views no other camera shared";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("camera cam06 shares no board view"), std::string::npos) << e.what();
  }
}

TEST(RigCalibration, ABoardSeenEdgeOnIsNotFoundAndSaysWhy) {
  Camera cam;
  cam.width = 320;
  cam.height = 240;
  cam.fx = cam.fy = 300;
  cam.cx = 159.5;
  cam.cy = 119.5;
  const BoardSpec board = ParseBoardSpec("checkerboard:6x4:40mm");
  const Eigen::Vector3d half(0.5 * 5 * 0.04, 0.5 * 3 * 0.04, 0);
  // Facing the camera: found. Turned 88 degrees about its vertical axis: a sliver, not found.
  for (double deg : {0.0, 88.0}) {
    const Eigen::Matrix3d r = AxisRotation(1, deg * M_PI / 180);
    const Rigid3d pose(r, Eigen::Vector3d(0, 0, 0.6) - r * half);
    const BoardDetection d = DetectBoard(RenderBoardView(cam, board, pose), board);
    if (deg == 0) {
      EXPECT_TRUE(d.found());
    } else {
      EXPECT_FALSE(d.found());
      EXPECT_FALSE(d.reason.empty());
    }
  }
}

}  // namespace
}  // namespace mmt::calib
