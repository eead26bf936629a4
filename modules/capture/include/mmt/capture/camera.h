#pragma once
// Pinhole camera with OpenCV's lens distortion model, posed by cam_from_world.
//
// Camera frame: OpenCV's (x right, y down, z forward). Pixel coordinates: OpenCV's, the centre of
// the top-left pixel is (0, 0). Projection of a point X in the world:
//   [x y z] = R X + t,  (xn, yn) = (x / z, y / z),  (xd, yd) = D(xn, yn),
//   u = fx xd + s yd + cx,  v = fy yd + cy          (s: skew, K(0,1); 0 for most lenses)
// with D the radial-tangential-rational model of cv::projectPoints:
//   r2 = xn^2 + yn^2,  c = (1 + k1 r2 + k2 r2^2 + k3 r2^3) / (1 + k4 r2 + k5 r2^2 + k6 r2^3)
//   xd = xn c + 2 p1 xn yn + p2 (r2 + 2 xn^2),  yd = yn c + p1 (r2 + 2 yn^2) + 2 p2 xn yn

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>

#include "mmt/core/rigid.h"

namespace mmt::capture {

// OpenCV's coefficient order: k1 k2 p1 p2 k3 k4 k5 k6.
using Distortion = std::array<double, 8>;

struct Ray {
  Eigen::Vector3d origin;  // camera centre in the world
  Eigen::Vector3d direction;  // unit vector in the world
};

struct Camera {
  std::string name;
  int width = 640;
  int height = 480;
  double fx = 500, fy = 500, cx = 319.5, cy = 239.5;
  double skew = 0;  // K(0,1): pixels of u per unit of yd (real calibrations carry a small one)
  Distortion distortion{};
  Rigid3d cam_from_world;

  Eigen::Matrix3d K() const;
  Eigen::Vector3d CenterInWorld() const { return -(cam_from_world.rotation.transpose() * cam_from_world.translation); }
  bool HasDistortion() const;

  // Pixel of distorted normalised coordinates (the affine part of K), and back.
  Eigen::Vector2d PixelOf(const Eigen::Vector2d& xd) const { return {fx * xd.x() + skew * xd.y() + cx, fy * xd.y() + cy}; }
  Eigen::Vector2d DistortedOf(const Eigen::Vector2d& pixel) const {
    const double yd = (pixel.y() - cy) / fy;
    return {(pixel.x() - cx - skew * yd) / fx, yd};
  }
  // Applies D to normalised image coordinates.
  Eigen::Vector2d Distort(const Eigen::Vector2d& xn) const;
  // Inverts D by Newton's method (converges to ~1e-12 inside the image for real lenses).
  Eigen::Vector2d Undistort(const Eigen::Vector2d& xd) const;

  // Pixel of a world point; false when the point is not in front of the camera (z <= 0).
  // `depth` receives z, the distance along the optical axis.
  bool Project(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* pixel, double* depth = nullptr) const;
  // Project and the 2x3 Jacobian of the pixel with respect to the world point (analytic, through
  // the distortion and the skew); false when the point is within 1 mm of the camera plane or behind.
  bool ProjectWithJacobian(const Eigen::Vector3d& point_in_world, Eigen::Vector2d* pixel, Eigen::Matrix<double, 2, 3>* jacobian) const;
  // The world point at depth z (along the optical axis) seen at `pixel`.
  Eigen::Vector3d Unproject(const Eigen::Vector2d& pixel, double depth) const;
  // The viewing ray through a pixel.
  Ray RayThrough(const Eigen::Vector2d& pixel) const;
  // Whether a pixel lies inside the image (pixel centres at integer coordinates).
  bool InImage(const Eigen::Vector2d& pixel) const {
    return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < width - 0.5 && pixel.y() < height - 0.5;
  }

  // Throws mmt::Error naming the field that is not valid.
  void Check() const;
};

// D applied to normalised coordinates (x, y), templated on the scalar.
template <typename T>
Eigen::Matrix<T, 2, 1> DistortNormalized(const Distortion& d, const T& x, const T& y) {
  const T r2 = x * x + y * y;
  const T num = T(1) + r2 * (T(d[0]) + r2 * (T(d[1]) + r2 * T(d[4])));
  const T den = T(1) + r2 * (T(d[5]) + r2 * (T(d[6]) + r2 * T(d[7])));
  const T c = num / den;
  const T xd = x * c + T(2 * d[2]) * x * y + T(d[3]) * (r2 + T(2) * x * x);
  const T yd = y * c + T(d[2]) * (r2 + T(2) * y * y) + T(2 * d[3]) * x * y;
  return {xd, yd};
}

// Projection templated on the scalar, for Ceres cost functions (no test for z > 0).
template <typename T>
Eigen::Matrix<T, 2, 1> ProjectToPixel(const Camera& cam, const Eigen::Matrix<T, 3, 1>& point_in_world) {
  const Eigen::Matrix<T, 3, 1> p = cam.cam_from_world.rotation.cast<T>() * point_in_world + cam.cam_from_world.translation.cast<T>();
  const T x = p.x() / p.z(), y = p.y() / p.z();
  // Without distortion the model is the identity (exactly: every term it adds is zero).
  if (!cam.HasDistortion()) return {T(cam.fx) * x + T(cam.skew) * y + T(cam.cx), T(cam.fy) * y + T(cam.cy)};
  const Eigen::Matrix<T, 2, 1> xd = DistortNormalized<T>(cam.distortion, x, y);
  return {T(cam.fx) * xd.x() + T(cam.skew) * xd.y() + T(cam.cx), T(cam.fy) * xd.y() + T(cam.cy)};
}

// cam_from_world of a camera at `center` looking at `target`, with `up` pointing up in the image.
Rigid3d LookAt(const Eigen::Vector3d& center, const Eigen::Vector3d& target, const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace mmt::capture
