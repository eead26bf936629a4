#include "mmt/calib/intrinsics.h"

#include <glob.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"

namespace mmt::calib {
namespace {

constexpr int kCoverageGrid = 16;

int CalibrationFlags(DistortionModel m) {
  switch (m) {
    case DistortionModel::kK1K2:
      return cv::CALIB_ZERO_TANGENT_DIST | cv::CALIB_FIX_K3;
    case DistortionModel::kK1K2P1P2:
      return cv::CALIB_FIX_K3;
    case DistortionModel::kK1K2P1P2K3:
      return 0;
  }
  return 0;
}

int SolvedCoefficients(DistortionModel m) { return m == DistortionModel::kK1K2 ? 2 : m == DistortionModel::kK1K2P1P2 ? 4 : 5; }

Rigid3d PoseOf(const cv::Mat& rvec, const cv::Mat& tvec) {
  const Eigen::Vector3d w(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
  return Rigid3d(AngleAxisToRotation<double>(w), Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
}

}  // namespace

DistortionModel ParseDistortionModel(const std::string& name) {
  if (name == "k1k2") return DistortionModel::kK1K2;
  if (name == "k1k2p1p2") return DistortionModel::kK1K2P1P2;
  if (name == "k1k2p1p2k3") return DistortionModel::kK1K2P1P2K3;
  throw Error("--distortion '" + Excerpt(name) + "' is not one of k1k2, k1k2p1p2, k1k2p1p2k3");
}

const char* DistortionModelName(DistortionModel m) {
  switch (m) {
    case DistortionModel::kK1K2:
      return "k1k2";
    case DistortionModel::kK1K2P1P2:
      return "k1k2p1p2";
    case DistortionModel::kK1K2P1P2K3:
      return "k1k2p1p2k3";
  }
  return "";
}

IntrinsicsResult CalibrateIntrinsics(const std::vector<Image8>& images, const std::vector<std::string>& names, const IntrinsicsOptions& o) {
  if (images.empty()) throw Error("calibrate intrinsics: no images");
  if (names.size() != images.size()) throw Error("calibrate intrinsics: one name per image is needed");
  const int width = images[0].width, height = images[0].height;
  for (size_t i = 1; i < images.size(); ++i) {
    if (images[i].width != width || images[i].height != height) {
      ThrowInputError(names[i], 0, "",
                      "is " + std::to_string(images[i].width) + "x" + std::to_string(images[i].height) + ", the first image " + names[0] + " " +
                          std::to_string(width) + "x" + std::to_string(height) + ": one camera's images have one size");
    }
  }
  Timer t;
  std::vector<BoardDetection> found(images.size());
  ParallelFor(
      static_cast<int>(images.size()), [&](int i) { found[i] = DetectBoard(images[i], o.board); }, o.threads);
  const double ms_detect = t.ElapsedMs();
  IntrinsicsResult res = CalibrateIntrinsicsFromDetections(found, width, height, names, o);
  res.ms_detect = ms_detect;
  return res;
}

IntrinsicsResult CalibrateIntrinsicsFromDetections(const std::vector<BoardDetection>& found, int width, int height,
                                                   const std::vector<std::string>& names, const IntrinsicsOptions& o) {
  if (found.empty()) throw Error("calibrate intrinsics: no images");
  if (names.size() != found.size()) throw Error("calibrate intrinsics: one name per image is needed");
  IntrinsicsResult res;
  res.images.resize(found.size());
  Timer t;
  const std::vector<Eigen::Vector3d> corners = o.board.Corners();
  std::vector<int> candidates;
  for (size_t i = 0; i < found.size(); ++i) {
    CalibrationImage& ci = res.images[i];
    ci.name = names[i];
    ci.corners = found[i].pixels;
    if (!found[i].found()) {
      ci.reason = found[i].reason;
      continue;
    }
    candidates.push_back(static_cast<int>(i));
  }
  if (o.max_images > 0 && static_cast<int>(candidates.size()) > o.max_images) {
    std::vector<int> subset;
    for (int j = 0; j < o.max_images; ++j) subset.push_back(candidates[j * candidates.size() / o.max_images]);
    for (int i : candidates)
      if (!std::binary_search(subset.begin(), subset.end(), i))
        res.images[i].reason = "not used: at most " + std::to_string(o.max_images) + " images are calibrated from, evenly spaced";
    candidates = subset;
  }
  // Calibrate; drop the images whose error stands out; again, until none does.
  t.Reset();
  cv::Mat K, D, std_intr, std_extr, per_view;
  std::vector<cv::Mat> rvecs, tvecs;
  for (int round = 0;; ++round) {
    if (static_cast<int>(candidates.size()) < o.min_images) {
      std::string why;
      for (const CalibrationImage& ci : res.images)
        if (!ci.used && !ci.reason.empty()) why += (why.empty() ? "; " : ", ") + ci.name + ": " + ci.reason;
      throw Error("calibrate intrinsics: " + std::to_string(candidates.size()) + " usable images of " + std::to_string(found.size()) + ", at least " +
                  std::to_string(o.min_images) + " are needed" + why);
    }
    std::vector<std::vector<cv::Point3f>> object(candidates.size());
    std::vector<std::vector<cv::Point2f>> image(candidates.size());
    for (size_t c = 0; c < candidates.size(); ++c) {
      const BoardDetection& d = found[candidates[c]];
      for (size_t k = 0; k < d.ids.size(); ++k) {
        const Eigen::Vector3d& p = corners[d.ids[k]];
        object[c].emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
        image[c].emplace_back(static_cast<float>(d.pixels[k].x()), static_cast<float>(d.pixels[k].y()));
      }
    }
    rvecs.clear();
    tvecs.clear();
    res.rms_px = cv::calibrateCamera(object, image, cv::Size(width, height), K, D, rvecs, tvecs, std_intr, std_extr, per_view,
                                     CalibrationFlags(o.model), cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
    std::vector<double> errors(candidates.size());
    for (size_t c = 0; c < candidates.size(); ++c) errors[c] = per_view.at<double>(static_cast<int>(c));
    std::vector<double> sorted = errors;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double limit = std::max(0.5, o.outlier_factor * sorted[sorted.size() / 2]);
    std::vector<int> kept;
    for (size_t c = 0; c < candidates.size(); ++c) {
      CalibrationImage& ci = res.images[candidates[c]];
      ci.rms_px = errors[c];
      if (errors[c] > limit && round < 3) {
        ci.reason = "an outlier: " + FormatDouble(std::round(errors[c] * 1000) / 1000) + " px RMS, over " +
                    FormatDouble(std::round(limit * 1000) / 1000) + " (" + FormatDouble(o.outlier_factor) + " x the median image's)";
      } else {
        kept.push_back(candidates[c]);
      }
    }
    if (kept.size() == candidates.size()) break;
    candidates = kept;
  }
  res.ms_calibrate = t.ElapsedMs();
  for (size_t c = 0; c < candidates.size(); ++c) {
    CalibrationImage& ci = res.images[candidates[c]];
    ci.used = true;
    ci.reason.clear();
    ci.cam_from_board = PoseOf(rvecs[c], tvecs[c]);
  }
  res.images_used = static_cast<int>(candidates.size());
  capture::Camera& cam = res.camera;
  cam.width = width;
  cam.height = height;
  cam.fx = K.at<double>(0, 0);
  cam.fy = K.at<double>(1, 1);
  cam.cx = K.at<double>(0, 2);
  cam.cy = K.at<double>(1, 2);
  for (int i = 0; i < SolvedCoefficients(o.model); ++i) cam.distortion[i] = D.at<double>(i);
  cam.cam_from_world = Rigid3d();
  for (int i = 0; i < 4 + SolvedCoefficients(o.model); ++i) res.std_dev.push_back(std_intr.at<double>(i));
  // Coverage: the cells of a grid over the image that hold a corner of a used image.
  std::vector<bool> hit(kCoverageGrid * kCoverageGrid, false);
  for (const CalibrationImage& ci : res.images) {
    if (!ci.used) continue;
    for (const Eigen::Vector2d& p : ci.corners) {
      const int gx = std::clamp(static_cast<int>(p.x() / width * kCoverageGrid), 0, kCoverageGrid - 1);
      const int gy = std::clamp(static_cast<int>(p.y() / height * kCoverageGrid), 0, kCoverageGrid - 1);
      hit[gy * kCoverageGrid + gx] = true;
    }
  }
  res.coverage = static_cast<double>(std::count(hit.begin(), hit.end(), true)) / hit.size();
  return res;
}

IntrinsicsResult CalibrateIntrinsicsFromFiles(const std::vector<std::filesystem::path>& files, const IntrinsicsOptions& o) {
  std::vector<Image8> images;
  std::vector<std::string> names;
  for (const auto& f : files) {
    images.push_back(capture::ReadColorImage(f));
    names.push_back(f.string());
  }
  return CalibrateIntrinsics(images, names, o);
}

Image8 CoverageImage(const IntrinsicsResult& r) {
  const int w = r.camera.width, h = r.camera.height;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(40, 40, 44));
  std::vector<bool> hit(kCoverageGrid * kCoverageGrid, false);
  for (const CalibrationImage& ci : r.images)
    if (ci.used)
      for (const Eigen::Vector2d& p : ci.corners) {
        hit[std::clamp(static_cast<int>(p.y() / h * kCoverageGrid), 0, kCoverageGrid - 1) * kCoverageGrid +
            std::clamp(static_cast<int>(p.x() / w * kCoverageGrid), 0, kCoverageGrid - 1)] = true;
      }
  for (int gy = 0; gy < kCoverageGrid; ++gy)
    for (int gx = 0; gx < kCoverageGrid; ++gx) {
      const cv::Rect cell(gx * w / kCoverageGrid, gy * h / kCoverageGrid, w / kCoverageGrid, h / kCoverageGrid);
      if (hit[gy * kCoverageGrid + gx]) cv::rectangle(img, cell, cv::Scalar(70, 90, 70), cv::FILLED);
      cv::rectangle(img, cell, cv::Scalar(60, 60, 66), 1);
    }
  const int radius = std::max(2, std::min(w, h) / 200);
  int shown = 0;
  for (const CalibrationImage& ci : r.images) {
    if (ci.corners.empty()) continue;
    cv::Scalar colour(150, 150, 150);
    if (ci.used) {
      // Hues around the wheel, one per used image.
      cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar((shown++ * 37) % 180, 220, 255)), rgb;
      cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
      const cv::Vec3b c = rgb.at<cv::Vec3b>(0, 0);
      colour = cv::Scalar(c[0], c[1], c[2]);
    }
    for (const Eigen::Vector2d& p : ci.corners) {
      const cv::Point q(static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y())));
      if (ci.used)
        cv::circle(img, q, radius, colour, cv::FILLED, cv::LINE_AA);
      else
        cv::drawMarker(img, q, colour, cv::MARKER_CROSS, 3 * radius, 1);
    }
  }
  const std::string text = std::to_string(r.images_used) + " images, " + FormatDouble(std::round(r.rms_px * 1000) / 1000) + " px RMS, coverage " +
                           std::to_string(static_cast<int>(std::lround(100 * r.coverage))) + " %";
  cv::putText(img, text, cv::Point(10, 10 + 20 * std::max(1, w / 640)), cv::FONT_HERSHEY_SIMPLEX, 0.5 * std::max(1, w / 640),
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  Image8 out(w, h, 3);
  std::memcpy(out.data.data(), img.data, out.data.size());
  return out;
}

std::string CameraPattern(std::string pattern, const std::string& name, int index) {
  char nn[16];
  std::snprintf(nn, sizeof nn, "%02d", index + 1);
  for (size_t p; (p = pattern.find("{camera}")) != std::string::npos;) pattern.replace(p, 8, name);
  for (size_t p; (p = pattern.find("NN")) != std::string::npos;) pattern.replace(p, 2, nn);
  return pattern;
}

std::vector<std::filesystem::path> GlobFiles(const std::string& pattern) {
  glob_t g;
  const int rc = ::glob(pattern.c_str(), 0, nullptr, &g);
  std::vector<std::filesystem::path> out;
  if (rc == 0)
    for (size_t i = 0; i < g.gl_pathc; ++i) out.emplace_back(g.gl_pathv[i]);
  ::globfree(&g);
  if (out.empty()) ThrowInputError(pattern, 0, "", "no file matches (a pattern such as 'DIR/*.jpg', quoted so the shell leaves it)");
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace mmt::calib
