#include "mmt/synth/effects.h"

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "mmt/core/error.h"

namespace mmt::synth {
namespace {

uint8_t Clamp8(double v) { return static_cast<uint8_t>(std::clamp(v + 0.5, 0.0, 255.0)); }

cv::Mat Disc(double radius) {
  const int r = std::max(0, static_cast<int>(std::ceil(radius)));
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

}  // namespace

uint64_t HashString(const std::string& s) {
  uint64_t h = 1469598103934665603ull;
  for (char c : s) h = (h ^ static_cast<uint8_t>(c)) * 1099511628211ull;
  return h;
}

std::mt19937_64 Stream(uint64_t seed, std::initializer_list<uint64_t> keys) {
  uint64_t h = seed * 0x9e3779b97f4a7c15ull + 0x632be59bd9b4e019ull;
  for (uint64_t k : keys) {
    h ^= k + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 31;
  }
  return std::mt19937_64(h);
}

void DrawColorImbalance(const ColorImbalanceEffect& e, std::mt19937_64& rng, std::array<float, 3>* gain, std::array<float, 3>* bias) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 3; ++k) {
    (*gain)[k] = static_cast<float>(1.0 + e.gain_sigma * n(rng));
    (*bias)[k] = static_cast<float>(e.bias_sigma * n(rng));
  }
}

void ApplyColorImbalance(const std::array<float, 3>& gain, const std::array<float, 3>& bias, std::vector<uint8_t>* rgb) {
  for (size_t i = 0; i < rgb->size(); ++i) {
    const int k = static_cast<int>(i % 3);
    (*rgb)[i] = Clamp8((*rgb)[i] * gain[k] + bias[k]);
  }
}

void ApplyNoise(const NoiseEffect& e, std::mt19937_64& rng, std::vector<uint8_t>* rgb) {
  // OpenCV's generator, seeded from this view's stream, fills the noise an order of magnitude
  // faster than std::normal_distribution; the sum is rounded and clamped to 8 bits.
  cv::Mat img(1, static_cast<int>(rgb->size()), CV_8UC1, rgb->data());
  cv::Mat noise(img.size(), CV_32FC1);
  cv::RNG cvrng(rng());
  cvrng.fill(noise, cv::RNG::NORMAL, 0.0, e.sigma);
  cv::Mat sum;
  img.convertTo(sum, CV_32FC1);
  sum += noise;
  sum.convertTo(img, CV_8UC1);
}

void ApplySilhouetteErrors(const SilhouetteEffect& e, std::mt19937_64& rng, int w, int h, std::vector<uint8_t>* mask) {
  cv::Mat m(h, w, CV_8UC1, mask->data());
  if (e.erode_px > 0) cv::erode(m, m, Disc(e.erode_px));
  if (e.dilate_px > 0) cv::dilate(m, m, Disc(e.dilate_px));
  std::vector<cv::Point> fg;
  cv::findNonZero(m, fg);
  if (!fg.empty() && e.holes > 0) {
    std::uniform_int_distribution<size_t> pick(0, fg.size() - 1);
    for (int i = 0; i < e.holes; ++i) cv::circle(m, fg[pick(rng)], static_cast<int>(std::round(e.hole_radius_px)), cv::Scalar(0), cv::FILLED);
  }
  if (e.blobs > 0) {
    // Spurious blobs around the subject: within its bounding box grown by half its size.
    cv::Rect box = fg.empty() ? cv::Rect(0, 0, w, h) : cv::boundingRect(fg);
    box.x -= box.width / 2;
    box.y -= box.height / 2;
    box.width *= 2;
    box.height *= 2;
    box &= cv::Rect(0, 0, w, h);
    std::uniform_int_distribution<int> ux(box.x, std::max(box.x, box.x + box.width - 1)), uy(box.y, std::max(box.y, box.y + box.height - 1));
    for (int i = 0; i < e.blobs; ++i)
      cv::circle(m, cv::Point(ux(rng), uy(rng)), static_cast<int>(std::round(e.blob_radius_px)), cv::Scalar(255), cv::FILLED);
  }
}

