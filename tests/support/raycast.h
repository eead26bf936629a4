#pragma once
// Independent ground truth for rasterised images: which triangle a pixel centre's ray meets first,
// by brute-force Moller-Trumbore intersection in double precision.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <vector>

#include "mmt/capture/camera.h"

namespace mmt::testing {

struct RayHit {
  int face = -1;
  double t = std::numeric_limits<double>::infinity();  // distance along the unit ray
};

inline bool IntersectTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, double* t) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-18) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) * inv;
  if (u < 0 || u > 1) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) * inv;
  if (v < 0 || u + v > 1) return false;
  *t = e2.dot(q) * inv;
  return *t > 0;
}

// Nearest front-facing hit of the ray through pixel (x, y) of `cam` (no lens distortion).
// `candidates` restricts the faces tried (e.g. those whose projection contains the pixel).
inline RayHit CastPixel(const capture::Camera& cam, const std::vector<Eigen::Vector3f>& v, const std::vector<Eigen::Vector3i>& f, double x, double y,
                        const std::vector<int>& candidates) {
  const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
  RayHit hit;
  for (int i : candidates) {
    const Eigen::Vector3d a = v[f[i][0]].cast<double>(), b = v[f[i][1]].cast<double>(), c = v[f[i][2]].cast<double>();
    if ((b - a).cross(c - a).dot(ray.direction) >= 0) continue;  // back face
    double t;
    if (IntersectTriangle(ray.origin, ray.direction, a, b, c, &t) && t < hit.t) {
      hit.t = t;
      hit.face = i;
    }
  }
  return hit;
}

}  // namespace mmt::testing
