#pragma once
// The residuals of a joint exercise (private to the model module; exercise_estimator.h uses them).
//
// A part's motion in frame t is G y = R(w) (y - c) + c + t, seen through the fixed motion `post` of
// the rest, so a model point y of the part is at post G y. Each residual below is one functor,
// templated for Ceres' automatic differentiation, given the motion as (w, c, t); the three
// parameterisations at the end (free, ball, hinge) turn parameter blocks into (w, c, t), and
// MotionBlocks adds any residual to a problem in one of them.

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

#include "mmt/capture/camera.h"
#include "mmt/core/rigid.h"
#include "mmt/core/so3_jacobian.h"

namespace mmt::model {

using DistanceGrid = ceres::Grid2D<float, 1>;
using DistanceInterpolator = ceres::BiCubicInterpolator<DistanceGrid>;
using ColorGrid = ceres::Grid2D<uint8_t, 3>;
using ColorInterpolator = ceres::BiCubicInterpolator<ColorGrid>;

// post G y, G the rotation w about c followed by the translation t.
template <typename T>
Eigen::Matrix<T, 3, 1> MovedPoint(const T* w, const T* c, const T* t, const Rigid3d& post, const Eigen::Vector3d& y) {
  const T d[3] = {T(y.x()) - c[0], T(y.y()) - c[1], T(y.z()) - c[2]};
  T q[3];
  ceres::AngleAxisRotatePoint(w, d, q);
  const Eigen::Matrix<T, 3, 1> g(q[0] + c[0] + t[0], q[1] + c[1] + t[1], q[2] + c[2] + t[2]);
  return post.rotation.cast<T>() * g + post.translation.cast<T>();
}

// Silhouette: a model point y of the part projects inside every silhouette,
//   r = weight DT(pi(post G y)),
// DT the silhouette's distance transform (pixels, 0 inside), bicubic.
struct SilhouetteResidual {
  static constexpr int kResiduals = 1;
  const capture::Camera* cam = nullptr;
  const DistanceInterpolator* dt = nullptr;
  Rigid3d post = Rigid3d::Identity();
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  double weight = 1.0;

  template <typename T>
  bool operator()(const T* w, const T* c, const T* t, T* r) const {
    const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, MovedPoint(w, c, t, post, y));
    dt->Evaluate(px.y(), px.x(), r);
    r[0] *= T(weight);
    return true;
  }
  // The residual at the pixel and its derivative in (x, y), for FreeImageCost.
  void AtPixel(const Eigen::Vector2d& px, double* r, Eigen::Matrix<double, 1, 2>* d) const {
    double dr, dc;
    dt->Evaluate(px.y(), px.x(), r, &dr, &dc);
    r[0] *= weight;
    if (d) *d << weight * dc, weight * dr;
  }
};

// Pixel: a silhouette pixel u the rest does not explain is covered by the part, through the model
// point y that projects nearest to it,
//   r = weight (pi(post G y) - u).
struct PixelResidual {
  static constexpr int kResiduals = 2;
  const capture::Camera* cam = nullptr;
  Rigid3d post = Rigid3d::Identity();
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  Eigen::Vector2d u = Eigen::Vector2d::Zero();
  double weight = 1.0;

  template <typename T>
  bool operator()(const T* w, const T* c, const T* t, T* r) const {
    const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, MovedPoint(w, c, t, post, y));
    r[0] = (px.x() - T(u.x())) * T(weight);
    r[1] = (px.y() - T(u.y())) * T(weight);
    return true;
  }
  void AtPixel(const Eigen::Vector2d& px, double* r, Eigen::Matrix<double, 2, 2>* d) const {
    r[0] = (px.x() - u.x()) * weight;
    r[1] = (px.y() - u.y()) * weight;
    if (d) *d = weight * Eigen::Matrix2d::Identity();
  }
};

// Colour: a model point keeps its colour in a camera that faces it,
//   r = weight (I(pi(post G y)) - colour), per channel,
// I the frame's image (bicubic), weight = color_weight / color_sigma, balanced by count.
struct ColorResidual {
  static constexpr int kResiduals = 3;
  const capture::Camera* cam = nullptr;
  const ColorInterpolator* image = nullptr;
  Rigid3d post = Rigid3d::Identity();
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  Eigen::Vector3d color = Eigen::Vector3d::Zero();  // the point's, 8-bit levels
  double weight = 1.0;

