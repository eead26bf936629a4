#include "mmt/capture/png.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "../support/temp_dir.h"
#include "mmt/core/error.h"

namespace mmt::capture {
namespace {

using testing::TempDir;

constexpr int kW = 37, kH = 23;  // odd sizes: no row is a multiple of anything

// A gradient with noise, a flat region and the extremes, so each filter meets every kind of row.
std::vector<uint8_t> Pixels(int channels) {
  std::vector<uint8_t> p(static_cast<size_t>(kW) * kH * channels);
  uint32_t state = 12345;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < channels; ++c) {
        state = state * 1664525u + 1013904223u;
        const size_t i = (static_cast<size_t>(y) * kW + x) * channels + c;
        p[i] = y < 5 ? 0 : y > 18 ? 255 : static_cast<uint8_t>(x * 5 + y * 3 + c * 40 + (state >> 29));
      }
  return p;
}

const PngFilter kFilters[] = {PngFilter::kAuto, PngFilter::kNone, PngFilter::kSub, PngFilter::kUp};

TEST(Png, EveryFilterRoundTripsGreyAndColourExactly) {
  TempDir dir;
  for (int channels : {1, 3}) {
    const std::vector<uint8_t> pixels = Pixels(channels);
    for (PngFilter f : kFilters) {
      const auto path = dir.path() / ("c" + std::to_string(channels) + "_f" + std::to_string(static_cast<int>(f)) + ".png");
      WritePng(path, kW, kH, channels, pixels.data(), {.filter = f});
      EXPECT_TRUE(PngIsComplete(path, kW, kH)) << path;
      const Image8 back = ReadPng(path, channels);
      ASSERT_EQ(back.width, kW);
      ASSERT_EQ(back.height, kH);
      EXPECT_EQ(back.data, pixels) << path;
    }
  }
}

// Other tools read the files right: OpenCV sees RGB as its BGR and 16-bit samples in the host's
// order, so PNG's big-endian order was written.
TEST(Png, OpenCvReadsColourOrderAndSixteenBitSamples) {
  TempDir dir;
  const std::vector<uint8_t> rgb = Pixels(3);
  WritePng(dir.path() / "rgb.png", kW, kH, 3, rgb.data());
  const cv::Mat bgr = cv::imread((dir.path() / "rgb.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(bgr.type(), CV_8UC3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(bgr.at<cv::Vec3b>(y, x)[2 - c], rgb[(static_cast<size_t>(y) * kW + x) * 3 + c]) << x << "," << y;

  std::vector<uint16_t> depth(static_cast<size_t>(kW) * kH);
  for (size_t i = 0; i < depth.size(); ++i) depth[i] = static_cast<uint16_t>(i % 7 == 0 ? 0 : 1000 + 211 * i);
  for (PngFilter f : kFilters) {
    const auto path = dir.path() / ("depth" + std::to_string(static_cast<int>(f)) + ".png");
    WritePng16(path, kW, kH, depth.data(), {.filter = f});
    EXPECT_TRUE(PngIsComplete(path, kW, kH));
    const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(m.type(), CV_16UC1);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) ASSERT_EQ(m.at<uint16_t>(y, x), depth[static_cast<size_t>(y) * kW + x]) << path << " " << x << "," << y;
  }
}

TEST(Png, BadSizesAndChannelsAreErrorsNamingTheFile) {
  TempDir dir;
  const std::vector<uint8_t> p(16, 0);
  const auto path = dir.path() / "bad.png";
  try {
    WritePng(path, 0, 4, 1, p.data());
    FAIL() << "a 0-wide image was written";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(WritePng(path, 2, 2, 2, p.data()), Error);
  EXPECT_FALSE(std::filesystem::exists(path));
}

}  // namespace
}  // namespace mmt::capture
