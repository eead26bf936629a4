#include "mmt/core/rotation.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace mmt {
namespace {

int AxisIndex(char c) {
  switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'X':
      return 0;
    case 'Y':
      return 1;
    case 'Z':
      return 2;
    default:
      return -1;
  }
}

}  // namespace

Eigen::Vector3d RotationToAngleAxis(const Eigen::Matrix3d& rotation) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1.0;  // angle in [0, pi]
  const double sin_half = q.vec().norm();
  if (sin_half < 1e-12) {
    // First order: q ~ (1, w/2).
    return 2.0 * q.vec();
  }
  const double angle = 2.0 * std::atan2(sin_half, q.w());
  return q.vec() * (angle / sin_half);
}

Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return RotationToAngleAxis(a.transpose() * b).norm(); }

Eigen::Matrix3d AxisRotation(int axis, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r(i, i) = c;
  r(i, j) = -s;
  r(j, i) = s;
  r(j, j) = c;
  return r;
}

bool IsTaitBryanOrder(std::string_view order) {
  if (order.size() != 3) return false;
  const int i = AxisIndex(order[0]), j = AxisIndex(order[1]), k = AxisIndex(order[2]);
  return i >= 0 && j >= 0 && k >= 0 && i != j && j != k && i != k;
}

Eigen::Matrix3d RotationFromEuler(std::string_view order, const Eigen::Vector3d& angles_rad) {
  if (order.size() != 3) throw std::invalid_argument("Euler order must name three axes");
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (int n = 0; n < 3; ++n) {
    const int axis = AxisIndex(order[n]);
    if (axis < 0) throw std::invalid_argument("Euler order has an axis other than X, Y, Z");
    r = r * AxisRotation(axis, angles_rad[n]);
  }
  return r;
}

// R = R_i(a) R_j(b) R_k(c) with i, j, k distinct and s = +1 for cyclic (XYZ, YZX, ZXY), -1 otherwise:
//   sin b = s R(i,k),  tan a = -s R(j,k) / R(k,k),  tan c = -s R(i,j) / R(i,i).
// At cos b = 0 only a + s c (or a - s c) is defined; with c = 0, column j of R is R_i(a) e_j
// = cos a e_j + s sin a e_k, which gives a.
Eigen::Vector3d EulerFromRotation(std::string_view order, const Eigen::Matrix3d& r) {
  if (!IsTaitBryanOrder(order)) throw std::invalid_argument("Euler order must be three distinct axes");
  const int i = AxisIndex(order[0]), j = AxisIndex(order[1]), k = AxisIndex(order[2]);
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double sb = std::clamp(s * r(i, k), -1.0, 1.0);
  const double cb = std::hypot(r(i, i), r(i, j));
  const double b = std::atan2(sb, cb);
  double a, c;
  if (cb > 1e-9) {
    a = std::atan2(-s * r(j, k), r(k, k));
    c = std::atan2(-s * r(i, j), r(i, i));
  } else {
    c = 0.0;
    a = std::atan2(s * r(k, j), r(j, j));
  }
  return {a, b, c};
}

double TwistAngleAbout(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& unit_axis, double* swing_angle) {
  Eigen::Quaterniond q(rotation);
  q.normalize();
  const double along = q.vec().dot(unit_axis);
  double twist = 0.0;
  Eigen::Quaterniond twist_q = Eigen::Quaterniond::Identity();
  if (std::hypot(along, q.w()) > 1e-12) {
    twist = 2.0 * std::atan2(along, q.w());
    if (twist > M_PI) twist -= 2.0 * M_PI;
    if (twist <= -M_PI) twist += 2.0 * M_PI;
    twist_q = Eigen::Quaterniond(Eigen::AngleAxisd(twist, unit_axis));
  }
  if (swing_angle) {
    const Eigen::Quaterniond swing = q * twist_q.inverse();
    *swing_angle = 2.0 * std::atan2(swing.vec().norm(), std::abs(swing.w()));
  }
  return twist;
}

}  // namespace mmt
