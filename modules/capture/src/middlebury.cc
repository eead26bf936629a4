#include "mmt/capture/middlebury.h"

#include <Eigen/Eigenvalues>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <regex>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace fs = std::filesystem;

std::vector<uint8_t> MiddleburySilhouette(const std::vector<uint8_t>& rgb, int width, int height, const MiddleburyOptions& o, double* level_used) {
  cv::Mat largest(height, width, CV_8UC1);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const uint8_t* p = &rgb[(static_cast<size_t>(y) * width + x) * 3];
      largest.at<uint8_t>(y, x) = std::max({p[0], p[1], p[2]});
    }
  }
  cv::Mat m;
  double level = o.threshold * 255.0;
  if (o.threshold > 0) {
    cv::threshold(largest, m, level, 255, cv::THRESH_BINARY);
  } else {
    // Otsu's level splits the dark background from the lit object; the object's shaded side is
    // darker than that level but joined to the lit side: pixels above half the level that are
    // connected to pixels above it are foreground too (hysteresis).
    level = cv::threshold(largest, m, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::Mat weak, labels;
    cv::threshold(largest, weak, 0.5 * level, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponents(weak, labels, 8, CV_32S);
    std::vector<uint8_t> joined(n, 0);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x)
        if (m.at<uint8_t>(y, x)) joined[labels.at<int>(y, x)] = 1;
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) m.at<uint8_t>(y, x) = joined[labels.at<int>(y, x)] && labels.at<int>(y, x) > 0 ? 255 : 0;
  }
  if (level_used) *level_used = level / 255.0;
  // The object is the largest component; specks of the background above the level are not.
  {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
    int best = 0;
    for (int l = 1; l < n; ++l)
      if (best == 0 || stats.at<int>(l, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = l;
    m = (labels == best) & (best > 0 ? 255 : 0);
  }
  auto disc = [](int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); };
  // Beyond the border is background for the dilation and foreground for the erosion, so that a
  // silhouette cut by the border stays cut there rather than being eaten from it.
  if (o.dilate_px > 0) cv::dilate(m, m, disc(o.dilate_px), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
  if (o.erode_px > 0) cv::erode(m, m, disc(o.erode_px), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(255));
  return std::vector<uint8_t>(m.data, m.data + m.total());
}

namespace {

// The two "(x y z)" corners after "bounding box" in README.txt; false when it names no bounding
// box, an InputError when it names one that does not parse.
bool ReadBoundingBox(const fs::path& readme, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  std::error_code ec;
  if (!fs::exists(readme, ec)) return false;
  const std::string text = ReadTextFile(readme);
  const size_t at = ToLower(text).find("bounding box");
  if (at == std::string::npos) return false;
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
  static const std::regex corner(R"(\(\s*([-+0-9.eE]+)\s+([-+0-9.eE]+)\s+([-+0-9.eE]+)\s*\))");
  std::vector<Eigen::Vector3d> found;
  for (std::sregex_iterator it(text.begin() + static_cast<std::ptrdiff_t>(at), text.end(), corner), end; it != end && found.size() < 2; ++it) {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) {
      if (ParseNumber((*it)[k + 1].str(), &v[k]) != NumberStatus::kOk) {
        ThrowInputError(readme.string(), line, "bounding box", "'" + (*it)[k + 1].str() + "' is not a number");
      }
    }
    found.push_back(v);
  }
  if (found.size() != 2) ThrowInputError(readme.string(), line, "bounding box", "expected two corners \"(x y z)\"");
  *lo = found[0].cwiseMin(found[1]);
  *hi = found[0].cwiseMax(found[1]);
  if (!(hi->array() > lo->array()).all()) ThrowInputError(readme.string(), line, "bounding box", "is empty");
  return true;
}

}  // namespace

