// Novel views of one frame (pipeline/novel_view.h) against exact images: a textured box (convex,
// so its visual hull from two rings of cameras is the box within a voxel or two) seen by 16
// cameras at 320 x 240 (the box about 120 pixels tall); its true image from any camera is the albedo at the surface point each
// pixel centre sees. Tolerances per test, from the figures measured (in the comments).

#include <gtest/gtest.h>

#include <cmath>

#include "../support/box_mesh.h"
#include "mmt/capture/camera.h"
#include "mmt/core/error.h"
#include "mmt/pipeline/novel_view.h"
#include "mmt/raster/rasterizer.h"

namespace mmt {
namespace {

// Smooth colour bands of about 10 cm: a hull a voxel off the surface moves them by little.
Eigen::Vector3f Albedo(const Eigen::Vector3f& x) {
  return Eigen::Vector3f(128 + 80 * std::sin(20.0f * x.x() + 3.0f * x.z()), 128 + 70 * std::sin(17.0f * x.y() + 1.0f),
                         128 + 60 * std::cos(15.0f * x.z() - 2.0f * x.x()));
}

struct World {
  raster::TriangleMesh box;
  capture::Rig rig;
  capture::FrameImages frame;
  hull::HullVolume volume;
};

// The true image and silhouette of the box from `cam`.
void TrueImage(const raster::TriangleMesh& box, const capture::Camera& cam, Image8* color, Image8* mask) {
  raster::Rasterizer r;
  r.Reset(cam.width, cam.height);
  r.Draw(cam, box.vertices, box.faces);
  *color = Image8(cam.width, cam.height, 3, 40);  // a dark studio behind it
  *mask = Image8(cam.width, cam.height, 1);
  for (int p = 0; p < cam.width * cam.height; ++p) {
    const int f = r.Face(p, 0);
    if (f < 0) continue;
    const Eigen::Vector3f a = r.Barycentric(f, p % cam.width, p / cam.width);
    const Eigen::Vector3i& t = box.faces[f];
    const Eigen::Vector3f c = Albedo(a[0] * box.vertices[t[0]] + a[1] * box.vertices[t[1]] + a[2] * box.vertices[t[2]]);
    for (int ch = 0; ch < 3; ++ch) color->data[3 * p + ch] = static_cast<uint8_t>(std::lround(std::clamp(c[ch], 0.0f, 255.0f)));
    mask->data[p] = 255;
  }
}

capture::Camera RingCamera(const std::string& name, double azimuth_deg, double height) {
  capture::Camera c;
  c.name = name;
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 600;
  c.cx = 159.5;
  c.cy = 119.5;
  const double az = azimuth_deg * M_PI / 180.0;
  c.cam_from_world = capture::LookAt(Eigen::Vector3d(2.5 * std::cos(az), 2.5 * std::sin(az), height), Eigen::Vector3d(0, 0, 1.0));
  return c;
}

// A 40 x 30 x 50 cm box standing around (0, 0, 1), turned 20 degrees so no face is square to a
// camera; two rings of 8 cameras, 0.4 m and 1.6 m high, the upper ring between the lower's.
World MakeWorld() {
  World w;
  testing::AddBox(Eigen::Vector3f(-0.2f, -0.15f, 0.75f), Eigen::Vector3f(0.2f, 0.15f, 1.25f), 10, &w.box);
  const Eigen::Matrix3f R = Eigen::AngleAxisf(20.0f * static_cast<float>(M_PI) / 180.0f, Eigen::Vector3f::UnitZ()).toRotationMatrix();
  for (auto& v : w.box.vertices) v = R * v;
  for (int k = 0; k < 16; ++k) {
    const bool upper = k % 2;
    w.rig.cameras.push_back(RingCamera("cam" + std::to_string(k), -90.0 + 22.5 * k, upper ? 1.6 : 0.4));
  }
  for (const auto& cam : w.rig.cameras) {
    Image8 color, mask;
    TrueImage(w.box, cam, &color, &mask);
    w.frame.color.push_back(color);
    w.frame.mask.push_back(mask);
  }
  w.volume.min = Eigen::Vector3d(-0.4, -0.4, 0.6);
  w.volume.max = Eigen::Vector3d(0.4, 0.4, 1.4);
  return w;
}

pipeline::NovelViewOptions Options() {
  pipeline::NovelViewOptions o;
  o.voxel_m = 0.005;
  return o;
}

std::vector<int> AllBut(int k, int n) {
  std::vector<int> s;
  for (int i = 0; i < n; ++i)
    if (i != k) s.push_back(i);
  return s;
}

// A camera left out, rendered from the other 15: the hull is the box but for the wedges two rings
// of cameras leave about its top and bottom edges (camera 5 sees them: the render 12 % larger than
// its silhouette), so the colours land a little off. Measured (cameras 0, 5): paper 27.68 and
// 27.82 dB (SSIM 0.842, 0.858), textured 26.80 and 25.98 dB, coverage 0.9997 both.
TEST(NovelView, LeftOutCameraMatchesItsImage) {
  const World w = MakeWorld();
  for (int k : {0, 5}) {
    const pipeline::NovelView v = pipeline::RenderNovelView(w.rig, w.frame, AllBut(k, 16), w.rig.cameras[k], w.volume, Options());
    const pipeline::NovelScore s = pipeline::ScoreNovelView(v, w.frame.color[k], w.frame.mask[k]);
    EXPECT_GT(s.silhouette_pixels, 3000);
    EXPECT_GT(s.coverage, 0.99) << "camera " << k;
    EXPECT_GT(s.psnr_db, 26.0) << "camera " << k;
    EXPECT_GT(s.ssim, 0.8) << "camera " << k;
    EXPECT_GT(s.psnr_mesh_db, 24.5) << "camera " << k;
    EXPECT_GT(s.psnr_db, s.psnr_mesh_db) << "camera " << k << ": the blend of the nearest views beats one view a face";
    EXPECT_LT(v.blended.body_pixels, 1.2 * s.silhouette_pixels) << "camera " << k;
  }
}

// A source camera sees its own image: every pixel's most frontal source is itself (weight
// 1 / (1 - cos 0)), sampled at its own pixel centres, so the colours are exact where the hull's
// mesh covers the silhouette (measured 148 dB: rounding only); the mesh, blurred and remeshed,
// misses a few boundary pixels (coverage 0.9979), which bring the whole to 41.4 dB.
// That holds for the paper's blend as published; the renderer's two edge options beyond it (the
// silhouette through the sensor, sources clear of their own silhouette's edge) change the edge's
// pixels only: the same view with them is 34.5 dB where covered (measured; bound 33).
TEST(NovelView, ASourceCameraReproducesItsOwnImage) {
  const World w = MakeWorld();
  const int k = 3;
  pipeline::NovelViewOptions paper = Options();
  paper.render.antialias_edges = false;
  paper.render.avoid_source_edges = false;
  const pipeline::NovelView v = pipeline::RenderNovelView(w.rig, w.frame, AllBut(-1, 16), w.rig.cameras[k], w.volume, paper);
  const pipeline::NovelScore s = pipeline::ScoreNovelView(v, w.frame.color[k], w.frame.mask[k]);
  EXPECT_GT(s.psnr_covered_db, 60.0);
  EXPECT_GT(s.psnr_db, 38.0);
  EXPECT_GT(s.coverage, 0.995);
  const pipeline::NovelView d = pipeline::RenderNovelView(w.rig, w.frame, AllBut(-1, 16), w.rig.cameras[k], w.volume, Options());
  const pipeline::NovelScore sd = pipeline::ScoreNovelView(d, w.frame.color[k], w.frame.mask[k]);
  EXPECT_GT(sd.psnr_covered_db, 33.0);
  EXPECT_NEAR(sd.coverage, s.coverage, 1e-12);
}

// Hard cases: too few sources and indices outside the rig are refused by name; a target whose
// silhouette is empty scores nothing; a source with an empty silhouette is left out of the
// carving with a note instead of carving everything away.
TEST(NovelView, HardCases) {
  World w = MakeWorld();
  EXPECT_THROW(pipeline::RenderNovelView(w.rig, w.frame, {1}, w.rig.cameras[0], w.volume, Options()), Error);
  try {
    pipeline::RenderNovelView(w.rig, w.frame, {1, 2, 40}, w.rig.cameras[0], w.volume, Options());
    ADD_FAILURE() << "camera 40 of 16 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("40"), std::string::npos) << e.what();
  }
  pipeline::NovelViewOptions bad = Options();
  bad.target_edge_voxels = 100;
  EXPECT_THROW(pipeline::RenderNovelView(w.rig, w.frame, AllBut(0, 16), w.rig.cameras[0], w.volume, bad), Error);

  std::fill(w.frame.mask[7].data.begin(), w.frame.mask[7].data.end(), 0);
  const pipeline::NovelView v = pipeline::RenderNovelView(w.rig, w.frame, AllBut(0, 16), w.rig.cameras[0], w.volume, Options());
  ASSERT_FALSE(v.notes.empty());
  EXPECT_NE(v.notes.front().find("empty"), std::string::npos) << v.notes.front();
  const pipeline::NovelScore s = pipeline::ScoreNovelView(v, w.frame.color[0], w.frame.mask[0]);
  EXPECT_GT(s.psnr_db, 26.0);  // 14 silhouettes still carve the box (measured 27.68 dB, as with 15)
  const pipeline::NovelScore none = pipeline::ScoreNovelView(v, w.frame.color[0], w.frame.mask[7]);
  EXPECT_EQ(none.silhouette_pixels, 0);
  EXPECT_EQ(none.psnr_db, 0.0);
}

}  // namespace
}  // namespace mmt
