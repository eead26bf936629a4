#pragma once
// Calibration boards: what they are (a spec as the command line names one), where their corners lie
// on them, how to find those corners in an image, and what a camera sees of one (for the synthetic
// world and the tests).
//
// Board frame: metres, the board's plane z = 0, x along its columns, y along its rows, the origin at
// the first inner corner (checkerboard) or at the board's outer corner (ChArUco, OpenCV's). A pose
// `world_from_board` places it.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/core/image.h"
#include "mmt/core/rigid.h"

namespace mmt::calib {

struct BoardSpec {
  enum class Kind { kCheckerboard, kCharuco };
  Kind kind = Kind::kCheckerboard;
  // Checkerboard: inner corners across and down (OpenCV's pattern size: a board of 5 x 8 squares has
  // 4 x 7). ChArUco: squares across and down (OpenCV's CharucoBoard).
  int cols = 4, rows = 7;
  double square_m = 0.06;  // side of a square
  double marker_m = 0;  // ChArUco: side of a marker
  std::string dictionary;  // ChArUco: OpenCV's dictionary name, e.g. DICT_4X4_50

  // The corners a detection can report, in the board frame (z = 0), indexed by corner id.
  std::vector<Eigen::Vector3d> Corners() const;
  // "checkerboard:4x7:60mm" or "charuco:5x7:40mm:30mm:DICT_4X4_50".
  std::string Text() const;
};

// Parses the --board text: checkerboard:COLSxROWS:SQUARE or charuco:COLSxROWS:SQUARE:MARKER:DICT,
// lengths with a unit ("60mm", "0.06" metres). Throws mmt::Error naming what is wrong.
BoardSpec ParseBoardSpec(const std::string& text);

struct BoardDetection {
  std::vector<int> ids;  // corner ids (BoardSpec::Corners), ascending
  std::vector<Eigen::Vector2d> pixels;  // where each was found, sub-pixel
  std::string reason;  // why nothing was found (empty when found)
  bool found() const { return !ids.empty(); }
};

// The board's corners in an image (grey or RGB). A checkerboard must be seen whole (OpenCV's
// findChessboardCornersSB, else findChessboardCorners), refined to sub-pixel by cornerSubPix with a window of a quarter of a
// square; a ChArUco board may be seen in part (at least `min_charuco_corners` corners).
BoardDetection DetectBoard(const Image8& image, const BoardSpec& board, int min_charuco_corners = 6);

// The board as a camera sees it: each pixel the board's reflectance (printed black 25, white 230,
// outside the board `background`), averaged over samples x samples points of the pixel through the
// camera's lens (distortion and skew). Exact ground truth for detection and calibration. The rays
// through the samples are found once (undistorted by Newton's method); each view then costs only
// their intersections with the board's plane.
class BoardViewRenderer {
 public:
  explicit BoardViewRenderer(const capture::Camera& camera, int samples = 3);
  Image8 Render(const BoardSpec& board, const Rigid3d& world_from_board, uint8_t background = 128) const;

 private:
  capture::Camera camera_;
  int samples_;
  std::vector<Eigen::Vector3d> rays_;  // camera frame, per pixel and sample
};

// One view (a BoardViewRenderer used once).
Image8 RenderBoardView(const capture::Camera& camera, const BoardSpec& board, const Rigid3d& world_from_board, int samples = 3,
                       uint8_t background = 128);

}  // namespace mmt::calib
