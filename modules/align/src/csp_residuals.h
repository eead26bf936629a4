#pragma once
// The residuals of the silhouette and csp strategies (strategies.cc): a CSP carried by the motion
// M x = R(w) (x - c) + c + t (or its inverse) must project inside the other frame's silhouettes
// (its distance transform, bicubic) and, with colour, onto its own colour. Each comes twice: the
// templated functor for Ceres' automatic derivatives (the reference, and what the point-to-plane
// term still uses), and a cost function with closed-form derivatives, which the strategies use:
// automatic differentiation was a third of a turntable's alignment. A private header of the align
// module; tests/align/csp_residuals_test.cc compares the two.

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>

#include <Eigen/Core>

#include "mmt/capture/camera.h"
#include "mmt/core/rotation.h"
#include "mmt/core/so3_jacobian.h"

namespace mmt::align {

using DistanceGrid = ceres::Grid2D<float, 1>;
using DistanceInterp = ceres::BiCubicInterpolator<DistanceGrid>;
using ColorGrid = ceres::Grid2D<uint8_t, 3>;
using ColorInterp = ceres::BiCubicInterpolator<ColorGrid>;

template <typename T>
void Transform(const T* w, const T* t, const Eigen::Vector3d& c, bool inverse, const T* p, T* q) {
  if (!inverse) {
    const T d[3] = {p[0] - T(c.x()), p[1] - T(c.y()), p[2] - T(c.z())};
    ceres::AngleAxisRotatePoint(w, d, q);
    for (int k = 0; k < 3; ++k) q[k] += T(c[k]) + t[k];
  } else {
    const T d[3] = {p[0] - T(c.x()) - t[0], p[1] - T(c.y()) - t[1], p[2] - T(c.z()) - t[2]};
    const T wn[3] = {-w[0], -w[1], -w[2]};
    ceres::AngleAxisRotatePoint(wn, d, q);
    for (int k = 0; k < 3; ++k) q[k] += T(c[k]);
  }
}

// r = DT(pi(M p)) (or pi(M^-1 p)): a point that must lie inside the silhouette, pixels.
struct SilhouetteResidual {
  SilhouetteResidual(const capture::Camera* cam, const DistanceInterp* dt, const Eigen::Vector3d& p, const Eigen::Vector3d& c, bool inverse)
      : cam(cam), dt(dt), p(p), c(c), inverse(inverse) {}
  template <typename T>
  bool operator()(const T* w, const T* t, T* r) const {
    const T x[3] = {T(p.x()), T(p.y()), T(p.z())};
    T q[3];
    Transform(w, t, c, inverse, x, q);
    const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, Eigen::Matrix<T, 3, 1>(q[0], q[1], q[2]));
    dt->Evaluate(px.y(), px.x(), r);
    return true;
  }
  static ceres::CostFunction* Create(const capture::Camera* cam, const DistanceInterp* dt, const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                                     bool inverse) {
    return new ceres::AutoDiffCostFunction<SilhouetteResidual, 1, 3, 3>(new SilhouetteResidual(cam, dt, p, c, inverse));
  }
  const capture::Camera* cam;
  const DistanceInterp* dt;
  Eigen::Vector3d p, c;
  bool inverse;
};

// r = (I(pi(M p)) - c) / sigma: colour constancy of a CSP in a camera that sees it.
struct ColorResidual {
  ColorResidual(const capture::Camera* cam, const ColorInterp* img, const Eigen::Vector3d& p, const Eigen::Vector3d& c, double sigma,
                const Eigen::Vector3d& centre, bool inverse)
      : cam(cam), img(img), p(p), c(c), centre(centre), inv_sigma(1.0 / sigma), inverse(inverse) {}
  template <typename T>
  bool operator()(const T* w, const T* t, T* r) const {
    const T x[3] = {T(p.x()), T(p.y()), T(p.z())};
    T q[3];
    Transform(w, t, centre, inverse, x, q);
    const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, Eigen::Matrix<T, 3, 1>(q[0], q[1], q[2]));
    T v[3];
    img->Evaluate(px.y(), px.x(), v);
    for (int k = 0; k < 3; ++k) r[k] = (v[k] - T(c[k])) * T(inv_sigma);
    return true;
  }
  static ceres::CostFunction* Create(const capture::Camera* cam, const ColorInterp* img, const Eigen::Vector3d& p, const Eigen::Vector3d& c,
                                     double sigma, const Eigen::Vector3d& centre, bool inverse) {
    return new ceres::AutoDiffCostFunction<ColorResidual, 3, 3, 3>(new ColorResidual(cam, img, p, c, sigma, centre, inverse));
  }
  const capture::Camera* cam;
  const ColorInterp* img;
  Eigen::Vector3d p, c, centre;
  double inv_sigma;
  bool inverse;
};

