#include "mmt/calib/draw.h"

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mmt/core/error.h"

namespace mmt::calib {
namespace {

cv::Mat ToMat(const Image8& im) {
  cv::Mat m(im.height, im.width, im.channels == 1 ? CV_8UC1 : CV_8UC3, const_cast<uint8_t*>(im.data.data()));
  cv::Mat rgb;
  if (im.channels == 1)
    cv::cvtColor(m, rgb, cv::COLOR_GRAY2RGB);
  else
    rgb = m.clone();
  return rgb;
}

}  // namespace

Image8 ReprojectionMosaic(const std::vector<Image8>& images, const std::vector<std::string>& cameras, const ReprojectionCheck& check, int tile_height,
                          const std::vector<std::vector<Eigen::Vector2d>>& extra, const std::string& extra_label) {
  if (images.size() != cameras.size()) throw Error("reprojection mosaic: one image per camera is needed");
  if (images.empty()) throw Error("reprojection mosaic: no images");
  std::vector<cv::Mat> tiles;
  for (size_t k = 0; k < images.size(); ++k) {
    cv::Mat rgb = ToMat(images[k]);
    const double scale = static_cast<double>(tile_height) / rgb.rows;
    const int r = std::max(3, static_cast<int>(std::lround(4 / scale)));  // marker size in the original's pixels, 4 px in the tile
    const int thick = std::max(1, static_cast<int>(std::lround(1.5 / scale)));
    for (const PointResidual& p : check.residuals) {
      if (p.camera != cameras[k]) continue;
      const cv::Point obs(static_cast<int>(std::lround(p.observed.x())), static_cast<int>(std::lround(p.observed.y())));
      cv::circle(rgb, obs, r, cv::Scalar(40, 220, 40), thick, cv::LINE_AA);  // observed: green ring
      if (std::isfinite(p.error_px)) {
        const cv::Point pro(static_cast<int>(std::lround(p.projected.x())), static_cast<int>(std::lround(p.projected.y())));
        cv::drawMarker(rgb, pro, cv::Scalar(235, 40, 40), cv::MARKER_CROSS, 2 * r, thick, cv::LINE_AA);  // projected: red cross
        cv::line(rgb, obs, pro, cv::Scalar(255, 230, 60), std::max(1, thick / 2), cv::LINE_AA);
      }
    }
    if (k < extra.size())
      for (const Eigen::Vector2d& x : extra[k])
        cv::drawMarker(rgb, cv::Point(static_cast<int>(std::lround(x.x())), static_cast<int>(std::lround(x.y()))), cv::Scalar(60, 120, 255),
                       cv::MARKER_TILTED_CROSS, 2 * r, thick, cv::LINE_AA);  // another rig's projections: blue
    cv::Mat tile;
    cv::resize(rgb, tile, cv::Size(std::max(1, static_cast<int>(std::lround(rgb.cols * scale))), tile_height), 0, 0, cv::INTER_AREA);
    std::string label = cameras[k];
    if (const auto it = check.rms_px.find(cameras[k]); it != check.rms_px.end()) {
      char b[64];
      std::snprintf(b, sizeof b, ": %.1f px RMS", it->second);
      label += b;
    }
    cv::rectangle(tile, cv::Rect(0, 0, tile.cols, 22), cv::Scalar(0, 0, 0), cv::FILLED);
    cv::putText(tile, label, cv::Point(6, 16), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    tiles.push_back(tile);
  }
  cv::Mat row;
  cv::hconcat(tiles, row);
  cv::Mat legend(24, row.cols, CV_8UC3, cv::Scalar(255, 255, 255));
  std::string text = "green ring: observed   red cross: projected through the rig   yellow: the error";
  if (!extra.empty()) text += "   blue: " + extra_label;
  cv::putText(legend, text, cv::Point(6, 17), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(20, 20, 20), 1, cv::LINE_AA);
  cv::Mat all;
  cv::vconcat(row, legend, all);
  Image8 out(all.cols, all.rows, 3);
  for (int y = 0; y < all.rows; ++y)
    std::memcpy(out.data.data() + static_cast<size_t>(y) * all.cols * 3, all.ptr(y), static_cast<size_t>(all.cols) * 3);
  return out;
}

}  // namespace mmt::calib
