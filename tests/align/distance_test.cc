// The silhouettes' distance transform (align/observation.h) against OpenCV's exact one, to the bit,
// and against brute force on a small image.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "mmt/align/observation.h"

namespace mmt::align {
namespace {

ImageF OpenCvDistance(const Image8& mask) {
  const cv::Mat m(mask.height, mask.width, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat background, d;
  cv::compare(m, 0, background, cv::CMP_EQ);
  cv::distanceTransform(background, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  ImageF out(mask.width, mask.height, 1);
  std::memcpy(out.data.data(), d.ptr<float>(), out.data.size() * sizeof(float));
  return out;
}

void ExpectSameBits(const ImageF& a, const ImageF& b, const char* what) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  int differ = 0;
  for (size_t i = 0; i < a.data.size(); ++i) differ += std::memcmp(&a.data[i], &b.data[i], sizeof(float)) != 0;
  EXPECT_EQ(differ, 0) << what;
}

TEST(SilhouetteDistance, EqualsOpenCvsExactTransform) {
  std::mt19937 rng(3);
  // A person-sized silhouette with limbs, a few scattered pixels, blobs touching the borders, one
  // pixel, a full column, odd sizes, a full image and an empty one.
  struct Case {
    int w, h;
    const char* what;
  };
  for (const Case c : {Case{640, 480, "body"}, Case{97, 61, "scatter"}, Case{33, 200, "borders"}, Case{1, 1, "one pixel"}, Case{64, 48, "column"},
                       Case{50, 40, "full"}, Case{31, 17, "empty"}}) {
    cv::Mat m(c.h, c.w, CV_8UC1, cv::Scalar(0));
    const std::string what = c.what;
    if (what == "body") {
      cv::ellipse(m, cv::Point(320, 260), cv::Size(55, 150), 0, 0, 360, cv::Scalar(255), -1);
      cv::circle(m, cv::Point(320, 90), 28, cv::Scalar(255), -1);
      cv::line(m, cv::Point(280, 170), cv::Point(190, 300), cv::Scalar(255), 18);
    } else if (what == "scatter") {
      for (int i = 0; i < 40; ++i) m.at<uint8_t>(rng() % c.h, rng() % c.w) = 255;
    } else if (what == "borders") {
      cv::circle(m, cv::Point(0, 0), 9, cv::Scalar(255), -1);
      cv::circle(m, cv::Point(c.w - 1, c.h - 1), 5, cv::Scalar(128), -1);  // any non-zero value is silhouette
    } else if (what == "one pixel") {
      m.at<uint8_t>(0, 0) = 255;
    } else if (what == "column") {
      m.col(17).setTo(255);
    } else if (what == "full") {
      m.setTo(255);
    }
    Image8 mask(c.w, c.h, 1);
    std::memcpy(mask.data.data(), m.data, mask.data.size());
    ExpectSameBits(SilhouetteDistance(mask), OpenCvDistance(mask), c.what);
  }
}

TEST(SilhouetteDistance, IsTheDistanceToTheNearestSilhouettePixel) {
  std::mt19937 rng(11);
  const int w = 23, h = 19;
  Image8 mask(w, h, 1, 0);
  for (int i = 0; i < 9; ++i) mask.at(static_cast<int>(rng() % w), static_cast<int>(rng() % h)) = 255;
  const ImageF d = SilhouetteDistance(mask);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double best = 1e300;
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u)
          if (mask.at(u, v)) best = std::min(best, std::hypot(x - u, y - v));
      ASSERT_NEAR(d.at(x, y), best, 1e-5) << x << "," << y;
    }
}

}  // namespace
}  // namespace mmt::align
