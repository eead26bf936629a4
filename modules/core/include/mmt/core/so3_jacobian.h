#pragma once
// The left Jacobian of SO(3) for rotation vectors (angle-axis, mmt/core/rotation.h's convention):
//   Exp(w + e) ~ Exp(J_l(w) e) Exp(w),   so   d(Exp(w) v)/dw = -[Exp(w) v]x J_l(w).
// The analytic derivatives of the tracker's kinematic chain and of the model builder's part
// motions use it.

#include <Eigen/Core>
#include <cmath>

#include "mmt/core/rotation.h"

namespace mmt {

inline Eigen::Matrix3d So3LeftJacobian(const Eigen::Vector3d& w) {
  const double t = w.norm();
  const Eigen::Matrix3d W = Skew<double>(w);
  if (t < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / (t * t) * W + (t - std::sin(t)) / (t * t * t) * W * W;
}

}  // namespace mmt