// q = M p (inverse: M^-1 p) and dq / d(w, t), 3x6, in closed form:
//   M p    = R(w) (p - c) + c + t:      dq/dw = -[R(w) (p - c)]x J_l(w),         dq/dt = I
//   M^-1 p = R(-w) (p - c - t) + c:     dq/dw = [R(-w) (p - c - t)]x J_l(-w),    dq/dt = -R(-w)
inline Eigen::Vector3d MovePoint(const double* w, const double* t, const Eigen::Vector3d& c, bool inverse, const Eigen::Vector3d& p,
                                 Eigen::Matrix<double, 3, 6>* jacobian) {
  const Eigen::Vector3d wv(w[0], w[1], w[2]), tv(t[0], t[1], t[2]);
  if (!inverse) {
    const Eigen::Vector3d rotated = AngleAxisToRotation<double>(wv) * (p - c);
    if (jacobian) {
      jacobian->leftCols<3>() = -Skew<double>(rotated) * So3LeftJacobian(wv);
      jacobian->rightCols<3>().setIdentity();
    }
    return rotated + c + tv;
  }
  const Eigen::Matrix3d back = AngleAxisToRotation<double>(-wv);
  const Eigen::Vector3d rotated = back * (p - c - tv);
  if (jacobian) {
    jacobian->leftCols<3>() = Skew<double>(rotated) * So3LeftJacobian(-wv);
    jacobian->rightCols<3>() = -back;
  }
  return rotated + c;
}

// The point carried by the motion, projected into `cam`, and the channels of `image` sampled
// there: r = scale (I(pi(q)) - offset), with dr / d(w, t) from the image's bicubic gradient.
// False behind the camera (ProjectWithJacobian), which Ceres takes as a step to reject.
template <int C, class Interp>
bool ImageResidualAt(const capture::Camera& cam, const Interp& image, const Eigen::Vector3d& p, const Eigen::Vector3d& centre, bool inverse,
                     const double* offset, double scale, double const* const* x, double* r, double** jacobians) {
  Eigen::Matrix<double, 3, 6> dq;
  const Eigen::Vector3d q = MovePoint(x[0], x[1], centre, inverse, p, jacobians ? &dq : nullptr);
  Eigen::Vector2d px;
  Eigen::Matrix<double, 2, 3> dpx;
  if (!cam.ProjectWithJacobian(q, &px, &dpx)) return false;
  double v[C], drow[C], dcol[C];
  image.Evaluate(px.y(), px.x(), v, drow, dcol);
  for (int k = 0; k < C; ++k) r[k] = scale * (v[k] - offset[k]);
  if (!jacobians) return true;
  const Eigen::Matrix<double, 2, 6> dpx_dx = dpx * dq;
  for (int k = 0; k < C; ++k) {
    const Eigen::Matrix<double, 1, 6> row = scale * (dcol[k] * dpx_dx.row(0) + drow[k] * dpx_dx.row(1));
    for (int b = 0; b < 2; ++b) {
      if (jacobians[b]) {
        for (int j = 0; j < 3; ++j) jacobians[b][k * 3 + j] = row[3 * b + j];
      }
    }
  }
  return true;
}

// SilhouetteResidual with closed-form derivatives.
class SilhouetteCost final : public ceres::SizedCostFunction<1, 3, 3> {
 public:
  SilhouetteCost(const capture::Camera* cam, const DistanceInterp* dt, const Eigen::Vector3d& p, const Eigen::Vector3d& centre, bool inverse)
      : cam_(cam), dt_(dt), p_(p), centre_(centre), inverse_(inverse) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    const double zero = 0;
    return ImageResidualAt<1>(*cam_, *dt_, p_, centre_, inverse_, &zero, 1.0, x, r, jacobians);
  }

 private:
  const capture::Camera* cam_;
  const DistanceInterp* dt_;
  Eigen::Vector3d p_, centre_;
  bool inverse_;
};

// ColorResidual with closed-form derivatives.
class ColorCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  ColorCost(const capture::Camera* cam, const ColorInterp* img, const Eigen::Vector3d& p, const Eigen::Vector3d& color, double sigma,
            const Eigen::Vector3d& centre, bool inverse)
      : cam_(cam), img_(img), p_(p), color_(color), centre_(centre), inv_sigma_(1.0 / sigma), inverse_(inverse) {}
  bool Evaluate(double const* const* x, double* r, double** jacobians) const override {
    return ImageResidualAt<3>(*cam_, *img_, p_, centre_, inverse_, color_.data(), inv_sigma_, x, r, jacobians);
  }

 private:
  const capture::Camera* cam_;
  const ColorInterp* img_;
  Eigen::Vector3d p_, color_, centre_;
  double inv_sigma_;
  bool inverse_;
};

}  // namespace mmt::align
