#pragma once
// Articulated shape from silhouette across time on one joint's exercise sequence (the paper's
// section 3, Cheung's articulated SFSAT): the subject's surface points from the turntable are
// placed into the exercise's first frame, split into the part that moves and the rest, the motion
// of each is estimated frame by frame against the silhouettes (distance transforms in Ceres, the
// silhouette pixels the rest leaves uncovered, colours), and the joint centre consistent with both
// motions is solved for; hinges (elbows, knees) also give their axis. Segmentation and alignment
// alternate until the labels stop changing (docs/kinematic_model.md).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/rigid.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::model {

// Surface points of the subject in the model frame (the turntable's frame 0), with outward
// normals; `voxel` is their spacing (neighbours lie within 2 voxels).
struct ModelSurface {
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // optional: colour terms need them
  std::vector<uint8_t> seen;  // per point: whether its colour was observed
  double voxel = 0.005;
};

// From a surface cloud (colours kept when it has them for every point; seen_by when given).
ModelSurface ToModelSurface(const hull::SurfaceCloud& surface, double voxel);

struct ExerciseOptions {
  int base_points = 800;  // points aligned per frame for the motion of the rest
  int moving_points = 200;  // ... and for the moving part
  int alternations = 4;  // segmentation / alignment rounds at most
  double stable_fraction = 0.002;  // stop when fewer labels than this share change in a round
  double cap_px = 20.0;  // silhouette distances are capped here when scoring
  double segment_px = 1.0;  // evidence (pixels, summed over frames) a label needs
  // Points with less evidence within this distance of the joint take the side of the joint's plane
  // (normal to the part's long axis) they lie on; farther ones the label of their nearest labelled
  // neighbours. 0: the neighbours everywhere.
  double joint_plane_radius_m = 0.15;
  double joint_ring_m = 0.03;  // hinges: ... and within this of the plane even points with clear evidence
  // Ball joints (at the trunk): the unclear points near the joint belong to the limb when they lie
  // on its capsule (within `capsule_margin` times its radius, measured on its points, of its axis
  // from the joint, or of the joint itself above it) instead of by the plane.
  bool limb_capsule = true;
  double capsule_margin = 1.1;
  double hull_voxel_m = 0.01;  // the first frame's visual hull (where the placement starts)
  // Weight of the coverage term against the silhouette term. It pulls only where the rest does not
  // cover the silhouette, so it is biased where the part passes in front of the rest: keep it low.
  double reverse_weight = 0.2;
  // Weight of the first frame's visual hull (its points on the model) in the model's placement.
  double placement_hull_weight = 0.0;
  // Colour constancy of the moving part (the model's colours in the cameras facing each point):
  // what fixes a limb's twist about its own axis, which silhouettes hardly show. 0: silhouettes only.
  double color_weight = 0.5;
  double color_sigma = 12.0;  // 8-bit levels
  // Weight of the exercise frames' Colored Surface Points the rest does not explain: points on the
  // true surface that must lie on the moving part (point-to-plane). They hold a limb's ends, which
  // the silhouettes alone let slide along the limb's axis. 0: none (and none computed).
  double csp_weight = 1.0;
  // Only CSPs whose bounding edge is at most this long (0: all): the true surface touches the edge
  // somewhere, so a short edge places its CSP well even where colour has no texture to place it by.
  double csp_max_edge_m = 0.0;
  // After each frame's fit, slides of the part along its long axis (up to 4 cm) and twists about it
  // (up to 30 degrees) are scored and the best refined when it scores better.
  bool limb_moves = true;
  // The part's motion is fitted to its points farther than this from the joint centre (skin near a
  // joint moves with both sides).
  double joint_exclusion_m = 0.0;
  // Candidate motions pay this many pixels per degree of rotation away from the previous frame's.
  double smooth_px_per_deg = 0.01;
  // Weak prior of the joint centre towards the boundary of the moving part (metres): keeps a joint
  // exercised over a small range from running away; its uncertainty is reported either way.
  double prior_sigma_m = 0.04;
  double ill_conditioned_mm = 10.0;  // a centre with a larger standard deviation is flagged
  // The first round's search spans rotations up to this far (10-degree steps, 40 axes) about the
  // last frame's motion: an exercise filmed with fewer frames moves farther between them. At 40
  // degrees the shoulders of 8-frame exercises came out 32-45 cm off; 90 found them within 4 mm
  // and took no longer on the paper's 24-frame ones (docs/kinematic_model.md).
  double search_deg = 90.0;
  int solver_iterations = 25;  // the sweep (docs/model_sweep.csv): 12 -> 25 took the joint error from 6.6 to 2.7 mm
  int threads = 0;
};

struct ExerciseResult {
  std::string sequence;
  int joint = -1;
  bool hinge = false;
  int frames = 0;
  Rigid3d exercise_from_model;  // the model's placement into the exercise's frame 0
  std::vector<Rigid3d> base_motions;  // per frame, in exercise coordinates: y_t = B_t y_0 for the rest
  std::vector<Rigid3d> moving_motions;  // ... and y_t = M_t y_0 for the moving part
  std::vector<double> angle_deg;  // rotation of the moving part relative to the rest, per frame
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // joint centre, model frame
  Eigen::Matrix3d centre_cov = Eigen::Matrix3d::Zero();  // its covariance, m^2
  double centre_std_mm = 0;  // largest standard deviation of the centre
  bool ill_conditioned = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // hinge axis (model frame), signed so the exercise is positive
  double axis_spread_deg = 0;  // hinges: rms angle of the frames' rotation axes about it
  std::vector<uint8_t> moving;  // per model point: 1 when it moves with the part
  std::vector<float> evidence;  // per model point: base cost minus moving cost, pixels
  int alternations = 0;
  std::vector<int> label_changes;  // per round
  double placement_cost_px = 0;  // mean silhouette distance of the placed model in frame 0
  double ms = 0;
  std::vector<std::pair<std::string, double>> timings_ms;
  std::string message;
};

// Estimates one joint from frames of its exercise (frame 0: the subject as on the turntable, in
// any position on the floor). `hinge` selects the 1-DOF estimate.
ExerciseResult EstimateJoint(const std::vector<capture::Camera>& cameras, const std::vector<capture::FrameImages>& frames, const ModelSurface& model,
                             bool hinge, const hull::HullVolume& volume, const ExerciseOptions& options);

// The same from a capture folder's sequence.
ExerciseResult EstimateJoint(const capture::CaptureFolder& capture, const std::string& sequence, int joint, const ModelSurface& model,
                             const ExerciseOptions& options);

// Neighbours within `radius` of every point (FLANN radius search), for segmentation.
std::vector<std::vector<int>> NeighbourGraph(const std::vector<Eigen::Vector3f>& points, double radius);

// Keeps the largest connected piece of the moving label (1), the others go to the rest (0); then
// pieces of the rest enclosed by the moving part join it (a piece touching nothing stays).
// Returns how many points changed.
int KeepLargestComponents(const std::vector<std::vector<int>>& graph, std::vector<uint8_t>* labels);

}  // namespace mmt::model