std::vector<uint8_t> SubtractBackground(const BackgroundEffect& e, int w, int h, const std::vector<uint8_t>& rgb, const std::vector<uint8_t>& plate) {
  const cv::Mat a(h, w, CV_8UC3, const_cast<uint8_t*>(rgb.data())), b(h, w, CV_8UC3, const_cast<uint8_t*>(plate.data()));
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  std::vector<cv::Mat> ch;
  cv::split(diff, ch);
  cv::Mat mx = cv::max(cv::max(ch[0], ch[1]), ch[2]);
  cv::Mat fg;
  cv::threshold(mx, fg, e.threshold, 255, cv::THRESH_BINARY);
  // Radii and areas are given for 640x480 and scale with the image.
  const double scale = w / 640.0;
  const int open_r = static_cast<int>(std::lround(e.open_px * scale));
  if (open_r > 0) cv::morphologyEx(fg, fg, cv::MORPH_OPEN, Disc(open_r));
  // Drop small components (noise, specks), scaled with the image area.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8, CV_32S);
  const double min_area = e.min_area_px * (static_cast<double>(w) * h) / (640.0 * 480.0);
  std::vector<uint8_t> keep(n, 0);
  for (int i = 1; i < n; ++i) keep[i] = stats.at<int>(i, cv::CC_STAT_AREA) >= min_area;
  std::vector<uint8_t> out(static_cast<size_t>(w) * h, 0);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) out[static_cast<size_t>(y) * w + x] = keep[labels.at<int>(y, x)] ? 255 : 0;
  }
  // Close small holes where the subject matches the background.
  cv::Mat om(h, w, CV_8UC1, out.data());
  const int close_r = static_cast<int>(std::lround(2 * scale));
  if (close_r > 0) cv::morphologyEx(om, om, cv::MORPH_CLOSE, Disc(close_r));
  return out;
}

capture::Rig PerturbRig(const capture::Rig& rig, const CalibrationErrorEffect& e, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  capture::Rig out = rig;
  for (capture::Camera& c : out.cameras) {
    const Eigen::Vector3d axis = Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized();
    const double angle = e.rotation_deg * M_PI / 180.0 * n(rng);
    const Eigen::Vector3d centre = c.CenterInWorld() + 1e-3 * e.translation_mm * Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Matrix3d r = AngleAxisToRotation<double>(axis * angle) * c.cam_from_world.rotation;
    c.cam_from_world = Rigid3d(r, -(r * centre));
    const double scale = 1.0 + e.focal_percent / 100.0 * n(rng);
    c.fx *= scale;
    c.fy *= scale;
    c.skew *= scale;
  }
  return out;
}

CeilingLights::CeilingLights(const LightingEffect& e, const Eigen::Vector3d& centre) : e_(e) {
  for (int l = 0; l < e.lights; ++l) {
    const double a = 2 * M_PI * (l + 0.5) / e.lights;
    Light light;
    light.position = Eigen::Vector3d(centre.x() + e.radius_m * std::cos(a), centre.y() + e.radius_m * std::sin(a), e.height_m);
    capture::Camera& c = light.camera;
    c.name = "light" + std::to_string(l);
    c.width = c.height = e.shadow_map_px;
    // Cover a 2.4 m disc on the floor around the centre.
    const Eigen::Vector3d target(centre.x(), centre.y(), 0.8);
    const double dist = (light.position - target).norm();
    c.fx = c.fy = 0.5 * e.shadow_map_px * dist / 1.6;
    c.cx = c.cy = 0.5 * (e.shadow_map_px - 1);
    c.cam_from_world = capture::LookAt(light.position, target, Eigen::Vector3d::UnitY());
    light.depth.Reset(c.width, c.height);
    lights_.push_back(std::move(light));
  }
  // Normalisation: an unoccluded floor point under the centre.
  double k = 0;
  for (const Light& l : lights_) {
    const Eigen::Vector3d d = (l.position - Eigen::Vector3d(centre.x(), centre.y(), 0)).normalized();
    k += std::max(0.0, d.z());
  }
  norm_ = static_cast<float>(k > 0 ? k / lights_.size() : 1.0);
}

void CeilingLights::Update(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces) {
  shadow_lo_ = Eigen::Vector2f::Constant(1e9f);
  shadow_hi_ = Eigen::Vector2f::Constant(-1e9f);
  if (!e_.shadows) return;
  // Where on the floor shadows can fall: every vertex projected from every light onto z = 0.
  for (const Light& l : lights_) {
    const Eigen::Vector3f lp = l.position.cast<float>();
    for (const Eigen::Vector3f& p : vertices) {
      if (p.z() >= lp.z() - 1e-3f) continue;
      const Eigen::Vector3f q = lp + (p - lp) * (lp.z() / (lp.z() - p.z()));
      shadow_lo_ = shadow_lo_.cwiseMin(q.head<2>());
      shadow_hi_ = shadow_hi_.cwiseMax(q.head<2>());
    }
  }
  for (Light& l : lights_) {
    l.depth.Clear();
    l.depth.Draw(l.camera, vertices, faces, false);
  }
}

