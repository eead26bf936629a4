#pragma once
// A rig of K calibrated cameras, its file (OpenCV FileStorage YAML) and a generator for the
// paper's studio: K cameras evenly spaced on the perimeter of a circular capture area.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/capture/camera.h"

namespace mmt::capture {

// The longest image side a rig file may give (pixels): the largest sensors are about 15,000 wide.
inline constexpr int kMaxImageSide = 32768;

// How far from orthonormal a rotation in a rig file may be (|R^T R - I|, Frobenius): real
// calibrations store rotations to a few digits. The reader uses the nearest rotation.
inline constexpr double kRotationTolerance = 1e-5;

// A rotation as a calibration file stores it, as mmt takes it: `r` itself when orthonormal to
// 1e-12, the nearest rotation when |R^T R - I| is within kRotationTolerance, nothing beyond that or
// for a reflection. `deviation` receives |R^T R - I| (NaN when `r` is not finite), for the note or
// the error each reader words for its own format.
std::optional<Eigen::Matrix3d> AcceptRotation(const Eigen::Matrix3d& r, double* deviation);

struct Rig {
  std::vector<Camera> cameras;
  // What the reader corrected, one line each ("rig.yaml: cam02: R orthonormalised (|R^T R - I|
  // was 3.2e-06)"), for the commands to report.
  std::vector<std::string> notes;

  int size() const { return static_cast<int>(cameras.size()); }
  const Camera& operator[](int k) const { return cameras.at(k); }
  // Throws mmt::Error naming the camera and field that is not valid, or a repeated name.
  void Check() const;
};

// The point nearest every camera's optical axis (least squares): where a rig looks. False when
// the axes are (nearly) parallel and no such point is determined.
bool WhereAxesMeet(const std::vector<Camera>& cameras, Eigen::Vector3d* point);

struct RigGeneratorOptions {
  int num_cameras = 8;  // evenly spaced in azimuth
  double radius_m = 3.5;  // of the circle the cameras stand on, around the capture area's centre
  double height_m = 1.3;  // of the camera centres above the floor (z = 0)
  Eigen::Vector3d look_at = Eigen::Vector3d(0.0, 0.0, 0.95);  // every camera looks at this point
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // centre of the capture area (x, y)
  double first_azimuth_deg = -90.0;  // camera 0 at this azimuth (-90: on -Y, facing the subject)
  double focal_px = 600.0;  // fx = fy; 600 px at 640x480 is a 56 x 44 degree field of view
  int width = 640;
  int height = 480;

  void Check() const;  // throws mmt::Error naming the field
};

// Cameras cam00 .. cam<K-1>, counter-clockwise seen from above, principal point at the image centre.
Rig GenerateRig(const RigGeneratorOptions& options = {});

// Rig file: OpenCV FileStorage YAML (docs/formats.md), read and written through cv::FileStorage:
//   num_cameras: K
//   cameras: [ {name, image_width, image_height, K (3x3), distortion (1x4, 1x5 or 1x8),
//               R (3x3), t (3x1)} ... ]   with R, t = cam_from_world.
// Errors name the file, the line where it can be found, and the field (cameras[3].K).
Rig ParseRig(std::string_view yaml_text, const std::string& file_name);
Rig ReadRig(const std::filesystem::path& path);
std::string FormatRig(const Rig& rig);
void WriteRig(const Rig& rig, const std::filesystem::path& path);  // atomic

}  // namespace mmt::capture
