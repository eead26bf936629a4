#pragma once
// Pictures the jobs compose with OpenCV (BGR): written whole or not at all (capture/png.h), cropped
// to where the subject stands. Private to the pipeline module.

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/png.h"
#include "mmt/core/error.h"

namespace mmt::pipeline {

inline void WritePngAtomic(const std::filesystem::path& path, const cv::Mat& bgr) {
  if (bgr.type() != CV_8UC3) throw Error(path.string() + ": a picture to write must be 8-bit BGR");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  capture::WritePng(path, rgb.cols, rgb.rows, 3, rgb.ptr<uint8_t>());
}

// An image file as OpenCV's BGR (read by capture::ReadColorImage: errors name the file).
inline cv::Mat ReadBgr(const std::filesystem::path& path) {
  const Image8 rgb = capture::ReadColorImage(path);
  cv::Mat bgr;
  cv::cvtColor(cv::Mat(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data())), bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

// The middle half of an image's width (a rig camera or the orbit sees the subject there), a copy.
inline cv::Mat MiddleHalf(const cv::Mat& m) { return m(cv::Rect(m.cols / 4, 0, m.cols / 2, m.rows)).clone(); }

}  // namespace mmt::pipeline
