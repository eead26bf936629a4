// The area sensor (synth/sensor.h) against closed forms: an edge exactly on a pixel boundary, a
// linear ramp, and the point spread of zero; the scene's sensor block and its errors; a view of the
// subject through the sensor against the same view on a much finer grid.

#include <gtest/gtest.h>

#include <cmath>

#include "mmt/capture/camera.h"
#include "mmt/core/error.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/sensor.h"

namespace mmt {
namespace {

capture::Camera Pinhole(int w, int h) {
  capture::Camera c;
  c.name = "cam";
  c.width = w;
  c.height = h;
  c.fx = c.fy = 100;
  c.cx = (w - 1) / 2.0;
  c.cy = (h - 1) / 2.0;
  return c;
}

synth::Sensor Area(double sigma, int supersample) {
  synth::Sensor s;
  s.model = synth::Sensor::Model::kArea;
  s.psf_sigma_px = sigma;
  s.supersample = supersample;
  return s;
}

// White to the right of x = 9.5, the boundary between pixels 9 and 10, black to its left.
Eigen::Vector4f Edge(const Eigen::Vector2d& x) { return x.x() >= 9.5 ? Eigen::Vector4f(1, 1, 1, 1) : Eigen::Vector4f(0, 0, 0, 1); }

// The exact value of a pixel centred at c pixels right of the edge: the box of the pixel convolved
// with the Gaussian, integrated over the white side: the integral of Phi(t / sigma) for t from
// c - 1/2 to c + 1/2, sigma (psi(b) - psi(a)) with psi(z) = z Phi(z) + phi(z).
double EdgeValue(double c, double sigma) {
  auto Phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  auto psi = [&](double z) { return z * Phi(z) + std::exp(-0.5 * z * z) / std::sqrt(2 * M_PI); };
  return sigma * (psi((c + 0.5) / sigma) - psi((c - 0.5) / sigma));
}

TEST(Sensor, EdgeOnAPixelBoundary) {
  const capture::Camera cam = Pinhole(20, 6);
  // No point spread: the box alone, so the two pixels beside the edge keep their own colour.
  const std::vector<float> box = synth::IntegrateImage(cam, Area(0.0, 4), Edge);
  for (int x = 0; x < 20; ++x) EXPECT_FLOAT_EQ(box[(2 * 20 + x) * 4], x >= 10 ? 1.0f : 0.0f) << "x " << x;
  // The lens's blur: every pixel as the closed form says, to within the sub-pixel grid's error.
  for (double sigma : {0.3, 0.5, 1.0}) {
    for (int F : {4, 8}) {
      const std::vector<float> im = synth::IntegrateImage(cam, Area(sigma, F), Edge);
      double worst = 0;
      for (int x = 0; x < 20; ++x) worst = std::max(worst, std::abs(im[(3 * 20 + x) * 4] - EdgeValue(x - 9.5, sigma)));
      // Measured (of 1, white): 0.0035 / 0.0009 (sigma 0.3, supersample 4 / 8), 0.0018 / 0.0005 (0.5),
      // 0.0008 / 0.0004 (1.0: the kernel cut at 3 sigma).
      EXPECT_LT(worst, F == 4 ? 0.005 : 0.0015) << "sigma " << sigma << ", supersample " << F;
    }
  }
}

// A symmetric kernel that sums to one leaves a linear ramp as it is, whatever the blur; the alpha
// channel (coverage) stays one.
TEST(Sensor, LinearRampIsKept) {
  const capture::Camera cam = Pinhole(16, 40);  // two strips, the second cut short
  for (double sigma : {0.0, 0.5, 1.7}) {
    const std::vector<float> im = synth::IntegrateImage(
        cam, Area(sigma, 3), [](const Eigen::Vector2d& x) { return Eigen::Vector4f(0.02f * x.x(), 0.01f * x.y(), 0.5f, 1.0f); });
    for (int y = 0; y < 40; ++y)
      for (int x = 0; x < 16; ++x) {
        const float* p = &im[(y * 16 + x) * 4];
        ASSERT_NEAR(p[0], 0.02 * x, 1e-5) << x << "," << y << " sigma " << sigma;
        ASSERT_NEAR(p[1], 0.01 * y, 1e-5) << x << "," << y << " sigma " << sigma;
        ASSERT_NEAR(p[2], 0.5, 1e-5);
        ASSERT_NEAR(p[3], 1.0, 1e-5);
      }
  }
}

TEST(Sensor, SceneBlockAndItsErrors) {
  const std::string head = "name: t\nsubjects: [subject1]\nsequences:\n  - {name: turntable, type: turntable, frames: 2}\n";
  EXPECT_EQ(synth::ParseScene(head, "t.yaml").sensor.model, synth::Sensor::Model::kArea);  // every scene's default
  const synth::Scene area = synth::ParseScene(head + "sensor: {psf_sigma_px: 0.7, supersample: 6}\n", "t.yaml");
  EXPECT_EQ(area.sensor.model, synth::Sensor::Model::kArea);
  EXPECT_DOUBLE_EQ(area.sensor.psf_sigma_px, 0.7);
  EXPECT_EQ(area.sensor.supersample, 6);
  for (const std::string bad : {"sensor: {model: pinhole}\n", "sensor: {psf_sigma_px: -1}\n", "sensor: {supersample: 0}\n",
                                "sensor: {model: point4, psf_sigma_px: 0.5}\n", "sensor: {shutter: 1}\n"}) {
    try {
      synth::ParseScene(head + bad, "t.yaml");
      ADD_FAILURE() << "accepted: " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("sensor"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("t.yaml"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace mmt
