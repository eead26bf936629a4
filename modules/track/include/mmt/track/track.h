#pragma once
// Markerless motion capture (the paper's section 4): the 22-DOF body model fitted to every frame
// of a sequence seen by calibrated cameras (docs/tracking.md).
//
// Per frame the model's surface points (posed by forward kinematics) meet three cues:
//   silhouette  each model point must project inside every camera's silhouette: the silhouette's
//               distance transform (pixels, bilinear) at its projection, Huber loss;
//   hull        each surface voxel of the frame's visual hull must lie on the model: FLANN finds its
//               nearest posed model point, point-to-plane (the voxel's normal) or point-to-point,
//               trimmed, Huber loss (so a limb cannot hide inside the torso's silhouette);
//   colour      a model point's colour must match the images of the cameras that see it
//               (visibility by a z-buffer of the posed model points), Cauchy loss.
// Rotations are rotation vectors (torso, shoulders, hips) and hinge angles (elbows, knees) with
// exact Jacobians (the SO(3) left Jacobian), joint limits as bounds; no Euler angles.
//
// Strategies, chosen by name (ListTrackStrategies), differ in schedule, cues and solver:
//   hierarchical       the paper's: torso base (6 DOF) first, then each limb (shoulder or hip,
//                      3 DOF, then elbow or knee, 1 DOF), then a short joint polish of all 22;
//                      point-to-plane, colour, hand-written Levenberg-Marquardt on the normal equations
//   all_at_once        all 22 DOF together from the prediction
//   hierarchical_nocolor, hierarchical_point (point-to-point), hierarchical_ceres, all_at_once_ceres
//                      (the same problems solved by Ceres: trust region with bounds, Huber loss)
// Every frame starts from a prediction (constant velocity, damped); a frame whose residual says it
// failed is retried from other starts (the previous pose, swapped limbs, wider limb searches), and
// counted lost when none succeeds. Parts no camera sees keep their prediction and report low confidence.

#include <array>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/image.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::track {

// What the tracker fits: the skeleton and the labelled surface in the rest frame.
struct TrackModel {
  body::BodyModel body;
  std::vector<Eigen::Vector3f> points, normals;  // rest frame
  std::vector<Eigen::Vector3f> colors;  // RGB, 0..255
  std::vector<uint8_t> parts;  // body::Part per point
  std::string source;  // where it came from (file names)
};

// A model folder of `mmt model build` (model.yaml, parts.ply).
TrackModel LoadModelFolder(const std::filesystem::path& model_dir);
// The synthetic world's true model of a capture (truth/model.yaml, truth/subject.ply).
TrackModel LoadTrueModel(const std::filesystem::path& capture_dir);

struct TrackOptions {
  std::string strategy = "hierarchical";
  // Overrides of the strategy's choices (empty / -1: the strategy's).
  std::string solver;  // "lm" | "ceres"
  std::string schedule;  // "hierarchical" | "all"
  std::string correspondence;  // "plane" | "point"
  int use_color = -1;  // 0 | 1
  int model_points = 1200;  // model surface points used (spread over the parts, >= 60 a part)
  int hull_points = 1500;  // frame hull surface voxels used
  double hull_voxel_m = 0.02;  // the frame's visual hull
  hull::HullVolume volume;  // where the hull is carved (TrackSequence takes the capture's)
  double image_scale = 1.0;  // images (and cameras) scaled by this before any cue (0.25 .. 1)
  int iterations = 8;  // solver iterations per stage, at most
  // A stage's solve (Levenberg-Marquardt) stops once its step is shorter than this (radians and
  // metres together; 0.01: 0.57 degrees or a centimetre): the next correspondence update and the
  // polish go on from there. 0: always the full iterations (the default before 2026-12-24).
  double step_tolerance = 0.01;
  int correspondence_updates = 2;  // FLANN and visibility updates per stage
  double silhouette_weight = 1.0;  // per pixel at full resolution
  double hull_weight = 1.0;  // per centimetre
  double color_weight = 0.3;  // per color_sigma
  double color_sigma = 12.0;  // 8-bit levels
  double hull_trim_m = 0.08;  // hull voxels farther than this from the model are ignored
  double prior_weight = 0.02;  // pull to the prediction (per radian / per 10 cm), keeps unseen parts
  double twist_prior_weight = 5.0;  // pull of a shoulder's or hip's twist about its bone to the prediction's
                                    // (on a straight limb; a tenth of it once the elbow or knee is bent)
  double prediction_damping = 0.7;  // share of the last frame's velocity carried into the prediction
  // A fitted frame failed when the mean silhouette residual (pixels at full resolution) or the
  // share of silhouette the posed model leaves unexplained exceed these: it is retried from
  // other starts.
  double fail_silhouette_px = 2.0;
  double fail_unexplained = 0.01;
  bool recover = true;
  int threads = 0;
  bool progress = true;
  // The per-frame record (TrackSequence): each fitted frame is written here as it completes
  // (NNNNNN.json, renamed into place) beside the settings' stamp (stamp.txt); a rerun with the same
  // settings resumes after the complete frames (the predictions continue from their poses, so the
  // result is the uninterrupted run's), other settings start over. Empty: no record.
  std::filesystem::path record_dir;
};

