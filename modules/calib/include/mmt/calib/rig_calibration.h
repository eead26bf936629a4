#pragma once
// A rig's poses (mmt calibrate rig) from cameras whose intrinsics are known: a board seen by several
// cameras in synchronised images, and/or points of known world coordinates with their pixels.
// PnP for a start (IPPE for a board, SQPnP for points, coplanar or not), the cameras chained through
// the board views they share, then one Ceres bundle adjustment over every camera and board pose,
// intrinsics held or refined; standard deviations from the solver's covariance.
//
// The world: with points, theirs (Z up, metres, floor z = 0: docs/formats.md). With a board only,
// the board of the floor view lying on the floor: its first inner corner the origin, x along its
// columns, y against its rows, z up (the board frame turned 180 degrees about x).

#include <map>
#include <string>
#include <vector>

#include "mmt/calib/board.h"
#include "mmt/calib/rig_import.h"
#include "mmt/capture/rig.h"

namespace mmt::calib {

// Detections of one board in synchronised images: detections[camera][view] (not found: empty).
struct BoardObservations {
  BoardSpec board;
  std::vector<std::vector<BoardDetection>> detections;
  std::vector<std::string> view_names;  // per view, for the report
};

struct RigCalibrationOptions {
  bool refine_intrinsics = false;  // fx fy cx cy and the non-zero distortion coefficients
  int floor_view = -1;  // board only: the view whose board lies on the floor (-1: the first seen by the most cameras)
  double huber_px = 2.0;  // robust loss on the reprojection errors (0: least squares)
  int max_iterations = 200;
};

struct CameraUncertainty {
  Eigen::Vector3d rotation_deg = Eigen::Vector3d::Constant(NAN);  // std dev of the rotation vector's components
  Eigen::Vector3d centre_mm = Eigen::Vector3d::Constant(NAN);  // std dev of the centre in the world
  Eigen::Vector4d intrinsics_px = Eigen::Vector4d::Constant(NAN);  // fx fy cx cy (refined only)
};

struct RigCalibrationResult {
  capture::Rig rig;
  std::vector<Rigid3d> world_from_board;  // per view (board), the identity for views left out
  std::vector<bool> view_used;
  std::map<std::string, double> rms_px;  // per camera, after the adjustment
  std::map<std::string, double> rms_pnp_px;  // per camera, after PnP alone
  std::map<std::string, int> observations;  // per camera
  double rms_all_px = 0;
  std::vector<CameraUncertainty> uncertainty;  // per camera
  std::vector<std::string> notes;  // what was left out, and why
  int floor_view = -1;
  double ms_pnp = 0, ms_adjust = 0, ms_covariance = 0;
};

// How far a calibrated rig is from the true one, per camera and worst. With `align`, the estimate is
// first moved by the rigid transform that best maps its camera centres onto the truth's (Kabsch):
// the errors of the cameras relative to one another, free of how the world was fixed.
// ray_err_deg: the largest angle between the estimate's and the truth's rays through the same pixel
// (a 9 x 7 grid over the image, the corners included): rotation, focal length, principal point and
// distortion together, as the images see them. A principal point off by d pixels and a rotation
// off by d / f radians nearly cancel there.
struct RigErrors {
  std::vector<double> rot_err_deg, pos_err_mm, focal_err_pct, principal_err_px, ray_err_deg;  // per camera
  double max_rot_err_deg = 0, max_pos_err_mm = 0, max_focal_err_pct = 0, max_principal_err_px = 0, max_ray_err_deg = 0;
  double median_rot_err_deg = 0, median_pos_err_mm = 0;
};
RigErrors CompareRigs(const capture::Rig& estimate, const capture::Rig& truth, bool align);

// The floor view's board as the world sees it: world_from_board (the board frame turned 180
// degrees about x, its first inner corner the origin).
Rigid3d WorldFromFloorBoard();
// A board lying on the floor (at WorldFromFloorBoard) as points of known world coordinates: its
// corners, named floor000, floor001, ..., with the pixels found[k] in camera camera_names[k]
// (cameras that did not find it have none). For a floor board other than the one carried about
// (one too fine to be found lying there): calibrate with these as `points`.
PointObservations FloorBoardPoints(const BoardSpec& board, const std::vector<std::string>& camera_names, const std::vector<BoardDetection>& found);
std::string FloorPointName(int corner);

// `cameras`: every camera's intrinsics (poses ignored); `boards` and `points` may be null, not both.
// Throws mmt::Error naming a camera that sees nothing it could be posed by.
RigCalibrationResult CalibrateRig(const capture::Rig& cameras, const BoardObservations* boards, const PointObservations* points,
                                  const RigCalibrationOptions& options = {});

}  // namespace mmt::calib
