#pragma once
// A small textured two-part subject (a torso box and an arm box, albedo a function of the rest-pose
// point) on a turntable seen by a ring of cameras, for the image-based renderers' tests: its true
// image in any pose from any camera is the albedo at the surface point each pixel centre sees.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "box_mesh.h"
#include "mmt/capture/camera.h"
#include "mmt/ibr/render.h"
#include "mmt/raster/rasterizer.h"

namespace mmt::testing {

// Stripes and a checker at a few centimetres: detail a blur would lose.
inline Eigen::Vector3f Albedo(const Eigen::Vector3f& x) {
  const float s = std::sin(60.0f * x.x()) * std::sin(45.0f * x.y() + 1.0f) * std::cos(50.0f * x.z());
  return Eigen::Vector3f(128 + 90 * s, 128 + 60 * std::sin(35.0f * x.z()), 128 - 80 * s);
}

// A box of one part: its vertices and faces labelled `part`.
inline void AddPartBox(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi, int n, uint8_t part, raster::TriangleMesh* m,
                       std::vector<uint8_t>* vpart, std::vector<uint8_t>* fpart) {
  const size_t faces = m->faces.size();
  vpart->insert(vpart->end(), AddBox(lo, hi, n, m), part);
  fpart->insert(fpart->end(), m->faces.size() - faces, part);
}

struct World {
  std::function<Eigen::Vector3f(const Eigen::Vector3f&)> albedo = Albedo;  // of the rest point less `offset`
  raster::SkinnedMesh mesh;
  ibr::SourceSet sources;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

inline ibr::PartTransforms Uniform(const Rigid3d& t) {
  ibr::PartTransforms p;
  p.fill(t);
  return p;
}

inline Rigid3d Turn(double angle, const Eigen::Vector3d& offset) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return Rigid3d(R, offset - R * offset);  // about the vertical through `offset`
}

// The true image: the albedo of the rest point each pixel centre sees (background 0); mask 255.
inline void TrueImage(const World& w, const capture::Camera& cam, const ibr::PartTransforms& pose, Image8* color, Image8* mask) {
  const std::vector<Eigen::Vector3f> v = w.mesh.Posed(pose);
  raster::Rasterizer r;
  r.Reset(cam.width, cam.height);
  r.Draw(cam, v, w.mesh.rest.faces);
  *color = Image8(cam.width, cam.height, 3);
  *mask = Image8(cam.width, cam.height, 1);
  for (int p = 0; p < cam.width * cam.height; ++p) {
    const int f = r.Face(p, 0);
    if (f < 0) continue;
    const Eigen::Vector3f a = r.Barycentric(f, p % cam.width, p / cam.width);
    const Eigen::Vector3i& t = w.mesh.rest.faces[f];
    const Eigen::Vector3f rest = a[0] * w.mesh.rest.vertices[t[0]] + a[1] * w.mesh.rest.vertices[t[1]] + a[2] * w.mesh.rest.vertices[t[2]];
    const Eigen::Vector3f c = w.albedo(rest - w.offset.cast<float>());
    for (int ch = 0; ch < 3; ++ch) color->data[3 * p + ch] = static_cast<uint8_t>(std::lround(std::clamp(c[ch], 0.0f, 255.0f)));
    mask->data[p] = 255;
  }
}

// The image a camera integrating over each pixel's area would take (a box sensor, no lens blur):
// TrueImage on F x F sub-pixels over the renderer's default background, averaged; the mask is
// the pixel centres' (TrueImage's).
inline void AreaImage(const World& w, const capture::Camera& cam, const ibr::PartTransforms& pose, int F, Image8* color, Image8* mask) {
  capture::Camera fine = cam;
  fine.width *= F;
  fine.height *= F;
  fine.fx *= F;
  fine.fy *= F;
  fine.cx = (cam.cx + 0.5) * F - 0.5;
  fine.cy = (cam.cy + 0.5) * F - 0.5;
  Image8 fc, fm, unused;
  TrueImage(w, fine, pose, &fc, &fm);
  TrueImage(w, cam, pose, &unused, mask);
  const Eigen::Vector3d bg = 255.0 * ibr::RenderOptions{}.background;
  *color = Image8(cam.width, cam.height, 3);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x)
      for (int c = 0; c < 3; ++c) {
        double sum = 0;
        for (int v = 0; v < F; ++v)
          for (int u = 0; u < F; ++u) {
            const int q = (y * F + v) * fine.width + x * F + u;
            sum += fm.data[q] ? fc.data[3 * q + c] : bg[c];
          }
        color->data[3 * (y * cam.width + x) + c] = static_cast<uint8_t>(std::lround(sum / (F * F)));
      }
}