  template <typename T>
  bool operator()(const T* w, const T* c, const T* t, T* r) const {
    const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, MovedPoint(w, c, t, post, y));
    T v[3];
    image->Evaluate(px.y(), px.x(), v);
    for (int k = 0; k < 3; ++k) r[k] = (v[k] - T(color[k])) * T(weight);
    return true;
  }
  void AtPixel(const Eigen::Vector2d& px, double* r, Eigen::Matrix<double, 3, 2>* d) const {
    double v[3], dr[3], dc[3];
    image->Evaluate(px.y(), px.x(), v, dr, dc);
    for (int k = 0; k < 3; ++k) {
      r[k] = (v[k] - color[k]) * weight;
      if (d) d->row(k) << weight * dc[k], weight * dr[k];
    }
  }
};

// Surface: a point h on the frame's surface (a hull voxel, or a coloured surface point the rest
// does not explain), taken back into the part's frame 0 as h0 = post^-1 h, lies on the model's
// surface at its nearest point m with normal n,
//   r = weight n . (G^-1 h0 - m),   G^-1 x = R(-w) (x - c - t) + c.
struct SurfaceResidual {
  static constexpr int kResiduals = 1;
  Eigen::Vector3d h0 = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero(), n = Eigen::Vector3d::Zero();
  double weight = 1.0;

  template <typename T>
  bool operator()(const T* w, const T* c, const T* t, T* r) const {
    const T d[3] = {T(h0.x()) - c[0] - t[0], T(h0.y()) - c[1] - t[1], T(h0.z()) - c[2] - t[2]};
    const T wn[3] = {-w[0], -w[1], -w[2]};
    T z[3];
    ceres::AngleAxisRotatePoint(wn, d, z);
    T s = T(0);
    for (int k = 0; k < 3; ++k) s += T(n[k]) * (z[k] + c[k] - T(m[k]));
    r[0] = s * T(weight);
    return true;
  }
};

// Free motion about a fixed centre c0: parameter blocks (w, t).
template <class Residual>
struct FreeMotion {
  Residual residual;
  Eigen::Vector3d c0;
  template <typename T>
  bool operator()(const T* w, const T* t, T* r) const {
    const T c[3] = {T(c0.x()), T(c0.y()), T(c0.z())};
    return residual(w, c, t, r);
  }
};

// The image residuals above (silhouette, pixel, colour) under a free motion about c0, blocks
// (w, t), with derivatives in closed form instead of automatic ones: post G y and its derivative
// (d(R(w) d)/dw = -[R(w) d]x J_l(w)), the camera's analytic projection Jacobian, and the residual's
// derivative in the pixel (Residual::AtPixel). The derivatives equal FreeMotion<Residual>'s under
// automatic differentiation to rounding (test ExerciseResiduals.AnalyticFreeMotionMatchesAutomatic).
template <class Residual>
class FreeImageCost final : public ceres::SizedCostFunction<Residual::kResiduals, 3, 3> {
 public:
  FreeImageCost(const Residual& residual, const Eigen::Vector3d& c0) : residual_(residual), c0_(c0) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    constexpr int n = Residual::kResiduals;
    const double* w = parameters[0];
    const double* t = parameters[1];
    const Eigen::Vector3d d = residual_.y - c0_;
    Eigen::Vector3d q;
    ceres::AngleAxisRotatePoint(w, d.data(), q.data());
    const Eigen::Vector3d x = residual_.post.rotation * (q + c0_ + Eigen::Vector3d(t[0], t[1], t[2])) + residual_.post.translation;
    if (!jacobians || (!jacobians[0] && !jacobians[1])) {
      residual_.AtPixel(capture::ProjectToPixel<double>(*residual_.cam, x), residuals, nullptr);
      return true;
    }
    Eigen::Vector2d px;
    Eigen::Matrix<double, 2, 3> J;
    if (!residual_.cam->ProjectWithJacobian(x, &px, &J)) {  // at the camera plane: no direction
      px = capture::ProjectToPixel<double>(*residual_.cam, x);
      J.setZero();
    }
    Eigen::Matrix<double, n, 2> dpx;
    residual_.AtPixel(px, residuals, &dpx);
    const Eigen::Matrix<double, n, 3> dt = dpx * J * residual_.post.rotation;  // d r / d t
    using Rows = Eigen::Map<Eigen::Matrix<double, n, 3, Eigen::RowMajor>>;  // Ceres: row-major n x 3
    if (jacobians[1]) Rows{jacobians[1]} = dt;
    if (jacobians[0]) Rows{jacobians[0]} = -dt * Skew<double>(q) * So3LeftJacobian(Eigen::Vector3d(w[0], w[1], w[2]));
    return true;
  }

 private:
  Residual residual_;
  Eigen::Vector3d c0_;
};

