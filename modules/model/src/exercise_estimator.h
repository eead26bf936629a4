#pragma once
// The estimator of one joint exercise (private to the model module; the public entry is
// EstimateJoint in articulated.h). One class, its work in one file per idea:
//   articulated.cc   what it sees of each frame (Observe) and the whole estimate (Run): placement,
//                    then alignment, joint and segmentation alternating until the labels settle
//   part_motion.cc   the motions: the model placed into frame 0, the rest's motion per frame, the
//                    moving part's motion relative to the rest (candidates scored, the best refined)
//   joint_centre.cc  the joint from the motions: the centre (and a hinge's axis) by least squares,
//                    then all frames bundled with the joint as a constraint
//   segmentation.cc  which points move with the part: the first guess and the evidence per point
// The residuals are exercise_residuals.h's.

#include <Eigen/Core>
#include <memory>
#include <numeric>
#include <vector>

#include "exercise_residuals.h"
#include "mmt/align/nearest.h"
#include "mmt/core/image.h"
#include "mmt/model/articulated.h"

namespace mmt::model {

// What the estimate sees of one frame: the silhouettes' distance transforms (with bicubic
// interpolators for Ceres), the colour images, for the first frame the surface voxels of its visual
// hull, and for the others the coloured surface points (CSPs) of its hull.
struct ExerciseFrame {
  std::vector<Image8> masks;
  std::vector<ImageF> dt;
  std::vector<std::unique_ptr<DistanceGrid>> dt_grid;
  std::vector<std::unique_ptr<DistanceInterpolator>> dt_interp;
  std::vector<Image8> colors;
  std::vector<std::unique_ptr<ColorGrid>> color_grid;
  std::vector<std::unique_ptr<ColorInterpolator>> color_interp;
  std::vector<Eigen::Vector3f> hull;
  std::vector<Eigen::Vector3d> csp;  // points on the true surface, from silhouette edges and colour
};

// Up to `max` indices spread evenly over `from`.
inline std::vector<int> Spread(const std::vector<int>& from, int max) {
  if (max <= 0 || static_cast<int>(from.size()) <= max) return from;
  std::vector<int> out(max);
  for (int i = 0; i < max; ++i) out[i] = from[static_cast<size_t>(static_cast<int64_t>(i) * from.size() / max)];
  return out;
}

inline std::vector<int> AllIndices(size_t n) {
  std::vector<int> v(n);
  std::iota(v.begin(), v.end(), 0);
  return v;
}

inline std::vector<Eigen::Vector3f> ToFloat(const std::vector<Eigen::Vector3d>& v, const std::vector<int>& idx) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(v[i].cast<float>());
  return out;
}

// A point's silhouette distance (pixels, capped) averaged over the cameras whose image it is in
// (0 when none).
float PointCost(const std::vector<capture::Camera>& cams, const ExerciseFrame& f, const Eigen::Vector3d& p, float cap);

// Membership of the largest connected piece of the points marked in `in` (graph edges between
// marked points only).
std::vector<int> LargestComponent(const std::vector<std::vector<int>>& graph, const std::vector<uint8_t>& in);

class ExerciseEstimator {
 public:
  ExerciseEstimator(const std::vector<capture::Camera>& cams, const ModelSurface& model, bool hinge, const ExerciseOptions& o)
      : cams_(cams), model_(model), hinge_(hinge), options_(o), cap_px_(static_cast<float>(o.cap_px)) {}
  // The estimator keeps references to its inputs: no temporaries.
  ExerciseEstimator(std::vector<capture::Camera>&&, const ModelSurface&, bool, const ExerciseOptions&) = delete;
  ExerciseEstimator(const std::vector<capture::Camera>&, ModelSurface&&, bool, const ExerciseOptions&) = delete;
  ExerciseEstimator(const std::vector<capture::Camera>&, const ModelSurface&, bool, ExerciseOptions&&) = delete;

  ExerciseResult Run(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume);

 private:
  // The model builder's kernels (tests/bench/model_bench.cc) run the steps below one at a time.
  friend struct ExerciseEstimatorKernels;
  using Vec3 = Eigen::Vector3d;
  using Pixels = std::vector<std::vector<Eigen::Vector2d>>;  // per camera
  // What the moving part's motion in a frame is fitted to: its points (all fitted, the refinement's
  // share, the coarse search's share), the silhouette pixels the rest leaves unexplained and the
  // unexplained CSPs (all, and the coarse search's share).
  struct MovingSets {
    std::vector<int> mov, fwd, fwd_small;
    Pixels un, un_small;
    std::vector<Vec3> csp, csp_small;
  };

  // articulated.cc
  void Observe(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume);
  // Run's steps: what it sees, the model placed into frame 0 and the first segmentation; each
  // round's motions of the rest (and the parts' indices); the first round's candidates for the
  // moving part's motion in frame f.
  void Prepare(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume);
  void AlignBaseMotions();
  std::vector<Rigid3d> Candidates(int f) const;

