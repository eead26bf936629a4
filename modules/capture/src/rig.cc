#include "mmt/capture/rig.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>

#include <cmath>
#include <cstdio>
#include <set>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"

namespace mmt::capture {

std::optional<Eigen::Matrix3d> AcceptRotation(const Eigen::Matrix3d& r, double* deviation) {
  const double dev = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (deviation) *deviation = dev;
  if (!(dev <= kRotationTolerance) || r.determinant() < 0) return std::nullopt;
  return dev > 1e-12 ? ProjectToRotation(r) : r;
}

void Rig::Check() const {
  if (cameras.empty()) throw Error("rig: no cameras");
  std::set<std::string> names;
  for (size_t k = 0; k < cameras.size(); ++k) {
    try {
      cameras[k].Check();
    } catch (const Error& e) {
      throw Error("rig: cameras[" + std::to_string(k) + "]: " + e.what());
    }
    if (!names.insert(cameras[k].name).second) {
      throw Error("rig: cameras[" + std::to_string(k) + "].name: '" + cameras[k].name + "' used twice");
    }
  }
}

bool WhereAxesMeet(const std::vector<Camera>& cameras, Eigen::Vector3d* point) {
  // Sum over cameras of the projectors orthogonal to each axis d: (I - d d^T) (x - c) = 0.
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Camera& c : cameras) {
    const Eigen::Vector3d d = c.cam_from_world.rotation.row(2).transpose();
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
    A += P;
    b += P * c.CenterInWorld();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(A);
  if (cameras.size() < 2 || eig.eigenvalues().minCoeff() < 1e-6 * std::max(1.0, eig.eigenvalues().maxCoeff())) return false;
  *point = A.ldlt().solve(b);
  return point->allFinite();
}

void RigGeneratorOptions::Check() const {
  auto fail = [](const std::string& f, const std::string& w) { throw Error("rig generator: " + f + ": " + w); };
  if (num_cameras < 1) fail("num_cameras", "must be at least 1");
  if (!(radius_m > 0) || !std::isfinite(radius_m)) fail("radius_m", "must be positive");
  if (!std::isfinite(height_m)) fail("height_m", "not finite");
  if (!look_at.allFinite() || !center.allFinite()) fail("look_at/center", "not finite");
  if (!(focal_px > 0) || !std::isfinite(focal_px)) fail("focal_px", "must be positive");
  if (width < 1 || height < 1) fail("width/height", "must be positive");
}

Rig GenerateRig(const RigGeneratorOptions& o) {
  o.Check();
  Rig rig;
  for (int k = 0; k < o.num_cameras; ++k) {
    const double az = (o.first_azimuth_deg + 360.0 * k / o.num_cameras) * M_PI / 180.0;
    const Eigen::Vector3d c(o.center.x() + o.radius_m * std::cos(az), o.center.y() + o.radius_m * std::sin(az), o.height_m);
    Camera cam;
    char name[16];
    std::snprintf(name, sizeof(name), "cam%02d", k);
    cam.name = name;
    cam.width = o.width;
    cam.height = o.height;
    cam.fx = cam.fy = o.focal_px;
    cam.cx = 0.5 * (o.width - 1);
    cam.cy = 0.5 * (o.height - 1);
    cam.cam_from_world = LookAt(c, o.look_at);
    rig.cameras.push_back(cam);
  }
  return rig;
}

}  // namespace mmt::capture