MiddleburyImport ImportMiddlebury(const fs::path& dir, const fs::path& out, const MiddleburyOptions& o) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowInputError(dir.string(), 0, "", "not a folder");
  fs::path par;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (n.size() > 8 && n.substr(n.size() - 8) == "_par.txt") {
      if (!par.empty()) ThrowInputError(dir.string(), 0, "", "more than one *_par.txt calibration file");
      par = e.path();
    }
  }
  if (par.empty()) ThrowInputError(dir.string(), 0, "", "no *_par.txt calibration file");
  MiddleburyImport result;
  result.name = par.filename().string().substr(0, par.filename().string().size() - 8);

  std::vector<std::string> good;
  const fs::path good_path = dir / (result.name + "_good_silhouette_images.txt");
  if (fs::exists(good_path, ec)) {
    const std::string g = ReadTextFile(good_path);
    for (const auto line : SplitLines(g)) {
      for (const auto tok : SplitWhitespace(line)) good.emplace_back(tok);
    }
  } else if (!o.all_views) {
    ThrowInputError(good_path.string(), 0, "", "no list of good silhouettes (--all-views imports every view without it)");
  }

  const std::string text = ReadTextFile(par);
  const auto lines = SplitLines(text);
  if (lines.empty()) ThrowInputError(par.string(), 1, "count", "empty file");
  long long count = 0;
  {
    const auto first = SplitWhitespace(lines[0]);
    if (first.size() != 1 || !ParseInteger(first[0], &count) || count < 1) ThrowInputError(par.string(), 1, "count", "not a positive view count");
  }
  Rig rig;
  std::vector<Image8> images;
  std::vector<std::string> files, listed;
  long long views_listed = 0;
  for (size_t l = 1; l < lines.size(); ++l) {
    const auto tok = SplitWhitespace(lines[l]);
    if (tok.empty()) continue;
    const int line_no = static_cast<int>(l + 1);
    if (tok.size() != 22)
      ThrowInputError(par.string(), line_no, std::string(tok[0]),
                      "needs an image name and 21 numbers (K, R, t), has " + std::to_string(tok.size() - 1));
    const std::string image(tok[0]);
    ++views_listed;
    listed.push_back(image);
    double v[21];
    for (int k = 0; k < 21; ++k) {
      if (ParseNumber(tok[k + 1], &v[k]) != NumberStatus::kOk) {
        ThrowInputError(par.string(), line_no, image + (k < 9 ? ".K" : k < 18 ? ".R" : ".t"), "'" + std::string(tok[k + 1]) + "' is not a number");
      }
    }
    if (!o.all_views && std::find(good.begin(), good.end(), image) == good.end()) continue;
    if (v[3] != 0 || v[6] != 0 || v[7] != 0 || v[8] != 1)
      ThrowInputError(par.string(), line_no, image + ".K", "not upper triangular with K(2,2) = 1");
    Camera c;
    c.name = fs::path(image).stem().string();
    c.fx = v[0];
    c.skew = v[1];
    c.cx = v[2];
    c.fy = v[4];
    c.cy = v[5];
    Eigen::Matrix3d R;
    R << v[9], v[10], v[11], v[12], v[13], v[14], v[15], v[16], v[17];
    // The file's rotations are orthonormal to about 1e-6; the nearest rotation is used.
    if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0) {
      ThrowInputError(par.string(), line_no, image + ".R", "not a rotation");
    }
    R = ProjectToRotation(R);
    c.cam_from_world = Rigid3d(R, Eigen::Vector3d(v[18], v[19], v[20]));
    rig.cameras.push_back(c);
    files.push_back(image);
  }
  if (views_listed != count) {
    ThrowInputError(par.string(), 1, "count", "says " + std::to_string(count) + " views, the file lists " + std::to_string(views_listed));
  }
  for (const auto& g : good) {
    if (std::find(listed.begin(), listed.end(), g) == listed.end()) {
      ThrowInputError(good_path.string(), 0, g, "is not a view of " + par.filename().string());
    }
  }
  if (rig.cameras.empty()) ThrowInputError(par.string(), 0, "", "no view left to import");
  // Images only once the whole calibration has been read.
  for (size_t k = 0; k < files.size(); ++k) {
    images.push_back(ReadColorImage(dir / files[k]));
    rig.cameras[k].width = images.back().width;
    rig.cameras[k].height = images.back().height;
  }
  rig.Check();

  // The data set's world into mmt's (docs/formats.md): Z up, the floor z = 0. The views are a ring
  // around an object on a turntable: up is the ring's axis (the normal of the plane the camera
  // centres fit best), on the side the cameras look down from (else that of their mean image up);
  // the floor is the bounding box's lowest point along it, the box centred on the origin across.
  Eigen::Vector3d up;
  {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero(), image_up = Eigen::Vector3d::Zero(), gaze = Eigen::Vector3d::Zero();
    for (const Camera& c : rig.cameras) {
      mean += c.CenterInWorld() / static_cast<double>(rig.size());
      image_up -= c.cam_from_world.rotation.row(1).transpose();
      gaze += c.cam_from_world.rotation.row(2).transpose();
    }
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Camera& c : rig.cameras) scatter += (c.CenterInWorld() - mean) * (c.CenterInWorld() - mean).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
    const bool ring = rig.size() >= 3 && eig.eigenvalues()(0) < 0.05 * eig.eigenvalues()(1);
    up = ring ? Eigen::Vector3d(eig.eigenvectors().col(0)) : image_up;
    if (!(up.norm() > 1e-9)) ThrowInputError(par.string(), 0, "", "neither a ring of cameras nor upright images: no up to make the world's z");
    up.normalize();
    // Cameras looking down have gazes against up; level ones leave it to their images' up.
    const double down = -gaze.dot(up) / rig.size();
    if (ring && (std::abs(down) > 0.05 ? down < 0 : image_up.dot(up) < 0)) up = -up;
  }
  const Eigen::Vector3d any = std::abs(up.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d ex = (any - any.dot(up) * up).normalized();
  Eigen::Matrix3d turn;  // new_from_old rotation: rows are the new axes in the old frame
  turn.row(0) = ex.transpose();
  turn.row(1) = up.cross(ex).transpose();
  turn.row(2) = up.transpose();
  Eigen::Vector3d lo, hi;
  const bool have_box = ReadBoundingBox(dir / "README.txt", &lo, &hi);
  Eigen::Vector3d origin_old;  // the old point that becomes the world's origin
  Eigen::Vector3d box_lo = Eigen::Vector3d::Zero(), box_hi = Eigen::Vector3d::Zero();
  if (have_box) {
    lo.array() -= o.volume_margin_m;
    hi.array() += o.volume_margin_m;
    Eigen::Vector3d tlo = Eigen::Vector3d::Constant(1e300), thi = Eigen::Vector3d::Constant(-1e300);
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d p = turn * Eigen::Vector3d((c & 1) ? hi.x() : lo.x(), (c & 2) ? hi.y() : lo.y(), (c & 4) ? hi.z() : lo.z());
      tlo = tlo.cwiseMin(p);
      thi = thi.cwiseMax(p);
    }
    const Eigen::Vector3d base(0.5 * (tlo.x() + thi.x()), 0.5 * (tlo.y() + thi.y()), tlo.z());
    origin_old = turn.transpose() * base;
    box_lo = tlo - base;
    box_hi = thi - base;
  } else {
    // Without a box: the point nearest every optical axis, on the floor.
    if (!WhereAxesMeet(rig.cameras, &origin_old)) ThrowInputError(par.string(), 0, "", "the cameras' axes meet nowhere: no centre for the world");
  }
  for (Camera& c : rig.cameras) {
    // x_cam = R x_old + t, x_old = turn^T x_new + origin_old.
    const Eigen::Matrix3d R = c.cam_from_world.rotation * turn.transpose();
    const Eigen::Vector3d t = c.cam_from_world.rotation * origin_old + c.cam_from_world.translation;
    c.cam_from_world = Rigid3d(R, t);
  }

  WriteRig(rig, RigPath(out));
  std::vector<double> levels;
  for (size_t k = 0; k < rig.cameras.size(); ++k) {
    const Camera& c = rig.cameras[k];
    const Image8& rgb = images[k];
    Image8 mask(c.width, c.height, 1);
    double level = 0;
    mask.data = MiddleburySilhouette(rgb.data, c.width, c.height, o, &level);
    levels.push_back(level);
    WriteImagePng(rgb, ColorPath(out, o.sequence, c.name, 0));
    WriteImagePng(mask, MaskPath(out, o.sequence, c.name, 0));
    result.cameras.push_back(c.name);
  }
  nlohmann::ordered_json info;
  info["source"] = "Middlebury multi-view data set " + result.name + " (" + fs::absolute(dir).string() + ")";
  info["cameras"] = rig.size();
  info["image_width"] = rig.cameras[0].width;
  info["image_height"] = rig.cameras[0].height;
  info["sequences"] = nlohmann::ordered_json::array({{{"name", o.sequence}, {"frames", 1}}});
  info["silhouettes"] = {{"threshold", o.threshold > 0 ? nlohmann::ordered_json(o.threshold) : nlohmann::ordered_json("otsu")},
                         {"levels", levels},
                         {"largest_component", true},
                         {"dilate_px", o.dilate_px},
                         {"erode_px", o.erode_px}};
  nlohmann::ordered_json world;
  world["up_in_source"] = {up.x(), up.y(), up.z()};
  world["origin_in_source"] = {origin_old.x(), origin_old.y(), origin_old.z()};
  world["note"] = "x_world = R (x_source - origin_in_source), R's last row up_in_source: Z up, the floor z = 0";
  info["world"] = world;
  if (have_box) {
    info["volume"] = {{"min", {box_lo.x(), box_lo.y(), box_lo.z()}}, {"max", {box_hi.x(), box_hi.y(), box_hi.z()}}};
    result.volume = true;
  }
  WriteFileAtomic(out / "capture.json", info.dump(2) + "\n");
  return result;
}

}  // namespace mmt::capture
