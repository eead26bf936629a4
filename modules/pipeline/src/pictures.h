#pragma once
// Pictures the jobs compose with OpenCV (BGR): written atomically, cropped to where the subject
// stands. Private to the pipeline module.

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"

namespace mmt::pipeline {

inline void WritePngAtomic(const std::filesystem::path& path, const cv::Mat& bgr) {
  AtomicOutputFile out(path);
  if (!cv::imwrite(out.temp_path().string(), bgr)) throw Error(path.string() + ": cannot write");
  out.Commit();
}

// The middle half of an image's width (a rig camera or the orbit sees the subject there), a copy.
inline cv::Mat MiddleHalf(const cv::Mat& m) { return m(cv::Rect(m.cols / 4, 0, m.cols / 2, m.rows)).clone(); }

}  // namespace mmt::pipeline
