// The tracker's solvers (solvers.h). Ceres' cost functions are one class per residual, each the
// residual function of objective.h for one observation.

#include "solvers.h"

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cstring>
#include <limits>

#include "mmt/core/parallel.h"

namespace mmt::track {

namespace {

using Vec3 = Eigen::Vector3d;
using RowMajorJacobian = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
// A residual's row over the stage's DOFs, on the stack (at most the 22 of the whole body).
using JacobianRow = Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kNumDof>;

// Every solve's own number, so the posed model cached per thread is never one of another solve.
std::atomic<uint64_t> next_solve{1};

// A residual block over the stage's DOFs (one parameter block, the DOFs in the stage's order); the
// other DOFs stay at `base`. Subclasses write their residuals and, when asked, the row-major
// Jacobian (zeroed first), from the pose the parameters make.
class StageCost : public ceres::CostFunction {
 public:
  StageCost(const Objective* objective, const Stage* st, const body::Pose* base, uint64_t solve, int residuals)
      : objective_(objective), st_(st), base_(base), solve_(solve) {
    set_num_residuals(residuals);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(st->dofs.size()));
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const final {
    const int na = static_cast<int>(st_->dofs.size());
    body::Pose q = *base_;
    for (int i = 0; i < na; ++i) q[st_->dofs[i]] = params[0][i];
    const bool jac = jacobians && jacobians[0];
    RowMajorJacobian J(jac ? jacobians[0] : nullptr, jac ? num_residuals() : 0, na);
    if (jac) J.setZero();
    std::fill(residuals, residuals + num_residuals(), 0.0);
    Residuals(q, residuals, jac ? &J : nullptr);
    return true;
  }

 protected:
  virtual void Residuals(const body::Pose& q, double* residuals, RowMajorJacobian* J) const = 0;

  // Sample point n at pose q with its Jacobian over the stage's DOFs.
  void PosedPoint(const body::Pose& q, int n, Vec3* x, PointJacobianMatrix* Jx) const {
    const int na = static_cast<int>(st_->dofs.size());
    std::array<int, kNumDof> col;
    col.fill(-1);
    for (int i = 0; i < na; ++i) col[st_->dofs[i]] = i;
    Jx->resize(3, na);
    objective_->PointJacobian(PosedAt(q), n, col, na, x, Jx);
  }

  // Sample point n at pose q projected into camera k, with its Jacobian; false behind the camera.
  bool ProjectedPoint(const body::Pose& q, int n, int k, PointJacobianMatrix* Jx, Projection* proj) const {
    Vec3 x;
    PosedPoint(q, n, &x, Jx);
    return Project(objective_->cues().cams[k], x, proj);
  }

  const Objective* objective_;
  const Stage* st_;

 private:
  // Forward kinematics once per parameter value and thread (the blocks of a solve share a pose).
  const Posed& PosedAt(const body::Pose& q) const {
    thread_local struct {
      uint64_t solve = 0;
      body::Pose q = body::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
      Posed posed;
    } cache;
    if (cache.solve != solve_ || std::memcmp(cache.q.data(), q.data(), sizeof(double) * kNumDof) != 0) {
      PoseModel(objective_->model().body, q, &cache.posed);
      cache.q = q;
      cache.solve = solve_;
    }
    return cache.posed;
  }

  const body::Pose* base_;
  uint64_t solve_;
};

// A residual of sample point n seen by camera k, with the cue's multiplier.
class ViewCost : public StageCost {
 public:
  ViewCost(const Objective* o, const Stage* st, const body::Pose* base, uint64_t solve, int residuals, int n, int k, double scale)
      : StageCost(o, st, base, solve, residuals), n_(n), k_(k), scale_(scale) {}

 protected:
  // The residuals from the point's projection into camera k, `J` rows when given.
  virtual void ViewResiduals(const CameraCue& cc, const Projection& proj, const PointJacobianMatrix& Jx, double* residuals,
                             RowMajorJacobian* J) const = 0;
  int n_, k_;
  double scale_;

