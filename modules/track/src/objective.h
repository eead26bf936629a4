#pragma once
// The tracker's objective (objective.cc): the body model posed with its DOFs' axes, the cues'
// correspondences and visibility at a pose, and the robust cost of a pose with its Gauss-Newton
// normal equations. Private to the track module; the solvers (solvers.h), the stage schedule
// (schedule.h) and the failure test and restarts (recovery.h) work on it.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "cues_internal.h"
#include "mmt/track/track.h"
#include "strategies.h"

namespace mmt::track {

using body::kNumDof;
using body::kNumParts;

// The robust losses' scales, before the cue's normalisation.
constexpr double kHuberSilhouettePx = 3.0;  // full-resolution pixels
constexpr double kHuberHullCm = 2.0;
constexpr double kCauchyColor = 1.0;  // in color_sigma

// A DOF's effect on a point x of a part it moves: dx/dq = axis x (x - centre), or the unit
// `axis` itself for the root's position.
struct DofAxis {
  int dof;
  bool translation;
  Eigen::Vector3d axis, centre;
};

// The model at a pose: each part's placement and the DOFs that move it, root first.
struct Posed {
  std::array<Rigid3d, kNumParts> parts;
  std::array<std::vector<DofAxis>, kNumParts> chain;
};

void PoseModel(const body::BodyModel& m, const body::Pose& q, Posed* out);

// Which DOFs a stage moves and which parts' points it looks at.
struct Stage {
  std::vector<int> dofs;
  std::array<bool, kNumParts> parts{};
};

// Each cue's residual multiplier sqrt(weight / count), so a cue weighs the same whatever its count.
struct Normalization {
  double sil = 0, hull = 0, color = 0;
};

// Correspondences and visibility at a pose, fixed during a solve.
struct Correspondences {
  std::vector<std::pair<int, int>> hull;  // (sample index, hull point)
  std::vector<uint32_t> visible;  // per sample point: bit k = camera k sees it
  Normalization norm;
};

// A cost with the normal equations H = J^T W J (full) and g = J^T W r of the stage's DOFs.
struct Evaluation {
  double cost = 0;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};

// The robust loss of a residual r with scale delta (Huber, or Cauchy when `cauchy`): its value
// rho and the iteratively reweighted least squares weight w = rho'(r) / r.
void Robust(double r, double delta, bool cauchy, double* rho, double* w);

// The objective of one frame: the model's sample points against the frame's cues, with the pull
// to the prediction. The per-frame members are set by the tracker before each fit.
class Objective {
 public:
  Objective(TrackModel model, TrackOptions options);

  const TrackModel& model() const { return model_; }
  const TrackOptions& options() const { return options_; }
  const Settings& settings() const { return settings_; }
  const std::vector<int>& sample() const { return sample_; }  // model points in the cues
  const std::vector<int>& vis_sample() const { return vis_sample_; }  // denser, for the z-buffer
  double model_min_z() const { return model_min_z_; }
  const FrameCues& cues() const { return *cues_; }

  // The frame being fitted.
  void SetCues(const FrameCues* cues) { cues_ = cues; }
  void SetPrediction(const body::Pose& q) { prediction_ = q; }
  const body::Pose& prediction() const { return prediction_; }
  // Visibility share per part at the frame's prediction (Confidence): parts seen less are held
  // harder to the prediction.
  void SetPartConfidence(const std::array<double, kNumParts>& c) { part_confidence_ = c; }
  // The hull term's reach, in hull_trim_m: wider on the first frame and on retries, where a limb
  // may start far from its silhouette.
  void SetTrimScale(double s) { trim_scale_ = s; }

  bool UseColor() const { return settings_.color && cues_ && cues_->color; }

  // Bit k of entry n: camera k sees sample point n (a z-buffer of the posed model per camera,
  // cells of ~5 full-resolution pixels, and the normal facing the camera).
  std::vector<uint32_t> Visibility(const Posed& posed) const;
  // Hull correspondences of a stage at a pose, with `visible` from Visibility, and each cue's
  // normalisation.
  Correspondences Correspond(const Posed& posed, const Stage& st, std::vector<uint32_t> visible) const;
  // Confidence per part: the share of its sample points' views that see it (visible, in an
  // image), against two views a point; 1 when every point is seen twice or more.
  std::array<double, kNumParts> Confidence(const std::vector<uint32_t>& visible) const;

