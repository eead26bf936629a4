#pragma once
// One camera's intrinsics from images of a calibration board (mmt calibrate intrinsics): the board's
// corners found and refined, OpenCV's calibrateCamera with the distortion model asked for, images
// whose board is not found or whose error stands out dropped with the reason, and how much of the
// field of view the corners covered.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/calib/board.h"
#include "mmt/capture/camera.h"
#include "mmt/core/image.h"

namespace mmt::calib {

// OpenCV's distortion models by the coefficients they solve for (the rest held at zero).
enum class DistortionModel { kK1K2, kK1K2P1P2, kK1K2P1P2K3 };
DistortionModel ParseDistortionModel(const std::string& name);  // "k1k2", "k1k2p1p2", "k1k2p1p2k3"
const char* DistortionModelName(DistortionModel model);

struct IntrinsicsOptions {
  BoardSpec board;
  DistortionModel model = DistortionModel::kK1K2P1P2K3;
  // An image whose RMS reprojection error exceeds this many times the median image's (and 0.5 px)
  // is dropped as an outlier (a blurred or mis-detected board), and the rest calibrated again.
  double outlier_factor = 3.0;
  int min_images = 3;  // fewer usable images is an error
  // Calibrate from at most this many of the usable images, evenly spaced through them (0: all).
  // OpenCV's adjustment grows with the cube of the images (12 s for 70 images a camera, 160 s for
  // 140), so a rig calibration that refines the intrinsics over every view starts from a subset.
  int max_images = 0;
  int threads = 0;  // detection in parallel (0: all)
};

struct CalibrationImage {
  std::string name;  // the file (or the name it was given)
  bool used = false;
  std::string reason;  // why it was dropped
  double rms_px = 0;  // its RMS reprojection error (used images, and outliers)
  std::vector<Eigen::Vector2d> corners;  // the corners found
  Rigid3d cam_from_board;  // its board pose (used images)
};

struct IntrinsicsResult {
  capture::Camera camera;  // intrinsics; cam_from_world is the identity
  double rms_px = 0;  // over every corner of the used images
  int images_used = 0;
  std::vector<CalibrationImage> images;
  // Standard deviations OpenCV estimates: fx, fy, cx, cy, then the distortion coefficients solved.
  std::vector<double> std_dev;
  double coverage = 0;  // share of the image's cells (16 x 16 grid) holding a corner
  double ms_detect = 0, ms_calibrate = 0;
};

// Calibrates from images given in memory (names for the report), all of one size.
IntrinsicsResult CalibrateIntrinsics(const std::vector<Image8>& images, const std::vector<std::string>& names, const IntrinsicsOptions& options);
// The same from corners already found (one detection per image, empty where the board was not).
IntrinsicsResult CalibrateIntrinsicsFromDetections(const std::vector<BoardDetection>& detections, int width, int height,
                                                   const std::vector<std::string>& names, const IntrinsicsOptions& options);
// The same from image files (any format OpenCV reads); images of different sizes are refused.
IntrinsicsResult CalibrateIntrinsicsFromFiles(const std::vector<std::filesystem::path>& files, const IntrinsicsOptions& options);

// Where the corners fell in the image: every used image's corners in its own colour over a grid of
// the cells that hold a corner (the coverage), the dropped ones grey; RGB, the camera's size.
Image8 CoverageImage(const IntrinsicsResult& result);

// One camera's files in a pattern for several: {camera} is its name, NN its number (01, 02, ... for
// index 0, 1, ...): 'capture/NN/*.png', 'floor/{camera}_ext.png'.
std::string CameraPattern(std::string pattern, const std::string& name, int index);

// The files a shell pattern names ("DIR/*.jpg"), sorted; a pattern naming none is an error.
std::vector<std::filesystem::path> GlobFiles(const std::string& pattern);

}  // namespace mmt::calib
