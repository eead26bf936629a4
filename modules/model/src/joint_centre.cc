// The joint of an exercise from its motions (exercise_estimator.h): the centre (and a hinge's axis)
// by least squares over the frames, then every frame bundled with the joint as a constraint.

#include "exercise_estimator.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "mmt/core/motion_about.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"

namespace mmt::model {

using Vec3 = Eigen::Vector3d;

// The joint centre from the free motions: G_t c = c for every frame, i.e. (I - R_t) c = p_t for
// G_t y = R_t y + p_t, stacked over the frames with a weak prior towards the part's boundary.
void ExerciseEstimator::SolveCentre() {
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Vec3 Atb = Vec3::Zero();
  int rows = 0;
  for (size_t t = 1; t < relative_.size(); ++t) {
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - relative_[t].rotation;
    AtA += A.transpose() * A;
    Atb += A.transpose() * relative_[t].translation;
    rows += 3;
  }
  double sigma = 0.002;  // residual scale, re-estimated below
  const double sp2 = options_.prior_sigma_m * options_.prior_sigma_m;
  Vec3 c = prior_;
  for (int it = 0; it < 3; ++it) {
    const double lambda = sigma * sigma / sp2;
    const Eigen::Matrix3d N = AtA + lambda * Eigen::Matrix3d::Identity();
    c = N.ldlt().solve(Atb + lambda * prior_);
    double ss = 0;
    for (size_t t = 1; t < relative_.size(); ++t) {
      ss += ((Eigen::Matrix3d::Identity() - relative_[t].rotation) * c - relative_[t].translation).squaredNorm();
    }
    // Not below a quarter of a pixel: a part's motion is not known better than that at the joint.
    sigma = std::max(0.25 * metres_per_px_, std::sqrt(ss / std::max(1, rows - 3)));
    cov_ = sigma * sigma * N.inverse();
  }
  floor_cov_ = std::pow(0.25 * metres_per_px_, 2) *
               (AtA + std::pow(0.25 * metres_per_px_ / options_.prior_sigma_m, 2) * Eigen::Matrix3d::Identity()).inverse();
  centre_ = c;
  if (hinge_) {
    // The axis: the dominant direction of the frames' rotation vectors, signed so the exercise is
    // positive (flexion).
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (size_t t = 1; t < relative_.size(); ++t) {
      const Vec3 w = RotationToAngleAxis(relative_[t].rotation);
      S += w * w.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
    Vec3 a = es.eigenvectors().col(2);
    double sum = 0;
    for (size_t t = 1; t < relative_.size(); ++t) sum += RotationToAngleAxis(relative_[t].rotation).dot(a);
    axis_ = sum < 0 ? Vec3(-a) : a;
  }
}

// All frames at once with the joint as a constraint: the moving part turns about the shared
// centre (and, for a hinge, about the shared axis), silhouettes forward and unexplained hull
// points backward.
void ExerciseEstimator::Bundle() {
  const int F = static_cast<int>(frames_.size());
  const std::vector<int> mov = FitPoints();
  const std::vector<int> fwd = Spread(mov, options_.moving_points);
  double c[3] = {centre_.x(), centre_.y(), centre_.z()};
  // The hinge axis in the plane normal to the part's long axis.
  const Vec3 bone = LongAxisOf(mov);
  Vec3 e1 = axis_ - axis_.dot(bone) * bone;
  if (e1.norm() < 1e-6) e1 = bone.unitOrthogonal();
  e1.normalize();
  const Vec3 e2 = bone.cross(e1);
  double phi = 0.0;
  std::vector<std::array<double, 3>> w(F);
  std::vector<double> theta(F, 0.0);
  for (int t = 0; t < F; ++t) {
    const Vec3 v = RotationToAngleAxis(relative_[t].rotation);
    w[t] = {v.x(), v.y(), v.z()};
    theta[t] = v.dot(axis_);
  }
  ceres::Problem problem;
  for (int t = 1; t < F; ++t) {
    const MotionBlocks blocks = hinge_ ? MotionBlocks::Hinge(&problem, e1, e2, c, &phi, &theta[t]) : MotionBlocks::Ball(&problem, c, w[t].data());
    const int forward = static_cast<int>(fwd.size() * cams_.size());
    AddSilhouetteTerms(t, base_motion_[t], fwd, blocks);
    AddPixelTerms(t, relative_[t], Unexplained(t, 40), fwd, forward, blocks);
    AddColorTerms(t, relative_[t], fwd, forward, blocks);
    AddCspTerms(relative_[t], UnexplainedCsps(t, 300), forward, blocks);
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePrior, 3, 3>(new CentrePrior{prior_, 1.0 / options_.prior_sigma_m}), nullptr, c);
  // A centre the motions do not pin down (ill-conditioned) stays where the least squares with its
  // prior put it; the bundle then only refines the motions.
  if (ConditioningStdMm() > options_.ill_conditioned_mm) problem.SetParameterBlockConstant(c);
  ceres::Solver::Options so = ExerciseSolverOptions(options_.solver_iterations);
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.num_threads = ThreadCount(options_.threads);
  ceres::Solver::Summary s;
  ceres::Solve(so, &problem, &s);

  centre_ = Vec3(c[0], c[1], c[2]);
  if (hinge_) {
    axis_ = (std::cos(phi) * e1 + std::sin(phi) * e2).normalized();
    double sum = 0;
    for (int t = 1; t < F; ++t) sum += theta[t];
    if (sum < 0) {
      axis_ = -axis_;
      for (double& th : theta) th = -th;
    }
    for (int t = 0; t < F; ++t) relative_[t] = MotionAbout(axis_ * theta[t], centre_);
  } else {
    for (int t = 0; t < F; ++t) relative_[t] = MotionAbout(Vec3(w[t][0], w[t][1], w[t][2]), centre_);
  }
  relative_[0] = Rigid3d::Identity();
}

// The moving points the part's motion is fitted to: those away from the joint, where the skin
// moves rigidly with the part (near it, skin and muscle blend the motions of both sides).
std::vector<int> ExerciseEstimator::FitPoints() const {
  std::vector<int> mov, far;
  const double r2 = options_.joint_exclusion_m * options_.joint_exclusion_m;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!moving_[i]) continue;
    mov.push_back(static_cast<int>(i));
    if ((points_[i] - centre_).squaredNorm() > r2) far.push_back(static_cast<int>(i));
  }
  return far.size() >= std::max<size_t>(50, mov.size() / 4) ? far : mov;
}

