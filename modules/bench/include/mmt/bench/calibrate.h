#pragma once
// `mmt bench calibrate`: the synthetic world's calibration board (a scene's `board` sequence) seen
// by the scene's cameras through their true lenses, with the scene's noise, lens distortion and
// motion blur; the corners found in the rendered images (plus Gaussian corner noise of a stated
// sigma), each camera's intrinsics calibrated (OpenCV), the rig by mmt calibrate rig's PnP and bundle
// adjustment, and the result measured against the true rig.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mmt/calib/intrinsics.h"
#include "mmt/calib/rig_calibration.h"
#include "mmt/core/report.h"
#include "mmt/synth/scene.h"

namespace mmt::bench {

// A scene's board sequence rendered through its true rig, and what was found in the images.
struct BoardSequenceCapture {
  capture::Rig truth;  // the scene's rig with its lens distortion
  calib::BoardObservations observations;  // detections[camera][view]
  std::vector<Rigid3d> world_from_board;  // per view; view 0 lies on the floor, its first corner at the origin
  // With the scene's floor_board: that board (view 0, lying on the floor), its corners as points of
  // known world coordinates with the pixels found in each camera (written as floor_points.yaml
  // beside the images), and view 0 left out of `observations`. Without: the carried board lies there.
  std::optional<calib::BoardSpec> floor_board;
  calib::PointObservations floor_points;
  double ms_render = 0, ms_detect = 0;
  double detection_rms_px = 0;  // found corners against their exact projections, all views
};

struct BoardRenderOptions {
  int views = 0;  // the sequence's first views (0: all its frames)
  int threads = 0;
  bool progress = true;
  // The corners' exact projections instead of rendered images and the detector (every corner of a
  // board wholly in the image and facing the camera within 75 degrees): the calibration alone.
  bool projected_corners = false;
  // The rendered images are also written here as <camera>/<view>.png beside the true rig (rig.yaml)
  // and the cameras' true intrinsics (<camera>.yaml), for mmt calibrate to run on. Empty: not written.
  std::filesystem::path write_images;
};
// The scene's first `board` sequence rendered through its true rig (or projected), and the corners found.
BoardSequenceCapture RenderBoardSequence(const synth::Scene& scene, const BoardRenderOptions& options = {});

struct CalibrationTrial {
  capture::Rig rig;
  calib::RigErrors relative;  // aligned to the truth by the camera centres
  calib::RigErrors world;  // in the world the floor board fixes, as calibrated
  std::vector<calib::CameraUncertainty> uncertainty;  // per camera, the adjustment's covariance (floor board's world)
  double rms_px = 0;
  double ms_intrinsics = 0, ms_rig = 0, ms_total = 0;
};

struct CalibrationTrialOptions {
  int views = 0;  // the first views of the sequence (0: all)
  double corner_noise_px = 0.2;  // N(0, sigma) added to every found corner's u and v
  bool refine_intrinsics = true;  // in the bundle adjustment
  // With refine_intrinsics, OpenCV's intrinsics (the adjustment's start) from at most this many
  // views a camera (calib::IntrinsicsOptions::max_images; 0: all).
  int intrinsics_views = 40;
  calib::DistortionModel model = calib::DistortionModel::kK1K2P1P2;
  uint64_t seed = 1;
};
// The smallest distortion model of mmt calibrate intrinsics that holds the scene's lens (its
// lens_distortion effect): k1k2 for a radial lens (or none), k1k2p1p2 with tangential terms,
// k1k2p1p2k3 with k3. Fewer coefficients than a lens needs bias the calibration; more trade off
// against the principal point (and with it the rotation).
calib::DistortionModel LensModelOf(const synth::Scene& scene);

// Intrinsics per camera from its views (OpenCV), then the rig; measured against the truth.
CalibrationTrial RunCalibrationTrial(const BoardSequenceCapture& capture, const CalibrationTrialOptions& options);

struct BenchCalibrateOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/calibration.yaml
  CalibrationTrialOptions trial;
  bool model_from_lens = true;  // trial.model = LensModelOf(the scene)
  // With more than 1: as many draws of the corner noise (seeds trial.seed, trial.seed + 1, ...) over
  // the same images, their median and worst as <key>_trials_median and <key>_trials_worst for
  // focal_err_pct, rot_err_deg and pos_err_mm; every other key is the first draw's.
  int trials = 1;
  // A sweep over the number of board poses and the corner noise: CSV and a VTK chart of accuracy
  // against time in sweep_dir (and sweep_dir/images). Empty: no sweep.
  std::filesystem::path sweep_dir;
  std::vector<int> sweep_views = {40, 80, 160, 320, 640, 960};
  std::vector<double> sweep_noise_px = {0.1, 0.2, 0.5, 1.0};
  // The board sequence's rendering (its views: as many as the trial and the sweep use).
  BoardRenderOptions render;
};
// Metrics: focal_err_pct, principal_err_px, rot_err_deg, pos_err_mm (worst camera, relative),
// world_rot_err_deg, world_pos_err_mm (in the floor board's world), rms_px, detection_rms_px,
// views, cameras, ms_total.
BenchReport BenchCalibrate(const BenchCalibrateOptions& options);

// The rig calibrated from `calibration_scene`'s board sequence (default calibration.yaml) for the
// cameras of `scene` (their generator and lens): what mmt bench hull --rig calibrated runs on.
capture::Rig CalibratedRigFor(const synth::Scene& scene, const std::filesystem::path& calibration_scene, int threads, bool progress,
                              CalibrationTrial* trial = nullptr);

}  // namespace mmt::bench