// A ball joint: a rotation about the centre all frames share, blocks (c, w).
template <class Residual>
struct BallMotion {
  Residual residual;
  template <typename T>
  bool operator()(const T* c, const T* w, T* r) const {
    const T t[3] = {T(0), T(0), T(0)};
    return residual(w, c, t, r);
  }
};

// A hinge: rotation by theta about the shared axis a = cos(phi) e1 + sin(phi) e2 through the shared
// centre, blocks (c, phi, theta). The axis stays perpendicular to the part's long axis (e1, e2 span
// the plane normal to it): silhouettes of a limb hardly show its twist about its own axis, which
// would otherwise tilt the hinge towards the bone.
template <class Residual>
struct HingeMotion {
  Residual residual;
  Eigen::Vector3d e1, e2;
  template <typename T>
  bool operator()(const T* c, const T* phi, const T* theta, T* r) const {
    const T ca = cos(phi[0]), sa = sin(phi[0]);
    T w[3];
    for (int k = 0; k < 3; ++k) w[k] = (ca * T(e1[k]) + sa * T(e2[k])) * theta[0];
    const T t[3] = {T(0), T(0), T(0)};
    return residual(w, c, t, r);
  }
};

// One frame's motion parameters in a problem, in one of the three parameterisations; Add puts a
// residual on them. The blocks are the caller's and must outlive the problem's solve.
class MotionBlocks {
 public:
  static MotionBlocks Free(ceres::Problem* problem, const Eigen::Vector3d& c0, double* w, double* t) {
    MotionBlocks b(problem, kFree);
    b.c0_ = c0;
    b.w_ = w;
    b.t_ = t;
    return b;
  }
  static MotionBlocks Ball(ceres::Problem* problem, double* c, double* w) {
    MotionBlocks b(problem, kBall);
    b.c_ = c;
    b.w_ = w;
    return b;
  }
  static MotionBlocks Hinge(ceres::Problem* problem, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, double* c, double* phi, double* theta) {
    MotionBlocks b(problem, kHinge);
    b.e1_ = e1;
    b.e2_ = e2;
    b.c_ = c;
    b.phi_ = phi;
    b.theta_ = theta;
    return b;
  }

  // The residual with its loss (owned by the problem; nullptr: squared).
  template <class Residual>
  void Add(const Residual& r, ceres::LossFunction* loss) const {
    constexpr int n = Residual::kResiduals;
    switch (kind_) {
      case kFree:
        if constexpr (requires { r.AtPixel(Eigen::Vector2d(), nullptr, nullptr); })  // the image residuals: closed form
          problem_->AddResidualBlock(new FreeImageCost<Residual>(r, c0_), loss, w_, t_);
        else
          problem_->AddResidualBlock(new ceres::AutoDiffCostFunction<FreeMotion<Residual>, n, 3, 3>(new FreeMotion<Residual>{r, c0_}), loss, w_, t_);
        break;
      case kBall:
        problem_->AddResidualBlock(new ceres::AutoDiffCostFunction<BallMotion<Residual>, n, 3, 3>(new BallMotion<Residual>{r}), loss, c_, w_);
        break;
      case kHinge:
        problem_->AddResidualBlock(new ceres::AutoDiffCostFunction<HingeMotion<Residual>, n, 3, 1, 1>(new HingeMotion<Residual>{r, e1_, e2_}), loss,
                                   c_, phi_, theta_);
        break;
    }
  }

 private:
  enum Kind { kFree, kBall, kHinge };
  MotionBlocks(ceres::Problem* problem, Kind kind) : problem_(problem), kind_(kind) {}
  ceres::Problem* problem_;
  Kind kind_;
  Eigen::Vector3d c0_ = Eigen::Vector3d::Zero(), e1_ = Eigen::Vector3d::UnitX(), e2_ = Eigen::Vector3d::UnitY();
  double *w_ = nullptr, *t_ = nullptr, *c_ = nullptr, *phi_ = nullptr, *theta_ = nullptr;
};

// Weak prior of the joint centre: r = (c - prior) / sigma.
struct CentrePrior {
  Eigen::Vector3d prior;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* c, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (c[k] - T(prior[k])) * T(inv_sigma);
    return true;
  }
};

// The solver options of the exercise's small problems.
inline ceres::Solver::Options ExerciseSolverOptions(int iterations) {
  ceres::Solver::Options s;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = iterations;
  s.num_threads = 1;
  s.logging_type = ceres::SILENT;
  s.function_tolerance = 1e-7;
  s.parameter_tolerance = 1e-9;
  return s;
}

}  // namespace mmt::model
