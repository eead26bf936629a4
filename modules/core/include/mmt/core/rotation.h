#pragma once
// Rotation parameterisations. Optimisers use angle-axis (rotation vectors) on a manifold;
// Euler angles exist only for BVH/ASF input and output (docs/formats.md).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

namespace mmt {

// Skew-symmetric matrix [w]x with [w]x v = w x v.
template <typename T>
Eigen::Matrix<T, 3, 3> Skew(const Eigen::Matrix<T, 3, 1>& w) {
  Eigen::Matrix<T, 3, 3> s;
  s << T(0), -w.z(), w.y(), w.z(), T(0), -w.x(), -w.y(), w.x(), T(0);
  return s;
}

// Rodrigues: R = I + sin(t)/t [w]x + (1 - cos(t))/t^2 [w]x^2 with t = |w|.
// Below t^2 = eps the second-order Taylor expansion I + [w]x + [w]x^2 / 2 is used: it is exact to
// machine precision there and keeps the derivative finite at w = 0 (where sqrt(t^2) is not).
template <typename T>
Eigen::Matrix<T, 3, 3> AngleAxisToRotation(const Eigen::Matrix<T, 3, 1>& w) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta2 = w.squaredNorm();
  const Eigen::Matrix<T, 3, 3> k = Skew(w);
  if (theta2 > T(std::numeric_limits<double>::epsilon())) {
    const T theta = sqrt(theta2);
    const T a = sin(theta) / theta;
    const T b = (T(1) - cos(theta)) / theta2;
    return Eigen::Matrix<T, 3, 3>::Identity() + a * k + b * (k * k);
  }
  return Eigen::Matrix<T, 3, 3>::Identity() + k + T(0.5) * (k * k);
}

// Rotation about a unit axis by an angle (radians).
template <typename T>
Eigen::Matrix<T, 3, 3> AxisAngleToRotation(const Eigen::Vector3d& unit_axis, const T& angle) {
  return AngleAxisToRotation<T>(unit_axis.cast<T>() * angle);
}

// Inverse of AngleAxisToRotation, returning |w| in [0, pi]. Goes through a quaternion, which stays
// accurate near pi where the trace formula loses precision.
Eigen::Vector3d RotationToAngleAxis(const Eigen::Matrix3d& rotation);

// Nearest rotation (in Frobenius norm) to an arbitrary 3x3 matrix, by SVD.
Eigen::Matrix3d ProjectToRotation(const Eigen::Matrix3d& m);

// Angle (radians) of the relative rotation a^T b.
double RotationAngleBetween(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

// Elementary rotation about coordinate axis 0 (x), 1 (y) or 2 (z).
Eigen::Matrix3d AxisRotation(int axis, double angle_rad);

// Euler angles as BVH and ASF use them: `order` names three axes, e.g. "ZXY", and
// R = R_order[0](a0) * R_order[1](a1) * R_order[2](a2) (the first listed is the outermost).
// Any sequence of axes composes; EulerFromRotation handles the six Tait-Bryan orders.
Eigen::Matrix3d RotationFromEuler(std::string_view order, const Eigen::Vector3d& angles_rad);

// Decomposes `rotation` into Tait-Bryan angles of `order` (three distinct axes), with the middle
// angle in [-pi/2, pi/2]. At gimbal lock (middle angle +-pi/2) the third angle is set to zero and the
// first carries the whole rotation about the locked axis, so the composition is still exact.
Eigen::Vector3d EulerFromRotation(std::string_view order, const Eigen::Matrix3d& rotation);

// True when `order` is three distinct axes from {X, Y, Z} (case-insensitive).
bool IsTaitBryanOrder(std::string_view order);

// Swing-twist decomposition about a unit axis h: rotation = swing * twist, twist = Rot(h, angle).
// Returns the twist angle in (-pi, pi]; `swing_angle` receives the angle of the remaining swing.
double TwistAngleAbout(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& unit_axis, double* swing_angle = nullptr);

}  // namespace mmt
