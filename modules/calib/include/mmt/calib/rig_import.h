#pragma once
// The calibrations people already have, as mmt rigs (mmt rig import / mmt rig export), and the
// checks that tell whether a file was read the right way round.
//
// Each format's conventions (docs/formats.md, "Calibrations from other tools"):
//   qualisys   QTM's .qca XML: intrinsics in sub-pixel units (64 a pixel), fov_video for the image,
//              <transform>: rows of r11..r33 = the camera's axes in the world (x right, y up,
//              z backward: the view along -z), x y z = the camera's centre in millimetres.
//   pose2sim   Calib.toml: per camera size [w, h], matrix K, distortions [k1 k2 p1 p2], rotation
//              (Rodrigues) and translation = cam_from_world in metres.
//   anipose    calibration.toml (aniposelib's CameraGroup.dump): the same keys, distortions of 5,
//              translation in the board's unit (mm by default here).
//   colmap     cameras.txt + images.txt (text model): images' qw qx qy qz tx ty tz = cam_from_world,
//              pixel centres at +0.5 (COLMAP's origin is the corner of the top-left pixel).
//   easymocap  intri.yml (names, K_<name>, dist_<name>, optional H_/W_) + extri.yml (R_<name>
//              Rodrigues, Rot_<name>, T_<name> = cam_from_world in metres).

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mmt/capture/rig.h"

namespace mmt::calib {

enum class RigFormat { kQualisys, kPose2Sim, kAnipose, kColmap, kEasyMocap };
RigFormat ParseRigFormat(const std::string& name);  // qualisys, pose2sim, anipose, colmap, easymocap
const char* RigFormatName(RigFormat format);

struct RigImportOptions {
  // Metres per length unit of the file; 0: the format's own (Qualisys mm, Pose2Sim and EasyMocap m,
  // Anipose mm, COLMAP 1: its reconstructions have no scale of their own).
  double metres_per_unit = 0;
  // The image size when the file does not give one (EasyMocap without H_/W_); 0: required from the file.
  int image_width = 0, image_height = 0;
};

// Reads the files of one calibration (a format's file, or for COLMAP and EasyMocap its two files or
// the folder holding them). Errors name the file, the line where known, the camera and the field.
capture::Rig ImportRig(RigFormat format, const std::vector<std::filesystem::path>& files, const RigImportOptions& options = {});

// Writes a rig in a format (qualisys, pose2sim, anipose: one file; colmap, easymocap: a folder of
// their two files), in the format's default units; returns the files written.
std::vector<std::filesystem::path> ExportRig(const capture::Rig& rig, RigFormat format, const std::filesystem::path& out);

// Points of known world coordinates and where each camera saw them (--points points.yaml):
//   points:  {NAME: [x, y, z], ...}           metres, the world of the rig
//   cameras: {CAMERA: {NAME: [u, v], ...}, ...}   pixels, OpenCV's convention
struct PointObservations {
  std::map<std::string, Eigen::Vector3d> points;
  std::map<std::string, std::map<std::string, Eigen::Vector2d>> pixels;  // camera -> point -> pixel
};
PointObservations ReadPointObservations(const std::filesystem::path& path);
void WritePointObservations(const PointObservations& obs, const std::filesystem::path& path);

struct PointResidual {
  std::string camera, point;
  Eigen::Vector2d observed = Eigen::Vector2d::Zero(), projected = Eigen::Vector2d::Zero();
  double error_px = 0;  // infinite when the point is behind the camera
};
struct ReprojectionCheck {
  std::vector<PointResidual> residuals;
  std::map<std::string, double> rms_px;  // per camera
  double rms_all_px = 0;
  // The same with every camera's transform inverted (the commonest misreading of a calibration):
  // when it explains the points better, the rig was read the wrong way round.
  double rms_inverted_px = 0;
  std::vector<std::string> problems;  // one line each: a camera that sees no point, an inverted transform
};
// Projects the points into every camera that saw them. Cameras of the observations absent from the
// rig are problems (named), as are rig cameras that saw none of the points.
ReprojectionCheck CheckReprojection(const capture::Rig& rig, const PointObservations& obs);

// Without points: whether the cameras look at a common volume, as a studio's do. The point nearest
// every optical axis must lie in front of each camera; a transform read the wrong way round puts it
// behind most. Returns one line per camera that fails (empty when the rig is plausible).
std::vector<std::string> CheckRigGeometry(const capture::Rig& rig);

}  // namespace mmt::calib
