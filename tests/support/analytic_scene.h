#pragma once
// Ground truth for the hull, CSP and alignment tests: bodies made of balls and upright capped
// cylinders, rendered by exact ray intersection at pixel centres (lens distortion through the
// camera's own ray), with a colour pattern fixed to the body. Independent of the rasteriser.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "mmt/capture/camera.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/rigid.h"

namespace mmt::testing {

struct Ball {
  Eigen::Vector3d centre;
  double radius;
};

// Axis along z from z0 to z1 through (x, y).
struct Cylinder {
  Eigen::Vector2d axis;
  double radius, z0, z1;
};

struct AnalyticBody {
  std::vector<Ball> balls;  // body coordinates
  std::vector<Cylinder> cylinders;  // body coordinates
  Rigid3d world_from_body;
  bool textured = true;  // false: one flat colour (a textureless body)
  Eigen::Vector3d flat = Eigen::Vector3d(200, 100, 50);

  // Colour of a body point: smooth stripes of about 6 cm, so neighbouring CSPs differ.
  Eigen::Vector3d ColorAt(const Eigen::Vector3d& b) const {
    if (!textured) return flat;
    const double r = 128 + 90 * std::sin(40 * b.x() + 9 * b.z());
    const double g = 128 + 90 * std::sin(35 * b.y() - 13 * b.z());
    const double bl = 128 + 90 * std::sin(30 * (b.x() + b.y()) + 21 * b.z());
    return {r, g, bl};
  }

  // Distance from a world point outside the body to its surface (exact for points outside all
  // members; negative inside).
  double Distance(const Eigen::Vector3d& world) const {
    const Eigen::Vector3d b = world_from_body.Inverse() * world;
    double d = std::numeric_limits<double>::infinity();
    for (const Ball& s : balls) d = std::min(d, (b - s.centre).norm() - s.radius);
    for (const Cylinder& c : cylinders) {
      const double radial = (b.head<2>() - c.axis).norm() - c.radius;
      const double axial = std::max(c.z0 - b.z(), b.z() - c.z1);
      const double outside = Eigen::Vector2d(std::max(radial, 0.0), std::max(axial, 0.0)).norm();
      d = std::min(d, outside + std::min(std::max(radial, axial), 0.0));
    }
    return d;
  }

  // Whether a world point lies inside the body by more than `margin` (truth voxels).
  bool Inside(const Eigen::Vector3d& world, double margin = 0.0) const {
    const Eigen::Vector3d b = world_from_body.Inverse() * world;
    for (const Ball& s : balls) {
      if ((b - s.centre).norm() < s.radius - margin) return true;
    }
    for (const Cylinder& c : cylinders) {
      const double rho = (b.head<2>() - c.axis).norm();
      if (rho < c.radius - margin && b.z() > c.z0 + margin && b.z() < c.z1 - margin) return true;
    }
    return false;
  }

  // Nearest hit along a world ray; false when it misses. `point` receives the body point.
  bool Hit(const Eigen::Vector3d& origin_w, const Eigen::Vector3d& dir_w, double* t_hit, Eigen::Vector3d* body_point) const {
    const Rigid3d inv = world_from_body.Inverse();
    const Eigen::Vector3d o = inv * origin_w, d = inv.rotation * dir_w;
    double best = std::numeric_limits<double>::infinity();
    for (const Ball& s : balls) {
      const Eigen::Vector3d oc = o - s.centre;
      const double b = oc.dot(d), c = oc.squaredNorm() - s.radius * s.radius, disc = b * b - c;
      if (disc < 0) continue;
      const double t = -b - std::sqrt(disc);
      if (t > 0 && t < best) best = t;
    }
    for (const Cylinder& cy : cylinders) {
      // Side.
      const Eigen::Vector2d oc = o.head<2>() - cy.axis, dd = d.head<2>();
      const double a = dd.squaredNorm();
      if (a > 1e-15) {
        const double b = oc.dot(dd), c = oc.squaredNorm() - cy.radius * cy.radius, disc = b * b - a * c;
        if (disc >= 0) {
          const double t = (-b - std::sqrt(disc)) / a;
          const double z = o.z() + t * d.z();
          if (t > 0 && t < best && z >= cy.z0 && z <= cy.z1) best = t;
        }
      }
      // Caps.
      if (std::abs(d.z()) > 1e-15) {
        for (const double zc : {cy.z0, cy.z1}) {
          const double t = (zc - o.z()) / d.z();
          if (t > 0 && t < best && (o.head<2>() + t * dd - cy.axis).norm() <= cy.radius) best = t;
        }
      }
    }
    if (!std::isfinite(best)) return false;
    *t_hit = best;
    *body_point = o + best * d;
    return true;
  }
};

// Silhouette (0 / 255) and colour of one camera: a pixel is in the silhouette when the ray through
// its centre meets the body.
inline void RenderAnalytic(const AnalyticBody& body, const capture::Camera& cam, Image8* mask, Image8* color) {
  *mask = Image8(cam.width, cam.height, 1, 0);
  *color = Image8(cam.width, cam.height, 3, 30);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
      double t;
      Eigen::Vector3d b;
      if (!body.Hit(ray.origin, ray.direction, &t, &b)) continue;
      mask->at(x, y) = 255;
      const Eigen::Vector3d c = body.ColorAt(b);
      for (int ch = 0; ch < 3; ++ch) color->at(x, y, ch) = static_cast<uint8_t>(std::clamp(std::lround(c[ch]), 0L, 255L));
    }
  }
}

