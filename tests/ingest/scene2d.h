#pragma once
// A 2-D stand-in of a studio for the ingest tests: a textured background, a disc (the subject)
// moving at an irregular speed with a shadow beside it, sensor noise; the exact mask is known.

#include <Eigen/Core>
#include <algorithm>
#include <cstring>
#include <opencv2/imgproc.hpp>
#include <random>
#include <vector>

#include "mmt/core/image.h"

namespace mmt::testing {

struct Scene2d {
  int width = 160, height = 120;
  double radius = 14;
  double noise = 2.0;
  uint32_t seed = 5;
  std::vector<double> xs;  // the disc's centre per frame

  explicit Scene2d(int frames, uint32_t path_seed = 9) {
    std::mt19937 rng(path_seed);
    std::uniform_real_distribution<double> step(1.0, 7.0);
    double x = 25;
    for (int i = 0; i < frames; ++i) {
      xs.push_back(x);
      x += step(rng) * ((i / 20) % 2 ? -1 : 1);  // across and back, jerkily
    }
  }

  Image8 Background() const {
    Image8 bg(width, height, 3);
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(40, 220);
    // Smooth colour texture: 8x8 px tiles of random colours, blurred.
    cv::Mat tiles(height / 8 + 1, width / 8 + 1, CV_8UC3);
    for (int y = 0; y < tiles.rows; ++y)
      for (int x = 0; x < tiles.cols; ++x) tiles.at<cv::Vec3b>(y, x) = cv::Vec3b(u(rng), u(rng), u(rng));
    cv::Mat big;
    cv::resize(tiles, big, cv::Size(width, height), 0, 0, cv::INTER_LINEAR);
    std::memcpy(bg.data.data(), big.data, bg.data.size());
    return bg;
  }

  // Centre of the disc in frame i, scaled to an image of `w` pixels across (the same scene seen by
  // cameras of other sizes).
  Eigen::Vector2d Centre(int i) const { return {xs[i], 0.5 * height}; }

  Image8 TrueMask(int i) const {
    Image8 m(width, height, 1, 0);
    const Eigen::Vector2d c = Centre(i);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if ((Eigen::Vector2d(x, y) - c).squaredNorm() <= radius * radius) m.at(x, y) = 255;
    return m;
  }

  Image8 Frame(int i) const {
    Image8 im = Background();
    const Eigen::Vector2d c = Centre(i);
    std::mt19937 rng(seed * 1000 + i);
    std::normal_distribution<double> n(0.0, noise);
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        uint8_t* p = &im.at(x, y, 0);
        const Eigen::Vector2d q(x, y);
        const bool disc = (q - c).squaredNorm() <= radius * radius;
        // The shadow: an ellipse below and right of the disc, the background at 55 %.
        const Eigen::Vector2d s = q - (c + Eigen::Vector2d(radius * 0.8, radius * 1.3));
        const bool shadow = !disc && (s.x() * s.x()) / (1.6 * radius * radius) + (s.y() * s.y()) / (0.5 * radius * radius) <= 1.0;
        for (int ch = 0; ch < 3; ++ch) {
          double v = p[ch];
          if (disc) v = ch == 0 ? 200 : ch == 1 ? 60 : 90;  // a red shirt
          if (shadow) v *= 0.55;
          p[ch] = static_cast<uint8_t>(std::clamp(v + n(rng), 0.0, 255.0));
        }
      }
    }
    return im;
  }
};

}  // namespace mmt::testing