// Torso 30 x 20 x 60 cm and an arm 8 x 8 x 40 cm beside it, 160 x 120 cameras on a 2.5 m ring,
// `frames` turntable frames over a full turn. `cameras_from`: the azimuths the ring covers.
// `area` > 0: the sources are AreaImage's at that many sub-pixels a side, else point samples;
// `albedo` paints the subject.
inline World MakeWorld(int frames, int cameras, const Eigen::Vector3d& offset = Eigen::Vector3d::Zero(), double ring_deg = 360.0, int area = 0,
                       const std::function<Eigen::Vector3f(const Eigen::Vector3f&)>& albedo = Albedo) {
  World w;
  w.albedo = albedo;
  w.offset = offset;
  std::vector<uint8_t> vpart;
  const Eigen::Vector3f o = offset.cast<float>();
  AddPartBox(o + Eigen::Vector3f(-0.15f, -0.1f, 0.7f), o + Eigen::Vector3f(0.15f, 0.1f, 1.3f), 8, 0, &w.mesh.rest, &vpart, &w.mesh.face_part);
  AddPartBox(o + Eigen::Vector3f(0.19f, -0.04f, 0.8f), o + Eigen::Vector3f(0.27f, 0.04f, 1.2f), 6, 2, &w.mesh.rest, &vpart, &w.mesh.face_part);
  for (uint8_t p : vpart) {
    w.mesh.skin.push_back({{p, p}, {1.0f, 0.0f}});
  }
  for (int k = 0; k < cameras; ++k) {
    capture::Camera c;
    c.name = "cam" + std::to_string(k);
    c.width = 160;
    c.height = 120;
    c.fx = c.fy = 150;
    c.cx = 79.5;
    c.cy = 59.5;
    const double az = (-90.0 + ring_deg * k / cameras) * M_PI / 180.0;
    c.cam_from_world = capture::LookAt(offset + Eigen::Vector3d(2.5 * std::cos(az), 2.5 * std::sin(az), 1.2), offset + Eigen::Vector3d(0, 0, 1.0));
    w.sources.rig.cameras.push_back(c);
  }
  for (int j = 0; j < frames; ++j) {
    w.sources.frames.push_back(Uniform(Turn(2 * M_PI * j / frames, offset)));
    std::vector<Image8> views;
    for (int k = 0; k < cameras; ++k) {
      Image8 color, mask;
      if (area > 0) {
        AreaImage(w, w.sources.rig.cameras[k], w.sources.frames[j], area, &color, &mask);
      } else {
        TrueImage(w, w.sources.rig.cameras[k], w.sources.frames[j], &color, &mask);
      }
      views.push_back(color);
    }
    w.sources.images.push_back(views);
  }
  return w;
}

inline capture::Camera Novel(const World& w, double azimuth_deg, double height) {
  capture::Camera c = w.sources.rig.cameras[0];
  const double az = azimuth_deg * M_PI / 180.0;
  c.name = "virtual";
  c.cam_from_world =
      capture::LookAt(w.offset + Eigen::Vector3d(2.4 * std::cos(az), 2.4 * std::sin(az), height), w.offset + Eigen::Vector3d(0, 0, 1.0));
  return c;
}

}  // namespace mmt::testing