 private:
  void Residuals(const body::Pose& q, double* residuals, RowMajorJacobian* J) const final {
    PointJacobianMatrix Jx;
    Projection proj;
    if (ProjectedPoint(q, n_, k_, &Jx, &proj)) ViewResiduals(objective_->cues().cams[k_], proj, Jx, residuals, J);
  }
};

// Sample point n in camera k's silhouette (SilhouetteResidual): one residual.
class SilhouetteCost final : public ViewCost {
 public:
  SilhouetteCost(const Objective* o, const Stage* st, const body::Pose* base, uint64_t solve, int n, int k, double scale)
      : ViewCost(o, st, base, solve, 1, n, k, scale) {}

 private:
  void ViewResiduals(const CameraCue& cc, const Projection& proj, const PointJacobianMatrix& Jx, double* residuals,
                     RowMajorJacobian* J) const override {
    JacobianRow row;
    bool flat;
    if (SilhouetteResidual(cc, proj, Jx, scale_, &residuals[0], J ? &row : nullptr, &flat) && J) J->row(0) = row;
  }
};

// Sample point n's colour in camera k, which sees it (ColorResidual): three residuals, R, G, B.
class ColorCost final : public ViewCost {
 public:
  ColorCost(const Objective* o, const Stage* st, const body::Pose* base, uint64_t solve, int n, int k, double scale)
      : ViewCost(o, st, base, solve, 3, n, k, scale) {}

 private:
  void ViewResiduals(const CameraCue& cc, const Projection& proj, const PointJacobianMatrix& Jx, double* residuals,
                     RowMajorJacobian* J) const override {
    const Eigen::Vector3f& target = objective_->model().colors[objective_->sample()[n_]];
    JacobianRow row;
    for (int ch = 0; ch < 3; ++ch) {
      if (!ColorResidual(cc, proj, Jx, ch, target[ch], scale_, &residuals[ch], J ? &row : nullptr)) return;
      if (J) J->row(ch) = row;
    }
  }
};

// A hull voxel against its sample point (HullPlaneResidual: one residual; HullPointResidual: three).
class HullCost final : public StageCost {
 public:
  HullCost(const Objective* o, const Stage* st, const body::Pose* base, uint64_t solve, std::pair<int, int> pair, double scale)
      : StageCost(o, st, base, solve, o->settings().plane ? 1 : 3), pair_(pair), scale_(scale) {}

 private:
  void Residuals(const body::Pose& q, double* residuals, RowMajorJacobian* J) const override {
    Vec3 x;
    PointJacobianMatrix Jx;
    PosedPoint(q, pair_.first, &x, &Jx);
    const Vec3 d = objective_->cues().hull_points[pair_.second].cast<double>();
    JacobianRow row;
    if (objective_->settings().plane) {
      residuals[0] = HullPlaneResidual(x, Jx, d, objective_->cues().hull_normals[pair_.second].cast<double>(), scale_, J ? &row : nullptr);
      if (J) J->row(0) = row;
      return;
    }
    for (int k = 0; k < 3; ++k) {
      residuals[k] = HullPointResidual(x, Jx, d, k, scale_, J ? &row : nullptr);
      if (J) J->row(k) = row;
    }
  }
  std::pair<int, int> pair_;
  double scale_;
};

// The pulls to the prediction: r_i = w_i (q_i - p_i) for each DOF (Objective::PriorWeight), then
// each ball joint's twist about its bone (Objective::TwistTerm).
class PriorCost final : public StageCost {
 public:
  PriorCost(const Objective* o, const Stage* st, const body::Pose* base, uint64_t solve)
      : StageCost(o, st, base, solve, static_cast<int>(st->dofs.size() + BallJoints(*st).size())) {}