inline capture::FrameImages RenderFrame(const AnalyticBody& body, const std::vector<capture::Camera>& cams) {
  capture::FrameImages f;
  f.mask.resize(cams.size());
  f.color.resize(cams.size());
  for (size_t k = 0; k < cams.size(); ++k) RenderAnalytic(body, cams[k], &f.mask[k], &f.color[k]);
  return f;
}

// A small studio: K cameras on a ring (the paper's layout at a lower resolution).
inline std::vector<capture::Camera> RingCameras(int k = 8, int width = 320, int height = 240, double focal = 300) {
  capture::RigGeneratorOptions o;
  o.num_cameras = k;
  o.width = width;
  o.height = height;
  o.focal_px = focal;
  return capture::GenerateRig(o).cameras;
}

// A standing figure of balls and cylinders without symmetry, about 1.6 m tall: torso, head,
// legs, one arm hanging and one held out forward, a bag at the hip.
inline AnalyticBody Figure() {
  AnalyticBody b;
  b.cylinders = {
      {{0.0, 0.0}, 0.16, 0.75, 1.35}, {{-0.08, 0.02}, 0.06, 0.0, 0.78}, {{0.09, -0.01}, 0.065, 0.0, 0.78}, {{0.22, 0.03}, 0.045, 0.85, 1.35}};
  b.balls = {{{0.0, 0.0, 1.48}, 0.11}, {{0.05, 0.17, 1.0}, 0.09}};
  for (int i = 0; i < 6; ++i) b.balls.push_back({{-0.2, -0.06 - 0.08 * i, 1.28}, 0.05});  // the arm held out
  return b;
}

// Rotation by `deg` about the vertical axis through `centre` (x, y).
inline Rigid3d Turn(double deg, const Eigen::Vector2d& centre = Eigen::Vector2d::Zero()) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d c(centre.x(), centre.y(), 0.0);
  return Rigid3d(R, c - R * c);
}

// A capture folder (docs/formats.md) of `body` under the poses given, one frame each, as sequence
// `sequence`: rig.yaml, capture.json, colour and mask PNGs.
inline void WriteAnalyticCapture(const std::filesystem::path& dir, const std::vector<capture::Camera>& cams, AnalyticBody body,
                                 const std::vector<Rigid3d>& poses, const std::string& sequence = "turntable") {
  capture::Rig rig;
  rig.cameras = cams;
  capture::WriteRig(rig, capture::RigPath(dir));
  nlohmann::json info;
  info["cameras"] = cams.size();
  info["sequences"] = nlohmann::json::array({{{"name", sequence}, {"frames", poses.size()}}});
  WriteFileAtomic(dir / "capture.json", info.dump(2));
  for (size_t f = 0; f < poses.size(); ++f) {
    body.world_from_body = poses[f];
    const capture::FrameImages frame = RenderFrame(body, cams);
    for (size_t k = 0; k < cams.size(); ++k) {
      capture::WriteImagePng(frame.color[k], capture::ColorPath(dir, sequence, cams[k].name, static_cast<int>(f)));
      capture::WriteImagePng(frame.mask[k], capture::MaskPath(dir, sequence, cams[k].name, static_cast<int>(f)));
    }
  }
}

}  // namespace mmt::testing