  // Sample point n posed, with its Jacobian over the stage's DOFs (columns by `col`, -1: not moved).
  void PointJacobian(const Posed& posed, int n, const std::array<int, kNumDof>& col, int na, Eigen::Vector3d* x,
                     Eigen::Matrix<double, 3, Eigen::Dynamic>* J) const;
  // Residual multipliers of the silhouette, colour and hull terms (see the residuals below).
  double SilhouetteScale(const Correspondences& c) const { return c.norm.sil * (1.0 / cues_->scale); }
  double ColorScale(const Correspondences& c) const { return c.norm.color / options_.color_sigma; }
  static double HullScale(const Correspondences& c) { return c.norm.hull * 100.0; }
  // Robust cost at pose q, with the normal equations in `ev` when `jac`.
  double Evaluate(const body::Pose& q, const Stage& st, const Correspondences& c, bool jac, Evaluation* ev) const;
  // A ball joint's twist about its bone against the prediction's (residual, and its gradient over
  // the joint's three DOFs when `grad`).
  double TwistTerm(const body::Pose& q, int j, Eigen::RowVector3d* grad) const;
  // Square root of the prior's weight on a DOF (per 10 cm for the root's position, per radian else).
  double PriorWeight(int dof) const;
  void Clamp(body::Pose* q) const { body::ClampToLimits(model_.body, q); }

 private:
  double Held(int part) const;

  TrackModel model_;
  TrackOptions options_;
  Settings settings_;
  std::vector<int> sample_, vis_sample_;
  std::array<int, kNumParts> sample_per_part_{};
  double model_min_z_ = 0;
  const FrameCues* cues_ = nullptr;
  body::Pose prediction_ = body::Pose::Zero();
  std::array<double, kNumParts> part_confidence_{1, 1, 1, 1, 1, 1, 1, 1, 1};
  double trim_scale_ = 1.0;
};

// Ball joints whose three DOFs a stage moves.
std::vector<int> BallJoints(const Stage& st);

// ---- the residuals --------------------------------------------------------------------------
// One function per cue, shared by the hand-written solver's normal equations (Objective::Evaluate)
// and Ceres' cost functions (solvers.cc). x is a posed sample point and Jx = dx/dq its Jacobian
// over the stage's DOFs (PointJacobian); `row` (dr/dq, any Eigen row vector: the solvers pass
// their own without a heap allocation per residual) is filled when given.
using PointJacobianMatrix = Eigen::Matrix<double, 3, Eigen::Dynamic>;

// A point's projection into a cue image, u = pi(x), with du/dx.
struct Projection {
  Eigen::Vector2d uv;
  Eigen::Matrix<double, 2, 3> du_dx;
};
inline bool Project(const CameraCue& cc, const Eigen::Vector3d& x, Projection* p) { return cc.cam.ProjectWithJacobian(x, &p->uv, &p->du_dx); }

// Silhouette: r = a D(u), D the silhouette's distance transform (cue pixels, 0 inside) sampled
// bilinearly, a = norm.sil / scale (so r is in full-resolution pixels, weighted);
// dr/dq = a grad D(u) du/dx Jx. False where u is outside the image. `flat`: D and its gradient
// are 0 (inside the silhouette, away from its edge), so the term adds nothing.
template <typename Row>
inline bool SilhouetteResidual(const CameraCue& cc, const Projection& p, const PointJacobianMatrix& Jx, double a, double* r, Row* row, bool* flat) {
  double v, dx, dy;
  if (!SampleBilinear(cc.dist, p.uv.x(), p.uv.y(), 0, &v, &dx, &dy)) return false;
  *flat = v == 0 && dx == 0 && dy == 0;
  *r = a * v;
  if (row) *row = a * (Eigen::RowVector2d(dx, dy) * p.du_dx) * Jx;
  return true;
}

// Colour, channel ch of a camera that sees the point: r = b (I_ch(u) - c_ch), I the blurred image
// (8-bit levels) sampled bilinearly, c the model point's colour, b = norm.color / color_sigma;
// dr/dq = b grad I_ch(u) du/dx Jx. False where u is outside the image.
template <typename Row>
inline bool ColorResidual(const CameraCue& cc, const Projection& p, const PointJacobianMatrix& Jx, int ch, float target, double b, double* r,
                          Row* row) {
  double v, gx, gy;
  if (!SampleBilinear(cc.color, p.uv.x(), p.uv.y(), ch, &v, &gx, &gy)) return false;
  *r = b * (v - target);
  if (row) *row = b * (Eigen::RowVector2d(gx, gy) * p.du_dx) * Jx;
  return true;
}

// Hull, point to plane: r = a n . (x - d) for the hull voxel d with normal n, a = 100 norm.hull
// (per centimetre); dr/dq = a n^T Jx.
template <typename Row>
inline double HullPlaneResidual(const Eigen::Vector3d& x, const PointJacobianMatrix& Jx, const Eigen::Vector3d& d, const Eigen::Vector3d& n, double a,
                                Row* row) {
  if (row) *row = a * n.transpose() * Jx;
  return a * n.dot(x - d);
}

// Hull, point to point, axis k: r = a (x_k - d_k); dr/dq = a (Jx)_k.
template <typename Row>
inline double HullPointResidual(const Eigen::Vector3d& x, const PointJacobianMatrix& Jx, const Eigen::Vector3d& d, int k, double a, Row* row) {
  if (row) *row = a * Jx.row(k);
  return a * (x[k] - d[k]);
}

}  // namespace mmt::track
