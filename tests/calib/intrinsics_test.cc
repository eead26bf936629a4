// Intrinsic calibration against exact ground truth: boards rendered through known lenses
// (calib::BoardViewRenderer traces every pixel's samples through the lens to the board's plane),
// found again, and the lens recovered, with the tolerances stated per test.

#include "mmt/calib/intrinsics.h"

#include <gtest/gtest.h>

#include <random>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"

namespace mmt::calib {
namespace {

capture::Camera TrueCamera(int w = 480, int h = 360) {
  capture::Camera c;
  c.name = "lens";
  c.width = w;
  c.height = h;
  c.fx = 0.9 * w;
  c.fy = 0.9 * w * 1.002;
  c.cx = 0.5 * (w - 1) + 3.5;
  c.cy = 0.5 * (h - 1) - 2.0;
  c.distortion = {-0.18, 0.06, 0.0008, -0.0005, 0, 0, 0, 0};
  return c;  // cam_from_world the identity: the world is the camera frame
}

// Board poses in front of `cam`, tilted up to about 35 degrees, the board's centre 0.4 to 0.6 m
// away and spread over the view; with `whole`, only poses whose every corner (and a square's margin)
// is in the image.
std::vector<Rigid3d> Poses(const capture::Camera& cam, const BoardSpec& board, int n, unsigned seed, bool whole = true) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d half(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  const std::vector<Eigen::Vector3d> corners = board.Corners();
  std::vector<Rigid3d> out;
  for (int tries = 0; static_cast<int>(out.size()) < n; ++tries) {
    if (tries > 100000) throw Error("test: no board pose in view");
    const Eigen::Matrix3d r = AngleAxisToRotation<double>(Eigen::Vector3d(0.6 * u(rng), 0.6 * u(rng), 0.5 * u(rng)));
    const double z = 0.5 + 0.1 * u(rng);
    const Eigen::Vector3d centre(0.3 * u(rng) * z, 0.22 * u(rng) * z, z);
    const Rigid3d pose(r, centre - r * half);  // the board's centre at `centre`
    bool inside = true;
    for (const Eigen::Vector3d& c : corners)
      for (double dx : {-1.0, 1.0})
        for (double dy : {-1.0, 1.0}) {
          Eigen::Vector2d px;
          inside = inside && cam.Project(pose * (c + board.square_m * Eigen::Vector3d(dx, dy, 0)), &px) && cam.InImage(px);
        }
    if (inside || !whole) out.push_back(pose);
  }
  return out;
}

// The same pose moved sideways until the board's centre is on the image's right edge: about half
// of the board out of view.
Rigid3d AtRightEdge(const capture::Camera& cam, const BoardSpec& board, Rigid3d pose) {
  const Eigen::Vector3d centre = pose * Eigen::Vector3d(0.5 * (board.cols - 1) * board.square_m, 0.5 * (board.rows - 1) * board.square_m, 0);
  pose.translation.x() += (cam.width - 1 - cam.cx) / cam.fx * centre.z() - centre.x();
  return pose;
}

struct Views {
  std::vector<Image8> images;
  std::vector<std::string> names;
};

Views Render(const capture::Camera& cam, const BoardSpec& board, const std::vector<Rigid3d>& poses) {
  const BoardViewRenderer renderer(cam, 4);
  Views v;
  for (size_t i = 0; i < poses.size(); ++i) {
    v.images.push_back(renderer.Render(board, poses[i]));
    v.names.push_back("view" + std::to_string(i));
  }
  return v;
}

// A 9 x 6 checkerboard in 14 views through a distorted lens, the board covering most of the view:
// corners found to about 0.08 px RMS (the renderer's 4 x 4 samples a pixel are the only noise);
// focal lengths within 0.3 %, the principal point within 2 px, k1 within 0.02 (about three of
// OpenCV's standard deviations for this noise), every view's board pose within 0.3 degrees and 5 mm.
TEST(Intrinsics, CheckerboardRecoversTheLens) {
  const capture::Camera truth = TrueCamera();
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:30mm");
  const std::vector<Rigid3d> poses = Poses(truth, board, 14, 1);
  const Views v = Render(truth, board, poses);
  IntrinsicsOptions o;
  o.board = board;
  const IntrinsicsResult r = CalibrateIntrinsics(v.images, v.names, o);
  ASSERT_EQ(r.images_used, 14);
  EXPECT_LT(r.rms_px, 0.12);
  EXPECT_NEAR(r.camera.fx / truth.fx, 1.0, 3e-3);
  EXPECT_NEAR(r.camera.fy / truth.fy, 1.0, 3e-3);
  EXPECT_NEAR(r.camera.cx, truth.cx, 2.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 2.0);
  EXPECT_NEAR(r.camera.distortion[0], truth.distortion[0], 0.02);
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_LT(RotationAngleBetween(r.images[i].cam_from_board.rotation, poses[i].rotation) * 180 / M_PI, 0.3) << i;
    EXPECT_LT((r.images[i].cam_from_board.translation - poses[i].translation).norm(), 5e-3) << i;
  }
  EXPECT_EQ(r.std_dev.size(), 9u);
  EXPECT_LT(r.std_dev[0], 0.002 * truth.fx) << "OpenCV's own estimate of fx's uncertainty";
  EXPECT_GT(r.coverage, 0.5);
  const Image8 pic = CoverageImage(r);
  EXPECT_EQ(pic.width, truth.width);
  EXPECT_EQ(pic.channels, 3);
}

// At most max_images of the usable images, evenly spaced, are calibrated from (the start of a rig
// adjustment that refines the intrinsics over every view); the others say why they were left out.
// 6 of the 14 views still give the lens, to looser tolerances than all 14.
TEST(Intrinsics, AtMostMaxImagesAreCalibratedFrom) {
  const capture::Camera truth = TrueCamera();
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:30mm");
  const Views v = Render(truth, board, Poses(truth, board, 14, 1));
  IntrinsicsOptions o;
  o.board = board;
  o.max_images = 6;
  const IntrinsicsResult r = CalibrateIntrinsics(v.images, v.names, o);
  ASSERT_EQ(r.images_used, 6);
  int left_out = 0;
  for (const CalibrationImage& ci : r.images) left_out += !ci.used && ci.reason.find("not used: at most 6 images") == 0;
  EXPECT_EQ(left_out, 8);
  EXPECT_TRUE(r.images.front().used);  // evenly spaced from the first
  EXPECT_NEAR(r.camera.fx / truth.fx, 1.0, 6e-3);
  EXPECT_NEAR(r.camera.cx, truth.cx, 4.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 4.0);
}

// The corners' order follows the board, not the image: a board turned half round in the image
// gives the same corner ids at the same board points (its recovered pose is the true one).
TEST(Intrinsics, CornerOrderFollowsTheBoardTurnedHalfRound) {
  const capture::Camera cam = TrueCamera();
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:30mm");
  Rigid3d upright = Poses(cam, board, 1, 2)[0];
  const Eigen::Vector3d centre = upright * Eigen::Vector3d(4 * 0.03, 2.5 * 0.03, 0);
  // The same board turned 180 degrees about its own normal through its centre.
  const Eigen::Matrix3d half_turn = upright.rotation * AxisRotation(2, M_PI) * upright.rotation.transpose();
  const Rigid3d turned(half_turn * upright.rotation, half_turn * (upright.translation - centre) + centre);
  for (const Rigid3d& pose : {upright, turned}) {
    const BoardDetection d = DetectBoard(RenderBoardView(cam, board, pose), board);
    ASSERT_TRUE(d.found()) << d.reason;
    const std::vector<Eigen::Vector3d> corners = board.Corners();
    double worst = 0;
    for (size_t k = 0; k < d.ids.size(); ++k) {
      Eigen::Vector2d px;
      ASSERT_TRUE(cam.Project(pose * corners[d.ids[k]], &px));
      worst = std::max(worst, (px - d.pixels[k]).norm());
    }
    EXPECT_LT(worst, 0.25) << "each corner id where the board has it (px)";
  }
}

// ChArUco: the board may be seen in part; the lens comes back as with the checkerboard.
TEST(Intrinsics, CharucoBoardsAlsoInPart) {
  const capture::Camera truth = TrueCamera();
  const BoardSpec board = ParseBoardSpec("charuco:7x5:40mm:30mm:DICT_4X4_50");
  EXPECT_EQ(board.Corners().size(), 6u * 4u);
  std::vector<Rigid3d> poses = Poses(truth, board, 12, 3);
  poses[0] = AtRightEdge(truth, board, poses[0]);
  const Views v = Render(truth, board, poses);
  const BoardDetection partial = DetectBoard(v.images[0], board);
  ASSERT_TRUE(partial.found()) << partial.reason;
  EXPECT_LT(partial.ids.size(), board.Corners().size());
  IntrinsicsOptions o;
  o.board = board;
  const IntrinsicsResult r = CalibrateIntrinsics(v.images, v.names, o);
  EXPECT_GE(r.images_used, 11);
  EXPECT_LT(r.rms_px, 0.15);
  EXPECT_NEAR(r.camera.fx / truth.fx, 1.0, 3e-3);
  EXPECT_NEAR(r.camera.cx, truth.cx, 2.0);
  EXPECT_NEAR(r.camera.cy, truth.cy, 2.0);
  for (size_t i = 0; i < poses.size(); ++i) {
    if (!r.images[i].used) continue;
    // The half-seen board's pose rests on half the corners: twice the tolerance.
    EXPECT_LT(RotationAngleBetween(r.images[i].cam_from_board.rotation, poses[i].rotation) * 180 / M_PI, i == 0 ? 0.6 : 0.3) << i;
  }
}

// Hard cases: a checkerboard partly out of the image is dropped with the reason; a view taken by
// another lens stands out and is dropped as an outlier; images of two sizes are refused; too few
// usable images are an error naming why each was dropped.
TEST(Intrinsics, DropsWhatItCannotUseAndSaysWhy) {
  const capture::Camera truth = TrueCamera();
  const BoardSpec board = ParseBoardSpec("checkerboard:9x6:30mm");
  std::vector<Rigid3d> poses = Poses(truth, board, 10, 4);
  poses[0] = AtRightEdge(truth, board, poses[0]);
  Views v = Render(truth, board, poses);
  capture::Camera other = truth;  // another lens: longer, and barrel distortion of the opposite sign
  other.fx *= 1.15;
  other.fy *= 1.15;
  other.distortion = {0.12, 0, 0, 0, 0, 0, 0, 0};
  v.images.push_back(RenderBoardView(other, board, Poses(other, board, 1, 5)[0], 4));
  v.names.push_back("other_lens");
  IntrinsicsOptions o;
  o.board = board;
  const IntrinsicsResult r = CalibrateIntrinsics(v.images, v.names, o);
  EXPECT_FALSE(r.images[0].used);
  EXPECT_NE(r.images[0].reason.find("no 9 x 6 checkerboard found"), std::string::npos) << r.images[0].reason;
  EXPECT_FALSE(r.images.back().used);
  EXPECT_NE(r.images.back().reason.find("an outlier"), std::string::npos) << r.images.back().reason;
  EXPECT_EQ(r.images_used, 9);
  EXPECT_NEAR(r.camera.fx / truth.fx, 1.0, 3e-3);

  Views mixed = Render(truth, board, Poses(truth, board, 3, 6));
  mixed.images.push_back(Image8(320, 240, 1, 128));
  mixed.names.push_back("small.png");
  try {
    CalibrateIntrinsics(mixed.images, mixed.names, o);
    ADD_FAILURE() << "images of two sizes were taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("small.png: is 320x240"), std::string::npos) << e.what();
  }
  Views blank;
  for (int i = 0; i < 4; ++i) {
    blank.images.push_back(Image8(truth.width, truth.height, 1, 128));
    blank.names.push_back("blank" + std::to_string(i));
  }
  try {
    CalibrateIntrinsics(blank.images, blank.names, o);
    ADD_FAILURE() << "no error without a board";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("0 usable images of 4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("blank3: no 9 x 6 checkerboard found"), std::string::npos) << e.what();
  }
}

TEST(BoardSpec, ParsesAndRefusesInOneLine) {
  const BoardSpec c = ParseBoardSpec("checkerboard:4x7:60mm");
  EXPECT_EQ(c.cols, 4);
  EXPECT_EQ(c.rows, 7);
  EXPECT_DOUBLE_EQ(c.square_m, 0.06);
  EXPECT_EQ(c.Corners().size(), 28u);
  EXPECT_EQ(ParseBoardSpec(c.Text()).Text(), c.Text());
  const BoardSpec a = ParseBoardSpec("charuco:5x7:0.04:0.03:DICT_5X5_100");
  EXPECT_EQ(a.kind, BoardSpec::Kind::kCharuco);
  EXPECT_DOUBLE_EQ(a.marker_m, 0.03);
  for (const char* bad : {"checkerboard:4x7", "chequer:4x7:60mm", "checkerboard:4y7:60mm", "checkerboard:1x7:60mm", "checkerboard:4x7:0",
                          "charuco:5x7:40mm:50mm:DICT_4X4_50", "charuco:5x7:40mm:30mm:DICT_NONE", "charuco:20x20:40mm:30mm:DICT_4X4_50"}) {
    EXPECT_THROW(ParseBoardSpec(bad), Error) << bad;
  }
  EXPECT_THROW(ParseDistortionModel("k1k2k3"), Error);
  EXPECT_EQ(ParseDistortionModel("k1k2"), DistortionModel::kK1K2);
}

}  // namespace
}  // namespace mmt::calib