// Largest standard deviation of the centre (mm); for a hinge only across its axis, along which
// the limb's surface places it.
double ExerciseEstimator::ConditioningStdMm() const { return StdMm(floor_cov_); }
double ExerciseEstimator::CentreStdMm() const { return StdMm(cov_); }
double ExerciseEstimator::StdMm(const Eigen::Matrix3d& cov) const {
  Eigen::Matrix3d C = cov;
  if (hinge_) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - axis_ * axis_.transpose();
    C = P * cov * P;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * 1000.0;
}

// The long axis of points (exercise coordinates), pointing away from the joint centre.
Vec3 ExerciseEstimator::LongAxisOf(const std::vector<int>& pts) const {
  Vec3 mean = Vec3::Zero();
  for (int i : pts) mean += points_[i];
  mean /= std::max<size_t>(pts.size(), 1);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : pts) C += (points_[i] - mean) * (points_[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Vec3 a = es.eigenvectors().col(2);
  return a.dot(mean - centre_) < 0 ? Vec3(-a) : a;
}

// A hinge leaves its centre free along the axis: it goes midway between the limb's sides along
// the axis, from the moving points in a thin slab across the limb at the joint (a slab rather
// than the axis line itself, whose points one side may lack). Kept where the extent is too thin
// to be a limb's.
void ExerciseEstimator::CentreOnAxis() {
  const double reach = 0.10, slab = std::max(0.015, 3.0 * model_.voxel);
  Vec3 bone = LongAxisOf(FitPoints());
  bone = (bone - bone.dot(axis_) * axis_).normalized();
  double plus = -1e9, minus = 1e9;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!moving_[i]) continue;
    const Vec3 d = points_[i] - centre_;
    const double s = d.dot(axis_);
    if (std::abs(s) > reach || std::abs(d.dot(bone)) > slab) continue;
    plus = std::max(plus, s);
    minus = std::min(minus, s);
  }
  if (plus - minus > 0.03 && plus - minus < 2 * reach) centre_ += 0.5 * (plus + minus) * axis_;
}

// Where the moving part meets the rest: the centroid of the moving points nearest to the rest
// (the nearest 5 %). The joint's prior: it holds even where the surface graph does not join them.
Vec3 ExerciseEstimator::ProximalEnd() const {
  std::vector<int> base_idx, mov;
  for (size_t i = 0; i < points_.size(); ++i) (moving_[i] ? mov : base_idx).push_back(static_cast<int>(i));
  Vec3 c = Vec3::Zero();
  if (mov.empty()) return c;
  if (base_idx.empty()) {
    for (int i : mov) c += points_[i];
    return c / mov.size();
  }
  const align::NearestIndex index(ToFloat(points_, base_idx));
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(ToFloat(points_, mov), &nn, &d2);
  std::vector<int> order = AllIndices(mov.size());
  const size_t k = std::min(mov.size(), std::max<size_t>(10, mov.size() / 20));
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) { return d2[a] < d2[b]; });
  for (size_t j = 0; j < k; ++j) c += points_[mov[order[j]]];
  return c / k;
}

}  // namespace mmt::model
