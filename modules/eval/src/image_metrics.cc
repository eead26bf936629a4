#include "mmt/eval/image_metrics.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace mmt::eval {

double MaskedPsnr(std::span<const uint8_t> a, std::span<const uint8_t> b, std::span<const uint8_t> mask) {
  double se = 0;
  long long n = 0;
  for (size_t p = 0; p < mask.size(); ++p) {
    if (!mask[p]) continue;
    for (int c = 0; c < 3; ++c) {
      const double d = static_cast<double>(a[3 * p + c]) - b[3 * p + c];
      se += d * d;
    }
    n += 3;
  }
  if (n == 0) return 0;
  return 10 * std::log10(255.0 * 255.0 / std::max(se / n, 1e-10));
}

double MaskedPsnr(const Image8& a, const Image8& b, const Image8& mask) {
  const size_t pixels = static_cast<size_t>(mask.width) * mask.height;
  return MaskedPsnr(std::span(a.data).first(3 * pixels), std::span(b.data).first(3 * pixels), std::span(mask.data).first(pixels));
}

double MaskedSsim(const Image8& a, const Image8& b, const Image8& mask) {
  // Only the mask's box grown by the window's radius (5) is filtered: a masked pixel's window lies
  // inside it, or meets the image's border as the whole image's would, so the values are the same
  // (a frame's SSIM took 190 ms on the whole 640 x 480 image).
  int x0 = mask.width, x1 = -1, y0 = mask.height, y1 = -1;
  for (int yy = 0; yy < mask.height; ++yy)
    for (int xx = 0; xx < mask.width; ++xx)
      if (mask.at(xx, yy)) x0 = std::min(x0, xx), x1 = std::max(x1, xx), y0 = std::min(y0, yy), y1 = std::max(y1, yy);
  if (x1 < 0) return 0;
  const cv::Rect box(cv::Point(std::max(0, x0 - 5), std::max(0, y0 - 5)), cv::Point(std::min(mask.width, x1 + 6), std::min(mask.height, y1 + 6)));
  const cv::Mat A(a.height, a.width, CV_8UC3, const_cast<uint8_t*>(a.data.data())),
      B(b.height, b.width, CV_8UC3, const_cast<uint8_t*>(b.data.data()));
  cv::Mat x, y;
  A(box).convertTo(x, CV_64F);
  B(box).convertTo(y, CV_64F);
  const double c1 = std::pow(0.01 * 255, 2), c2 = std::pow(0.03 * 255, 2);
  auto blur = [](const cv::Mat& m) {
    cv::Mat o;
    cv::GaussianBlur(m, o, cv::Size(11, 11), 1.5);
    return o;
  };
  const cv::Mat mx = blur(x), my = blur(y);
  const cv::Mat sxx = blur(x.mul(x)) - mx.mul(mx), syy = blur(y.mul(y)) - my.mul(my), sxy = blur(x.mul(y)) - mx.mul(my);
  // The constants go into every channel (cv::Scalar::all): OpenCV adds a plain number to the first
  // channel only (and warns that this may change), which left green and blue without them.
  const cv::Scalar C1 = cv::Scalar::all(c1), C2 = cv::Scalar::all(c2);
  cv::Mat a1, a2, b1, b2;
  cv::add(cv::Mat(2 * mx.mul(my)), C1, a1);
  cv::add(cv::Mat(2 * sxy), C2, a2);
  cv::add(cv::Mat(mx.mul(mx) + my.mul(my)), C1, b1);
  cv::add(cv::Mat(sxx + syy), C2, b2);
  cv::Mat s;
  cv::divide(a1.mul(a2), b1.mul(b2), s);
  double sum = 0;
  long long n = 0;
  for (int yy = box.y; yy < box.y + box.height; ++yy)
    for (int xx = box.x; xx < box.x + box.width; ++xx) {
      if (!mask.at(xx, yy)) continue;
      const cv::Vec3d v = s.at<cv::Vec3d>(yy - box.y, xx - box.x);
      sum += (v[0] + v[1] + v[2]) / 3;
      ++n;
    }
  return n ? sum / n : 0;
}

}  // namespace mmt::eval