  // part_motion.cc
  Rigid3d Place();
  Rigid3d AlignBase(int t, const Rigid3d& start, const std::vector<int>& points) const;
  Rigid3d AlignMoving(int t, const std::vector<Rigid3d>& candidates, const Rigid3d& previous, bool slides, bool twists) const;
  MovingSets SetsFor(int t) const;
  // The candidates' coarse scores (the small sets), each with the pull towards the previous motion.
  std::vector<double> ScoreCandidates(int t, const MovingSets& sets, const std::vector<Rigid3d>& candidates, const Rigid3d& previous) const;
  double Smooth(const Rigid3d& g, const Rigid3d& previous) const;
  Pixels Unexplained(int t, int max_per_camera) const;
  Pixels ProjectMoving(int t, const Rigid3d& g, const std::vector<int>& pts) const;
  void MatchPixels(const Pixels& un, const Pixels& proj, std::vector<std::vector<int>>* match, std::vector<std::vector<double>>* dist) const;
  double ScoreMoving(int t, const Rigid3d& g, const std::vector<int>& fwd, const Pixels& un, const std::vector<int>& cover,
                     const std::vector<Vec3>& csp = {}) const;
  void IndexParts();
  std::vector<Vec3> UnexplainedCsps(int t, int max) const;
  void NearestMoving(const Rigid3d& g, const std::vector<Vec3>& csp, std::vector<int>* nn, std::vector<float>* d2) const;
  double CspScore(const Rigid3d& g, const std::vector<Vec3>& csp) const;
  bool Faces(int t, const Rigid3d& g, int i, int k, Vec3* world) const;
  double ColorScore(int t, const Rigid3d& g, const std::vector<int>& pts) const;
  // The terms of frame t at the part's motion g, added to `blocks`: the points' silhouettes seen
  // through `post`; the unexplained pixels, the colours and the unexplained CSPs, whose weights
  // `forward` (the silhouette terms' count) balances.
  void AddSilhouetteTerms(int t, const Rigid3d& post, const std::vector<int>& pts, const MotionBlocks& blocks) const;
  void AddPixelTerms(int t, const Rigid3d& g, const Pixels& un, const std::vector<int>& cover, int forward, const MotionBlocks& blocks) const;
  void AddColorTerms(int t, const Rigid3d& g, const std::vector<int>& pts, int forward, const MotionBlocks& blocks) const;
  void AddCspTerms(const Rigid3d& g, const std::vector<Vec3>& csp, int forward, const MotionBlocks& blocks) const;

  // joint_centre.cc
  void SolveCentre();
  void Bundle();
  void CentreOnAxis();
  Vec3 LongAxisOf(const std::vector<int>& pts) const;
  std::vector<int> FitPoints() const;
  Vec3 ProximalEnd() const;
  double CentreStdMm() const;
  double ConditioningStdMm() const;
  double StdMm(const Eigen::Matrix3d& cov) const;

  // segmentation.cc
  void InitialSegmentation();
  int Segment();

  const std::vector<capture::Camera>& cams_;
  const ModelSurface& model_;
  const bool hinge_;
  const ExerciseOptions& options_;
  const float cap_px_;
  double metres_per_px_ = 0.006;  // metres per pixel at the subject

  std::vector<ExerciseFrame> frames_;
  std::vector<Vec3> points_;  // model points placed into the exercise's frame 0
  std::vector<Vec3> normals_;  // ... and their normals
  std::vector<uint8_t> moving_;  // per point: moves with the part
  std::vector<float> evidence_;  // per point: silhouette cost staying minus moving, over the frames
  std::vector<std::vector<int>> graph_;  // surface neighbours
  std::vector<Rigid3d> base_motion_;  // B_t
  std::vector<Rigid3d> relative_;  // G_t: moving relative to the rest, y_t = B_t G_t y
  Vec3 turn_centre_ = Vec3::Zero();  // centre the free motions turn about (the boundary of the part)
  Vec3 centre_ = Vec3::Zero();  // joint centre (exercise coordinates)
  Vec3 prior_ = Vec3::Zero();  // its prior: where the moving part meets the rest
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();  // the centre's covariance
  Eigen::Matrix3d floor_cov_ = Eigen::Matrix3d::Zero();  // the same at a quarter-pixel noise: conditioning alone
  Vec3 axis_ = Vec3::UnitX();  // a hinge's axis
  std::unique_ptr<align::NearestIndex> index_all_;
  // The rest's and the moving part's points (exercise frame 0), for matching CSPs.
  std::unique_ptr<align::NearestIndex> base_index_, moving_index_;
  std::vector<int> base_ids_, moving_ids_;
  ExerciseResult result_;
};

}  // namespace mmt::model
