// The super-resolved albedo (ibr::SuperResTexture) on the two-box subject of support/ibr_world.h,
// its sources taken through a box sensor (4 x 4 sub-pixels a pixel, no lens blur) as the solve
// models them. Tolerances per test, with what was measured.

#include <gtest/gtest.h>

#include <cmath>

#include "../support/ibr_world.h"
#include "mmt/core/error.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/ibr/superres.h"

namespace mmt {
namespace {

using testing::AreaImage;
using testing::MakeWorld;
using testing::Novel;
using testing::World;

// Stripes 2.5 cm and 3 cm apart across the faces (1.5 and 1.8 source pixels, 1.67 cm at the
// subject: at or under the sources' Nyquist rate, so no source image resolves them alone), slower
// bands up them. The detail runs across because the turntable moves it across the images by every
// fraction of a pixel; a ring of cameras at one height sees detail up the body at nearly one phase.
Eigen::Vector3f FineAlbedo(const Eigen::Vector3f& x) {
  const float k = 2 * static_cast<float>(M_PI);
  const float a = std::sin(k * (x.x() + x.y()) / 0.025f), b = std::sin(k * (x.x() - x.y()) / 0.03f), c = std::sin(k * x.z() / 0.1f);
  return Eigen::Vector3f(128 + 60 * a + 20 * c, 128 + 50 * b, 128 - 40 * a + 30 * b - 20 * c);
}

// A view twice as sharp as the sources' (320 x 240, focal 300: 0.83 cm a pixel at the subject).
capture::Camera Sharp(const World& w, double azimuth_deg) {
  capture::Camera c = Novel(w, azimuth_deg, 1.3);
  c.width = 320;
  c.height = 240;
  c.fx = c.fy = 300;
  c.cx = 159.5;
  c.cy = 119.5;
  return c;
}

ibr::SuperResOptions BoxSensor() {
  ibr::SuperResOptions o;
  o.psf_sigma_px = 0;  // the sources' box sensor
  o.supersample = 4;
  o.texel_m = 0.006;  // 0.36 of a source pixel
  return o;
}

ibr::RenderOptions BlendOptions() {
  ibr::RenderOptions o;
  o.shadows = false;
  o.psf_sigma_px = 0;
  return o;
}

// From 12 turntable frames of 8 cameras, stripes at 1.5-1.8 source pixels are recovered and shown
// in a view with pixels half the sources' size: against that view's own box-sensor image, the
// super-resolved albedo scores far above the paper's blend of the same sources. Measured: 32.92 and
// 36.01 dB against 18.68 and 19.87 (137 and 32 pixels left to the blend: the boxes' tops and
// bottoms, which no camera of the ring sees).
TEST(SuperRes, RecoversDetailFinerThanASourcePixel) {
  const World w = MakeWorld(12, 8, Eigen::Vector3d::Zero(), 360.0, 4, FineAlbedo);
  const ibr::SuperResTexture tex(w.mesh, w.sources, BoxSensor());
  const ibr::SuperResStats& st = tex.stats();
  EXPECT_GT(st.observed_texels, st.texels / 2);
  EXPECT_LT(st.rms_end, st.rms_start);
  EXPECT_LT(st.rms_end, 3.0);  // grey levels over the pixels used
  const ibr::Renderer blend(w.mesh, w.sources, BlendOptions());
  for (double az : {-70.0, 20.0}) {
    const capture::Camera cam = Sharp(w, az);
    const ibr::PartTransforms pose = testing::Uniform(testing::Turn(0.4, Eigen::Vector3d::Zero()));
    Image8 truth, mask;
    AreaImage(w, cam, pose, 4, &truth, &mask);
    const ibr::RenderedFrame b = blend.Render(cam, pose);
    const ibr::SuperResFrame s = tex.Render(cam, pose, b, BlendOptions());
    const double psnr_blend = eval::MaskedPsnr(b.color, truth, mask), psnr_super = eval::MaskedPsnr(s.color, truth, mask);
    std::printf("azimuth %.0f: super-resolved %.2f dB, blend %.2f dB, %d fallback pixels\n", az, psnr_super, psnr_blend, s.fallback_pixels);
    EXPECT_GT(psnr_super, psnr_blend + 10.0) << az;
    EXPECT_GT(psnr_super, 30.0) << az;
  }
}

// Cameras on a half ring and one frame: the far half of the subject is in no source. Its texels
// are unobserved (their value 0, never NaN), and a view from behind takes the paper's blend for
// every pixel that reaches one, exactly, and marks it; pixels that see only observed texels are
// the texture's.
TEST(SuperRes, ASurfaceNoViewSeesIsLeftToTheBlendAndMarked) {
  const World w = MakeWorld(1, 5, Eigen::Vector3d::Zero(), 150.0, 4, FineAlbedo);
  const ibr::SuperResTexture tex(w.mesh, w.sources, BoxSensor());
  const ibr::SuperResStats& st = tex.stats();
  EXPECT_GT(st.observed_texels, st.texels / 5);
  EXPECT_LT(st.observed_texels, st.texels * 3 / 4);
  for (int t = 0; t < tex.num_texels(); ++t) {
    const Eigen::Vector3f c = tex.texel(t);
    ASSERT_TRUE(c.allFinite()) << t;
    if (!tex.observed(t)) ASSERT_EQ(c, Eigen::Vector3f::Zero()) << t;
  }
  const ibr::Renderer blend(w.mesh, w.sources, BlendOptions());
  const capture::Camera back = Sharp(w, -30.0 + 180.0);  // the ring spans -90 to 30 degrees
  const ibr::PartTransforms pose = testing::Uniform(Rigid3d());
  const ibr::RenderedFrame b = blend.Render(back, pose);
  const ibr::SuperResFrame s = tex.Render(back, pose, b, BlendOptions());
  int body = 0, fell = 0;
  for (size_t q = 0; q < s.fallback.data.size(); ++q) {
    body += b.body.data[q] != 0;
    if (!s.fallback.data[q]) continue;
    ++fell;
    for (int c = 0; c < 3; ++c) ASSERT_EQ(s.color.data[3 * q + c], b.color.data[3 * q + c]) << q;
  }
  EXPECT_EQ(fell, s.fallback_pixels);
  EXPECT_GT(fell, body * 3 / 4) << "the back is unseen";  // measured 2988 of 3110 (15546 of 39756 texels observed)
}

TEST(SuperRes, OptionsOutOfRangeAreNamed) {
  const World w = MakeWorld(1, 2);
  ibr::SuperResOptions o;
  o.texel_m = 0;
  EXPECT_THROW(ibr::SuperResTexture(w.mesh, w.sources, o), Error);
  o = {};
  o.supersample = 0;
  try {
    ibr::SuperResTexture(w.mesh, w.sources, o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("supersample"), std::string::npos);
  }
}

}  // namespace
}  // namespace mmt
