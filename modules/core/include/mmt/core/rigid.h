#pragma once
// Rigid transforms named by the frames they map between: `cam_from_world * point_in_world`.
// Templated on the scalar so Ceres Jets can run through every transform.

#include <Eigen/Core>

namespace mmt {

template <typename T>
struct Rigid3 {
  using Mat3 = Eigen::Matrix<T, 3, 3>;
  using Vec3 = Eigen::Matrix<T, 3, 1>;

  Mat3 rotation = Mat3::Identity();
  Vec3 translation = Vec3::Zero();

  Rigid3() = default;
  Rigid3(const Mat3& r, const Vec3& t) : rotation(r), translation(t) {}

  static Rigid3 Identity() { return Rigid3(); }
  static Rigid3 Translation(const Vec3& t) { return Rigid3(Mat3::Identity(), t); }

  // x' = R x + t
  Vec3 operator*(const Vec3& point) const { return rotation * point + translation; }

  // (a * b)(x) = a(b(x))
  Rigid3 operator*(const Rigid3& other) const { return Rigid3(rotation * other.rotation, rotation * other.translation + translation); }

  // x = R^T (x' - t)
  Rigid3 Inverse() const {
    const Mat3 rt = rotation.transpose();
    return Rigid3(rt, -(rt * translation));
  }

  template <typename U>
  Rigid3<U> Cast() const {
    return Rigid3<U>(rotation.template cast<U>(), translation.template cast<U>());
  }

  // The 4x4 homogeneous matrix [R t; 0 1].
  Eigen::Matrix<T, 4, 4> Matrix() const {
    Eigen::Matrix<T, 4, 4> m = Eigen::Matrix<T, 4, 4>::Identity();
    m.template topLeftCorner<3, 3>() = rotation;
    m.template topRightCorner<3, 1>() = translation;
    return m;
  }
};

using Rigid3d = Rigid3<double>;

}  // namespace mmt