float CeilingLights::At(const Eigen::Vector3f& point, const Eigen::Vector3f& normal) const { return Factor(point, normal, e_.shadows); }

float CeilingLights::Unoccluded(const Eigen::Vector3f& point, const Eigen::Vector3f& normal) const { return Factor(point, normal, false); }

bool CeilingLights::MayShadow(const Eigen::Vector2f& xy) const {
  return (xy.array() >= shadow_lo_.array()).all() && (xy.array() <= shadow_hi_.array()).all();
}

float CeilingLights::Factor(const Eigen::Vector3f& point, const Eigen::Vector3f& normal, bool shadows) const {
  float sum = 0;
  const Eigen::Vector3d p = point.cast<double>();
  for (const Light& l : lights_) {
    const Eigen::Vector3d d = l.position - p;
    const double dist = d.norm();
    float lambert = static_cast<float>(std::max(0.0, normal.cast<double>().dot(d) / dist));
    if (lambert <= 0) continue;
    if (shadows) {
      Eigen::Vector2d px;
      double z = 0;
      if (l.camera.Project(p, &px, &z) && l.camera.InImage(px)) {
        const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
        const float occ = l.depth.Depth(y * l.camera.width + x, 0);
        // Bias grows with the grazing angle; 2 cm at normal incidence.
        if (occ < z - 0.02 / std::max(0.2f, lambert)) lambert = 0;
      }
    }
    sum += lambert;
  }
  const float direct = sum / static_cast<float>(lights_.size()) / norm_;
  return static_cast<float>(e_.ambient + (1.0 - e_.ambient) * direct);
}

std::vector<Eigen::Vector3f> FloorPoints(const capture::Camera& camera, const Studio& studio) {
  std::vector<Eigen::Vector3f> pts(static_cast<size_t>(camera.width) * camera.height,
                                   Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN()));
  if (!studio.floor) return pts;
  for (int y = 0; y < camera.height; ++y) {
    for (int x = 0; x < camera.width; ++x) {
      const capture::Ray r = camera.RayThrough(Eigen::Vector2d(x, y));
      if (r.direction.z() >= -1e-9) continue;
      const double t = -r.origin.z() / r.direction.z();
      const Eigen::Vector3d p = r.origin + t * r.direction;
      if (studio.platform && (p.head<2>() - studio.platform_center).norm() <= studio.platform_radius_m) continue;
      pts[static_cast<size_t>(y) * camera.width + x] = p.cast<float>();
    }
  }
  return pts;
}

std::vector<uint8_t> ShadowedBackground(const std::vector<uint8_t>& plate, const std::vector<uint8_t>& lit_plate,
                                        const std::vector<Eigen::Vector3f>& floor_points, const CeilingLights& lights) {
  std::vector<uint8_t> out = lit_plate;
  const Eigen::Vector3f up(0, 0, 1);
  for (size_t i = 0; i < floor_points.size(); ++i) {
    const Eigen::Vector3f& p = floor_points[i];
    if (std::isnan(p.x()) || !lights.MayShadow(p.head<2>())) continue;
    const float k = lights.At(p, up);
    for (int c = 0; c < 3; ++c) out[i * 3 + c] = Clamp8(plate[i * 3 + c] * k);
  }
  return out;
}

std::vector<uint8_t> LitPlate(const std::vector<uint8_t>& plate, const std::vector<Eigen::Vector3f>& floor_points, const CeilingLights& lights) {
  std::vector<uint8_t> out = plate;
  const Eigen::Vector3f up(0, 0, 1);
  for (size_t i = 0; i < floor_points.size(); ++i) {
    const Eigen::Vector3f& p = floor_points[i];
    if (std::isnan(p.x())) continue;
    const float k = lights.Unoccluded(p, up);
    for (int c = 0; c < 3; ++c) out[i * 3 + c] = Clamp8(plate[i * 3 + c] * k);
  }
  return out;
}

}  // namespace mmt::synth