 private:
  void Residuals(const body::Pose& q, double* residuals, RowMajorJacobian* J) const override {
    const int na = static_cast<int>(st_->dofs.size());
    for (int i = 0; i < na; ++i) {
      const int dof = st_->dofs[i];
      const double w = objective_->PriorWeight(dof);
      residuals[i] = w * (q[dof] - objective_->prediction()[dof]);
      if (J) (*J)(i, i) = w;
    }
    int r = na;
    for (int j : BallJoints(*st_)) {
      Eigen::RowVector3d grad;
      residuals[r] = objective_->TwistTerm(q, j, &grad);
      if (J) {
        const int c0 = static_cast<int>(std::find(st_->dofs.begin(), st_->dofs.end(), body::JointTable(j).pose_offset) - st_->dofs.begin());
        J->block<1, 3>(r, c0) = grad;
      }
      ++r;
    }
  }
};

}  // namespace

int SolveLm(const Objective& objective, const Stage& st, const Correspondences& c, int iterations, body::Pose* q) {
  const double step_tolerance = objective.options().step_tolerance;
  Evaluation ev;
  double cost = objective.Evaluate(*q, st, c, true, &ev);
  double lambda = 1e-3;
  const int na = static_cast<int>(st.dofs.size());
  int done = 0;
  for (int it = 0; it < iterations; ++it) {
    ++done;
    Eigen::MatrixXd A = ev.H;
    for (int a = 0; a < na; ++a) A(a, a) += lambda * std::max(ev.H(a, a), 1e-9) + 1e-12;
    const Eigen::VectorXd delta = A.ldlt().solve(-ev.g);
    if (!delta.allFinite()) break;
    body::Pose trial = *q;
    for (int a = 0; a < na; ++a) trial[st.dofs[a]] += delta[a];
    objective.Clamp(&trial);
    // A step shorter than the tolerance is the last (taken when it lowers the cost, since any step
    // after it would be shorter still); the last trial's normal equations would never be used, so
    // its cost alone is evaluated (a third of the work).
    const bool converged = delta.norm() < step_tolerance;
    Evaluation ev2;
    const double cost2 = objective.Evaluate(trial, st, c, it + 1 < iterations && !converged, &ev2);
    if (converged) {
      if (cost2 < cost) *q = trial;
      break;
    }
    if (cost2 < cost) {
      const double gain = cost - cost2;
      *q = trial;
      cost = cost2;
      ev = std::move(ev2);
      lambda = std::max(lambda / 3, 1e-9);
      if (gain < 1e-10 * std::max(1.0, cost) || delta.norm() < 1e-7) break;
    } else {
      lambda *= 4;
      if (lambda > 1e6) break;
    }
  }
  return done;
}

int SolveCeres(const Objective& objective, const Stage& st, const Correspondences& c, int iterations, body::Pose* q) {
  const uint64_t solve = next_solve++;
  const int na = static_cast<int>(st.dofs.size());
  std::vector<double> x(na);
  for (int a = 0; a < na; ++a) x[a] = (*q)[st.dofs[a]];
  const body::Pose base = *q;
  ceres::Problem problem;
  const TrackModel& model = objective.model();
  const std::vector<int>& sample = objective.sample();
  const int K = static_cast<int>(objective.cues().cams.size());
  const bool color = objective.UseColor() && c.norm.color > 0;
  const Objective* o = &objective;
  for (size_t n = 0; n < sample.size(); ++n) {
    if (!st.parts[model.parts[sample[n]]]) continue;
    for (int k = 0; k < K; ++k) {
      problem.AddResidualBlock(new SilhouetteCost(o, &st, &base, solve, static_cast<int>(n), k, objective.SilhouetteScale(c)),
                               new ceres::HuberLoss(c.norm.sil * kHuberSilhouettePx), x.data());
      if (color && (c.visible[n] >> k & 1u)) {
        problem.AddResidualBlock(new ColorCost(o, &st, &base, solve, static_cast<int>(n), k, objective.ColorScale(c)),
                                 new ceres::CauchyLoss(c.norm.color * kCauchyColor), x.data());
      }
    }
  }
  for (const std::pair<int, int>& pair : c.hull) {
    problem.AddResidualBlock(new HullCost(o, &st, &base, solve, pair, Objective::HullScale(c)), new ceres::HuberLoss(c.norm.hull * kHuberHullCm),
                             x.data());
  }
  problem.AddResidualBlock(new PriorCost(o, &st, &base, solve), nullptr, x.data());
  for (int a = 0; a < na; ++a) {
    const body::DofLimit& l = model.body.limits[st.dofs[a]];
    if (l.lower > -1e299) problem.SetParameterLowerBound(x.data(), a, l.lower);
    if (l.upper < 1e299) problem.SetParameterUpperBound(x.data(), a, l.upper);
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  so.max_num_iterations = iterations;
  so.num_threads = ThreadCount(objective.options().threads);
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  for (int a = 0; a < na; ++a) (*q)[st.dofs[a]] = x[a];
  objective.Clamp(q);
  return static_cast<int>(summary.iterations.size());
}

}  // namespace mmt::track