// One frame's cues, prepared once (distance transforms, colour and its gradients, hull voxels).
struct FrameCues;
// `cameras` as in the capture's rig; images of every camera (colour may be empty when unused).
std::shared_ptr<const FrameCues> PrepareCues(const std::vector<capture::Camera>& cameras, const capture::FrameImages& images,
                                             const TrackOptions& options, double* ms_prepare = nullptr);

struct FrameFit {
  int frame = 0;
  body::Pose pose = body::Pose::Zero();
  double silhouette_px = 0;  // mean distance transform at the model points' projections (full-res pixels)
  double hull_rms_m = 0;  // RMS of hull voxel to model distance (capped at hull_trim_m)
  double unexplained = 0;  // share of silhouette (8-pixel cells) no posed model point covers
  double color_rms = 0;  // RMS colour residual (8-bit levels), 0 without colour
  double color_agree = 0;  // share of the views of visible model points whose colour agrees (2 sigma)
  double cost = 0;  // the objective at the end
  bool failed = false;  // the first fit failed its residual test
  bool recovered = false;  // ... and a retry passed
  bool lost = false;  // no start passed
  int starts = 1;
  int iterations = 0;
  std::array<double, body::kNumParts> confidence{};  // 0..1: how well the cameras see each part
  double ms_prepare = 0, ms_fit = 0;
};

// One summary type for every strategy.
struct TrackSummary {
  std::string strategy;
  std::vector<std::pair<std::string, std::string>> requested;  // the strategy and overrides asked for
  std::vector<std::pair<std::string, std::string>> used;  // settings as used
  std::vector<FrameFit> frames;
  int lost_frames = 0, recovered_frames = 0;
  double ms_load = 0, ms_prepare = 0, ms_fit = 0;  // totals
  int resumed_frames = 0;  // read back from the record (options.record_dir), not fitted again
  // Cues and fit of a frame (loading images excluded): the median over frames (the first frame's
  // search and retries are the outliers), and the mean.
  double MsPerFrame() const;
  double MeanMsPerFrame() const;
  std::string BriefReport() const;
};

class Tracker {
 public:
  // The cameras come with each frame's cues (PrepareCues).
  Tracker(TrackModel model, TrackOptions options);
  ~Tracker();
  // Fits the next frame (frames are fed in order). The first frame starts from `initial` when
  // given, else from a search over the torso's heading around the hull's centre.
  FrameFit Track(const FrameCues& cues, int frame, const body::Pose* initial = nullptr);
  // Continues after frames fitted before (a resumed run): the next prediction starts from them.
  void Continue(const std::vector<body::Pose>& fitted);
  const TrackOptions& options() const;
  // Whether its strategy fits colour (so frames need their colour images).
  bool uses_color() const;
  std::vector<std::pair<std::string, std::string>> Used() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Tracks frames [first, first + count) of a capture's sequence (count < 0: to the end).
TrackSummary TrackSequence(const TrackModel& model, const capture::CaptureFolder& capture, const std::string& sequence, const TrackOptions& options,
                           int first = 0, int count = -1, const body::Pose* initial = nullptr);

// The registry (src/strategies.cc): (name, one-line description) of every strategy;
// CheckTrackStrategy throws mmt::Error naming the known ones; TrackStrategyHelp is the CLI's help
// line for a strategy option, built from the list.
std::vector<std::pair<std::string, std::string>> ListTrackStrategies();
void CheckTrackStrategy(const std::string& name);
std::string TrackStrategyHelp();

// A setting every strategy fixes: its name, the values it takes, the `mmt track` option that
// overrides it (TrackOptions' field of the same name; `use_color` for --color; empty: none, the
// strategy's alone) and a line. TrackSummary::used reports the
// schedule (polish folded in: "hierarchical+polish"), solver, correspondence and colour.
struct TrackSettingInfo {
  std::string name, values, option, description;
};
std::vector<TrackSettingInfo> ListTrackSettings();

// What was asked: the strategy and the overrides that were given.
std::vector<std::pair<std::string, std::string>> RequestedTrackSettings(const TrackOptions& options);

// Writes the motion (BVH, docs/formats.md) and beside it <stem>.residuals.csv (per frame: the
// residuals, failed/recovered/lost, confidence per part, timings), <stem>.poses.csv (the 22 DOFs
// per frame, radians and metres, as truth/<seq>/poses.csv) and <stem>.json (summary, written last).
void WriteTrackResult(const TrackModel& model, const TrackSummary& summary, double frame_time_s, const std::filesystem::path& bvh_path);

}  // namespace mmt::track

namespace mmt::track {

// A tracked motion against the synthetic world's truth (truth/model.yaml, truth/<seq>/poses.csv).
struct TrackAccuracy {
  int frames = 0;
  double mpjpe_mm = 0;  // mean over frames of the mean error of the root and the 8 joint centres
  double mpjpe_mm_max = 0;  // worst frame
  double angle_err_deg = 0;  // mean geodesic error of the torso's rotation and the 8 joints' local rotations
  std::vector<double> frame_mpjpe_mm;
  std::array<double, body::kNumJoints> joint_err_mm{};  // per joint centre, mean over frames
};

// False when the capture has no truth for the sequence.
bool EvaluateAgainstTruth(const TrackModel& model, const TrackSummary& summary, const std::filesystem::path& capture_dir, const std::string& sequence,
                          TrackAccuracy* out);

}  // namespace mmt::track
