#include "mmt/capture/camera.h"

#include <Eigen/LU>
#include <cmath>

#include "mmt/core/error.h"

namespace mmt::capture {

Eigen::Matrix3d Camera::K() const {
  Eigen::Matrix3d k;
  k << fx, skew, cx, 0, fy, cy, 0, 0, 1;
  return k;
}

bool Camera::HasDistortion() const {
  for (double c : distortion) {
    if (c != 0.0) return true;
  }
  return false;
}

Eigen::Vector2d Camera::Distort(const Eigen::Vector2d& xn) const {
  if (!HasDistortion()) return xn;
  return DistortNormalized<double>(distortion, xn.x(), xn.y());
}

Eigen::Vector2d Camera::Undistort(const Eigen::Vector2d& xd) const {
  if (!HasDistortion()) return xd;
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d r = Distort(x) - xd;
    if (r.squaredNorm() < 1e-28) break;
    // Jacobian by central differences: the step only needs a good direction.
    constexpr double h = 1e-7;
    Eigen::Matrix2d j;
    for (int k = 0; k < 2; ++k) {
      Eigen::Vector2d e = Eigen::Vector2d::Zero();
      e[k] = h;
      j.col(k) = (Distort(x + e) - Distort(x - e)) / (2 * h);
    }
    x -= j.partialPivLu().solve(r);
  }
  return x;
}

bool Camera::Project(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* pixel, double* depth) const {
  const Eigen::Vector3d p = cam_from_world * point_in_world;
  if (depth) *depth = p.z();
  if (!(p.z() > 0)) return false;
  const Eigen::Vector2d xd = Distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
  *pixel = PixelOf(xd);
  return true;
}

bool Camera::ProjectWithJacobian(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 3>* jacobian) const {
  const Eigen::Vector3d p = cam_from_world * point_in_world;
  if (p.z() < 1e-3) return false;
  const double iz = 1.0 / p.z(), x = p.x() * iz, y = p.y() * iz;
  // d(x, y)/d(p): the perspective division.
  Eigen::Matrix<double, 2, 3> dn;
  dn << iz, 0, -x * iz, 0, iz, -y * iz;
  // d(xd, yd)/d(x, y) of D (camera.h): with r2 = x^2 + y^2 and c = num(r2) / den(r2),
  //   dxd/dx = c + 2 x^2 c' + 2 p1 y + 6 p2 x    dxd/dy = 2 x y c' + 2 p1 x + 2 p2 y
  //   dyd/dx = 2 x y c' + 2 p1 x + 2 p2 y        dyd/dy = c + 2 y^2 c' + 6 p1 y + 2 p2 x
  Eigen::Matrix2d dd = Eigen::Matrix2d::Identity();
  Eigen::Vector2d xd(x, y);
  if (HasDistortion()) {
    const Distortion& k = distortion;
    const double r2 = x * x + y * y;
    const double num = 1 + r2 * (k[0] + r2 * (k[1] + r2 * k[4])), den = 1 + r2 * (k[5] + r2 * (k[6] + r2 * k[7]));
    const double dnum = k[0] + r2 * (2 * k[1] + 3 * r2 * k[4]), dden = k[5] + r2 * (2 * k[6] + 3 * r2 * k[7]);
    const double c = num / den, dc = (dnum * den - num * dden) / (den * den);
    const double p1 = k[2], p2 = k[3];
    xd = DistortNormalized<double>(k, x, y);
    const double cross = 2 * x * y * dc + 2 * p1 * x + 2 * p2 * y;
    dd << c + 2 * x * x * dc + 2 * p1 * y + 6 * p2 * x, cross, cross, c + 2 * y * y * dc + 6 * p1 * y + 2 * p2 * x;
  }
  *pixel = PixelOf(xd);
  Eigen::Matrix2d a;  // d(u, v)/d(xd, yd)
  a << fx, skew, 0, fy;
  *jacobian = a * dd * dn * cam_from_world.rotation;
  return true;
}

Eigen::Vector3d Camera::Unproject(const Eigen::Vector2d& pixel, double depth) const {
  const Eigen::Vector2d xn = Undistort(DistortedOf(pixel));
  const Eigen::Vector3d p_cam(xn.x() * depth, xn.y() * depth, depth);
  return cam_from_world.Inverse() * p_cam;
}

Ray Camera::RayThrough(const Eigen::Vector2d& pixel) const {
  const Eigen::Vector2d xn = Undistort(DistortedOf(pixel));
  const Eigen::Vector3d d_cam = Eigen::Vector3d(xn.x(), xn.y(), 1.0).normalized();
  return {CenterInWorld(), cam_from_world.rotation.transpose() * d_cam};
}

void Camera::Check() const {
  auto fail = [&](const std::string& field, const std::string& what) { throw Error("camera '" + name + "': " + field + ": " + what); };
  if (width <= 0 || height <= 0) fail("image size", "must be positive");
  if (!(fx > 0) || !(fy > 0) || !std::isfinite(fx) || !std::isfinite(fy)) fail("K", "focal lengths must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy)) fail("K", "principal point not finite");
  if (!std::isfinite(skew)) fail("K", "skew not finite");
  for (double c : distortion) {
    if (!std::isfinite(c)) fail("distortion", "not finite");
  }
  const Eigen::Matrix3d& r = cam_from_world.rotation;
  if (!r.allFinite() || !cam_from_world.translation.allFinite()) fail("R/t", "not finite");
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() > 1e-5 || r.determinant() < 0) {
    fail("R", "not a rotation (orthonormal to 1e-5, determinant +1)");
  }
}

Rigid3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - center).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-9) x = z.unitOrthogonal();  // looking straight along `up`
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return Rigid3d(r, -(r * center));
}

}  // namespace mmt::capture
