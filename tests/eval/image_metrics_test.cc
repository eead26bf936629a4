// eval::MaskedPsnr and eval::MaskedSsim on images whose answers are known in closed form.

#include <gtest/gtest.h>

#include <cmath>

#include "mmt/eval/image_metrics.h"

namespace mmt {
namespace {

// A 40 x 30 RGB image with a ramp (so SSIM's windows have variance), and a mask of its middle.
struct Pair {
  Image8 a{40, 30, 3}, b{40, 30, 3}, mask{40, 30, 1};
  Pair() {
    for (int y = 0; y < 30; ++y)
      for (int x = 0; x < 40; ++x) {
        for (int c = 0; c < 3; ++c) a.at(x, y, c) = b.at(x, y, c) = static_cast<uint8_t>(20 + 4 * x + c);
        mask.at(x, y) = x >= 10 && x < 30 && y >= 5 && y < 25 ? 255 : 0;
      }
  }
};

TEST(ImageMetrics, PsnrOfAKnownErrorInsideTheMask) {
  Pair p;
  // Inside the mask every channel 5 grey levels up: MSE 25, 10 log10(255^2 / 25) = 34.151 dB.
  // Outside it, anything: the mask leaves it out.
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      for (int c = 0; c < 3; ++c) p.b.at(x, y, c) = p.mask.at(x, y) ? p.a.at(x, y, c) + 5 : 0;
  EXPECT_NEAR(eval::MaskedPsnr(p.a, p.b, p.mask), 10 * std::log10(255.0 * 255.0 / 25.0), 1e-9);
  EXPECT_DOUBLE_EQ(eval::MaskedPsnr(p.a, p.b, p.mask), eval::MaskedPsnr(p.a.data, p.b.data, p.mask.data));
  // Identical images: the error's floor (1e-10), not infinity.
  EXPECT_NEAR(eval::MaskedPsnr(p.a, p.a, p.mask), 10 * std::log10(255.0 * 255.0 / 1e-10), 1e-9);
  // An empty mask: 0.
  Image8 none(40, 30, 1);
  EXPECT_EQ(eval::MaskedPsnr(p.a, p.b, none), 0);
}

TEST(ImageMetrics, SsimIsOneForTheSameImageAndFallsWithStructure) {
  Pair p;
  EXPECT_NEAR(eval::MaskedSsim(p.a, p.b, p.mask), 1.0, 1e-12);
  // A constant offset keeps the structure and contrast, so only the luminance term drops a little;
  // a checkerboard of +-40 destroys the structure.
  Image8 offset = p.a, checker = p.a;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x)
      for (int c = 0; c < 3; ++c) {
        offset.at(x, y, c) = static_cast<uint8_t>(p.a.at(x, y, c) + 10);
        checker.at(x, y, c) = static_cast<uint8_t>(p.a.at(x, y, c) + ((x + y) % 2 ? 40 : -10));
      }
  const double s_offset = eval::MaskedSsim(p.a, offset, p.mask), s_checker = eval::MaskedSsim(p.a, checker, p.mask);
  EXPECT_GT(s_offset, 0.95);
  EXPECT_LT(s_offset, 1.0);
  EXPECT_LT(s_checker, 0.5);
  Image8 none(40, 30, 1);
  EXPECT_EQ(eval::MaskedSsim(p.a, checker, none), 0);
}

}  // namespace
}  // namespace mmt
