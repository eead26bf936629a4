#include "mmt/ingest/segment.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/background_segm.hpp>
#include <sstream>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"

namespace mmt::ingest {
namespace fs = std::filesystem;
namespace {

cv::Mat Wrap(const Image8& im) { return cv::Mat(im.height, im.width, im.channels == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(im.data.data())); }

Image8 FromMat(const cv::Mat& m) {
  Image8 out(m.cols, m.rows, m.channels());
  cv::Mat dst(m.rows, m.cols, m.type(), out.data.data());
  m.copyTo(dst);
  return out;
}

cv::Mat Disc(int r) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)); }

void CheckRgb(const Image8& im, const char* what) {
  if (im.channels != 3 || im.empty()) throw Error(std::string("segmentation: the ") + what + " is not an RGB image");
}

}  // namespace

const std::vector<SegmentMethodInfo>& SegmentMethods() {
  static const std::vector<SegmentMethodInfo> methods = {
      {SegmentMethod::kCleanPlate, "clean_plate",
       "against a clean plate of each camera (background/<sequence>/<camera>.png): colour distance, hysteresis"},
      {SegmentMethod::kMedian, "median", "against the per-pixel median of frames sampled over the sequence (no clean plate needed)"},
      {SegmentMethod::kMog2, "mog2", "OpenCV's mixture of Gaussians (MOG2) learned over the sequence, shadows as background"},
      {SegmentMethod::kKnn, "knn", "OpenCV's k-nearest-neighbours model (KNN) learned over the sequence, shadows as background"},
  };
  return methods;
}

std::string SegmentMethodList() {
  std::string s;
  const auto& m = SegmentMethods();
  for (size_t i = 0; i < m.size(); ++i) s += (i == 0 ? "" : i + 1 == m.size() ? " or " : ", ") + std::string(m[i].name);
  return s;
}

SegmentMethod ParseSegmentMethod(std::string_view name, const std::string& option) {
  for (const auto& m : SegmentMethods())
    if (m.name == name) return m.method;
  throw InputError(option, 0, "", "'" + std::string(name) + "' is not a segmentation method (" + SegmentMethodList() + ")");
}

std::string_view SegmentMethodName(SegmentMethod method) {
  for (const auto& m : SegmentMethods())
    if (m.method == method) return m.name;
  return "?";
}

ImageF ColorDistance(const Image8& image, const Image8& background, const ColorDistanceOptions& o) {
  CheckRgb(image, "image");
  CheckRgb(background, "background");
  if (image.width != background.width || image.height != background.height) {
    throw Error("segmentation: the image is " + std::to_string(image.width) + "x" + std::to_string(image.height) + ", its background " +
                std::to_string(background.width) + "x" + std::to_string(background.height));
  }
  if (!(o.noise_sigma > 0)) throw Error("segmentation: noise_sigma must be positive");
  ImageF out(image.width, image.height, 1, 0.0f);
  const double sigma = o.noise_sigma;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  for (size_t p = 0; p < n; ++p) {
    const uint8_t* i = &image.data[3 * p];
    const uint8_t* b = &background.data[3 * p];
    const double ir = i[0], ig = i[1], ib = i[2], br = b[0], bg = b[1], bb = b[2];
    const double dr = ir - br, dg = ig - bg, db = ib - bb;
    const double diff = std::sqrt(dr * dr + dg * dg + db * db);
    // Within the noise of three channels: background whatever the ratios say.
    const double plain = diff / (sigma * std::sqrt(3.0));
    const double b2 = br * br + bg * bg + bb * bb;
    double d;
    if (b2 < 9 * sigma * sigma) {
      d = plain;  // a background as dark as the noise has no colour to compare with
    } else {
      const double bn = std::sqrt(b2);
      const double a = (ir * br + ig * bg + ib * bb) / b2;
      const double cr = ir - a * br, cg = ig - a * bg, cb = ib - a * bb;
      const double chroma = std::sqrt(cr * cr + cg * cg + cb * cb) / (sigma * std::sqrt(2.0) + o.gain_share * bn);
      double bright = 0;
      if (a < o.shadow_min) bright = (o.shadow_min - a) * bn / sigma;
      if (a > o.highlight_max) bright = (a - o.highlight_max) * bn / sigma;
      d = std::min(plain, std::max(chroma, bright));
    }
    out.data[p] = static_cast<float>(d);
  }
  return out;
}

Image8 Hysteresis(const ImageF& distance, double low, double high) {
  const int w = distance.width, h = distance.height;
  cv::Mat weak(h, w, CV_8UC1), strong(h, w, CV_8UC1);
  for (size_t p = 0; p < distance.data.size(); ++p) {
    weak.data[p] = distance.data[p] > low ? 255 : 0;
    strong.data[p] = distance.data[p] > high ? 255 : 0;
  }
  cv::Mat labels;
  const int n = cv::connectedComponents(weak, labels, 8, CV_32S);
  std::vector<uint8_t> keep(n, 0);
  for (size_t p = 0; p < distance.data.size(); ++p)
    if (strong.data[p]) keep[reinterpret_cast<const int*>(labels.data)[p]] = 1;
  Image8 out(w, h, 1, 0);
  for (size_t p = 0; p < distance.data.size(); ++p) {
    const int l = reinterpret_cast<const int*>(labels.data)[p];
    out.data[p] = (l > 0 && keep[l]) ? 255 : 0;
  }
  return out;
}

Image8 CleanMask(const Image8& mask, const SegmentOptions& o, const Image8* roi) {
  cv::Mat m = Wrap(mask).clone();
  if (roi && !roi->empty()) {
    if (roi->width != mask.width || roi->height != mask.height) throw Error("segmentation: the region of interest's size differs from the image's");
    m &= Wrap(*roi);
  }
  const double scale = mask.width / 640.0;
  const int open_r = static_cast<int>(std::lround(o.open_px * scale));
  const int close_r = static_cast<int>(std::lround(o.close_px * scale));
  if (open_r > 0) cv::morphologyEx(m, m, cv::MORPH_OPEN, Disc(open_r));
  if (close_r > 0) cv::morphologyEx(m, m, cv::MORPH_CLOSE, Disc(close_r));
  cv::Mat labels, stats, centroids;
  // Specks first: components under `speck_share` of the image (what survives the opening of noise
  // and texture), which grouping would otherwise join into blobs.
  {
    const int n = cv::connectedComponentsWithStats(m, labels, stats, centroids, 8, CV_32S);
    const double speck = o.speck_share * static_cast<double>(mask.width) * mask.height;
    std::vector<uint8_t> drop(n, 0);
    for (int l = 1; l < n; ++l) drop[l] = stats.at<int>(l, cv::CC_STAT_AREA) < speck;
    for (size_t p = 0; p < m.total(); ++p)
      if (drop[reinterpret_cast<const int*>(labels.data)[p]]) m.data[p] = 0;
  }
  // Components of the mask dilated by the grouping radius: a forearm cut from the torso by a
  // stripe of the shirt that matches the wall is one body with it.
  const int group_r = static_cast<int>(std::lround(o.group_px * scale));
  cv::Mat grouped;  // its own buffer: m stays as it is
  if (group_r > 0) {
    cv::dilate(m, grouped, Disc(group_r));
  } else {
    grouped = m;
  }
  const int n = cv::connectedComponentsWithStats(grouped, labels, stats, centroids, 8, CV_32S);
  std::vector<std::pair<int, int>> areas;  // (area, label)
  for (int l = 1; l < n; ++l) areas.emplace_back(stats.at<int>(l, cv::CC_STAT_AREA), l);
  std::sort(areas.begin(), areas.end(), std::greater<>());
  std::vector<uint8_t> keep(n, 0);
  for (size_t r = 0; r < areas.size() && static_cast<int>(r) < o.max_components; ++r) {
    if (areas[r].first < o.min_component_share * areas[0].first) break;
    keep[areas[r].second] = 1;
  }
  Image8 out(mask.width, mask.height, 1, 0);
  for (size_t p = 0; p < out.data.size(); ++p) out.data[p] = m.data[p] && keep[reinterpret_cast<const int*>(labels.data)[p]] ? 255 : 0;
  if (o.fill_holes_share > 0) {
    // Holes: background components that do not touch the image's border.
    cv::Mat bg = Wrap(out) == 0, hl, hs, hc;
    const int nh = cv::connectedComponentsWithStats(bg, hl, hs, hc, 4, CV_32S);
    const double limit = o.fill_holes_share * static_cast<double>(mask.width) * mask.height;
    std::vector<uint8_t> fill(nh, 0);
    for (int l = 1; l < nh; ++l) {
      const int x = hs.at<int>(l, cv::CC_STAT_LEFT), y = hs.at<int>(l, cv::CC_STAT_TOP);
      const int w = hs.at<int>(l, cv::CC_STAT_WIDTH), h = hs.at<int>(l, cv::CC_STAT_HEIGHT);
      const bool border = x == 0 || y == 0 || x + w == mask.width || y + h == mask.height;
      fill[l] = !border && hs.at<int>(l, cv::CC_STAT_AREA) < limit;
    }
    for (size_t p = 0; p < out.data.size(); ++p)
      if (fill[reinterpret_cast<const int*>(hl.data)[p]]) out.data[p] = 255;
  }
  return out;
}

Image8 SegmentAgainst(const Image8& image, const Image8& background, const SegmentOptions& o, const Image8* roi) {
  const ImageF d = ColorDistance(image, background, o.distance);
  return CleanMask(Hysteresis(d, o.distance.low, o.distance.high), o, roi);
}

Image8 MedianBackground(const std::vector<const Image8*>& frames, int threads) {
  if (frames.empty()) throw Error("median background: no frames");
  const Image8& first = *frames[0];
  for (const Image8* f : frames) {
    if (f->width != first.width || f->height != first.height || f->channels != first.channels)
      throw Error("median background: frames of different sizes");
  }
  Image8 out(first.width, first.height, first.channels);
  const int rows = first.height;
  const size_t row = static_cast<size_t>(first.width) * first.channels;
  ParallelFor(
      rows,
      [&](int y) {
        std::vector<uint8_t> v(frames.size());
        for (size_t x = 0; x < row; ++x) {
          const size_t p = static_cast<size_t>(y) * row + x;
          for (size_t k = 0; k < frames.size(); ++k) v[k] = frames[k]->data[p];
          std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
          out.data[p] = v[v.size() / 2];
        }
      },
      threads);
  return out;
}

struct LearnedBackground::Impl {
  cv::Ptr<cv::BackgroundSubtractor> model;
  SegmentOptions options;
};

LearnedBackground::LearnedBackground(SegmentMethod method, int history, const SegmentOptions& options) : impl_(new Impl) {
  impl_->options = options;
  history = std::max(history, 2);
  if (method == SegmentMethod::kMog2) {
    auto mog2 = cv::createBackgroundSubtractorMOG2(history, options.learned_threshold, true);
    // OpenCV's 0.9 takes every colour a pixel shows a tenth of the time as background: learned over
    // a whole sequence, a subject who stands a while in one place becomes background. 0.6: the
    // colours of the pixel's majority only.
    mog2->setBackgroundRatio(0.6);
    impl_->model = mog2;
  } else if (method == SegmentMethod::kKnn) {
    // KNN's threshold is a squared distance in levels (OpenCV's default 400: 20 levels); the
    // option's 16 is MOG2's squared Mahalanobis distance, scaled here by KNN's default ratio.
    impl_->model = cv::createBackgroundSubtractorKNN(history, options.learned_threshold * 25.0, true);
  } else {
    delete impl_;
    throw Error("LearnedBackground: method must be mog2 or knn");
  }
}

LearnedBackground::~LearnedBackground() { delete impl_; }

void LearnedBackground::Learn(const Image8& rgb) {
  CheckRgb(rgb, "image");
  cv::Mat bgr, fg;
  cv::cvtColor(Wrap(rgb), bgr, cv::COLOR_RGB2BGR);
  impl_->model->apply(bgr, fg, -1);
}

Image8 LearnedBackground::Classify(const Image8& rgb, const Image8* roi) {
  CheckRgb(rgb, "image");
  cv::Mat bgr, fg;
  cv::cvtColor(Wrap(rgb), bgr, cv::COLOR_RGB2BGR);
  impl_->model->apply(bgr, fg, 0.0);
  cv::threshold(fg, fg, 200, 255, cv::THRESH_BINARY);  // 127: shadow
  return CleanMask(FromMat(fg), impl_->options, roi);
}

double MaskIou(const Image8& a, const Image8& b) {
  if (a.width != b.width || a.height != b.height) throw Error("mask IoU: masks of different sizes");
  size_t inter = 0, uni = 0;
  for (size_t p = 0; p < a.data.size(); ++p) {
    const bool x = a.data[p] != 0, y = b.data[p] != 0;
    inter += x && y;
    uni += x || y;
  }
  return uni == 0 ? 1.0 : static_cast<double>(inter) / static_cast<double>(uni);
}

std::vector<int> EvenlySpaced(int frames, int count) {
  const int m = std::clamp(count, 1, std::max(frames, 1));
  std::vector<int> out;
  for (int i = 0; i < m; ++i) out.push_back(m == 1 ? 0 : static_cast<int>(std::lround(i * (frames - 1.0) / (m - 1.0))));
  return out;
}

void SegmentCamera(int frames, int classified, const std::function<const Image8&(int)>& frame, const Image8* plate, const SegmentOptions& o,
                   const Image8* roi, const std::function<void(int, const Image8&)>& emit, const std::function<void()>& learned) {
  if (o.method == SegmentMethod::kMog2 || o.method == SegmentMethod::kKnn) {
    LearnedBackground model(o.method, frames, o);
    for (int f = 0; f < frames; ++f) {
      model.Learn(frame(f));
      if (learned) learned();
    }
    for (int f = 0; f < classified; ++f) emit(f, model.Classify(frame(f), roi));
    return;
  }
  Image8 background;
  if (o.method == SegmentMethod::kMedian) {
    std::vector<Image8> samples;
    for (int f : EvenlySpaced(frames, o.median_frames)) samples.push_back(frame(f));
    std::vector<const Image8*> ptr;
    for (const auto& s : samples) ptr.push_back(&s);
    background = MedianBackground(ptr, 1);  // callers run cameras in parallel
  } else if (!plate || plate->empty()) {
    throw Error("segmentation: clean_plate needs a clean plate");
  }
  const Image8& against = o.method == SegmentMethod::kMedian ? background : *plate;
  for (int f = 0; f < classified; ++f) emit(f, SegmentAgainst(frame(f), against, o, roi));
}

fs::path DefaultPlatesDir(const fs::path& capture, const std::string& sequence) {
  const fs::path own = capture / "background" / sequence;
  if (fs::is_directory(own)) return own;
  return capture / "background" / (sequence == "turntable" ? "turntable" : "studio");
}

std::vector<Image8> ReadRoi(const fs::path& file, const std::vector<std::string>& cameras, const std::vector<std::pair<int, int>>& sizes) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string(), 0, "", "cannot open the region of interest");
  std::stringstream text;
  text << in.rdbuf();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), 0, "", std::string("not JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError(file.string(), 0, "", "expected {\"<camera>\": [[[x, y], ...], ...]}: polygons per camera, pixels");
  std::vector<Image8> out(cameras.size());
  for (const auto& [name, polys] : j.items()) {
    const auto it = std::find(cameras.begin(), cameras.end(), name);
    if (it == cameras.end()) throw InputError(file.string(), 0, name, "not a camera of the rig");
    const size_t k = static_cast<size_t>(it - cameras.begin());
    if (!polys.is_array() || polys.empty()) throw InputError(file.string(), 0, name, "expected a list of polygons, each a list of [x, y]");
    std::vector<std::vector<cv::Point>> contours;
    for (const auto& poly : polys) {
      if (!poly.is_array() || poly.size() < 3) throw InputError(file.string(), 0, name, "a polygon needs at least three [x, y] points");
      std::vector<cv::Point> c;
      for (const auto& p : poly) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          throw InputError(file.string(), 0, name, "a point is not [x, y]");
        const double x = p[0].get<double>(), y = p[1].get<double>();
        if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1e6 || std::abs(y) > 1e6)
          throw InputError(file.string(), 0, name, "a point is not a pixel");
        c.emplace_back(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
      }
      contours.push_back(std::move(c));
    }
    cv::Mat m = cv::Mat::zeros(sizes[k].second, sizes[k].first, CV_8UC1);
    cv::fillPoly(m, contours, cv::Scalar(255));
    out[k] = FromMat(m);
  }
  return out;
}

SegmentSequenceResult SegmentSequence(const fs::path& capture_dir, const std::string& sequence, const SegmentSequenceOptions& o) {
  Timer timer;
  const capture::CaptureFolder cap(capture_dir);
  const capture::SequenceInfo& seq = cap.Sequence(sequence);
  const capture::Rig& rig = cap.rig();
  const SegmentMethod method = o.segment.method;
  SegmentSequenceResult res;
  res.method = std::string(SegmentMethodName(method));
  if (seq.frames < 1) throw InputError((capture_dir / "capture.json").string(), 0, "sequences", sequence + " has no frames to segment");
  std::vector<std::string> names;
  std::vector<std::pair<int, int>> sizes;
  for (const auto& c : rig.cameras) {
    names.push_back(c.name);
    sizes.emplace_back(c.width, c.height);
  }
  std::vector<Image8> roi(names.size());
  if (!o.roi.empty()) roi = ReadRoi(o.roi, names, sizes);
  // Clean plates are read (and their sizes checked) before any mask is written.
  std::vector<Image8> plates(names.size());
  if (method == SegmentMethod::kCleanPlate) {
    const fs::path dir = o.plates.empty() ? DefaultPlatesDir(capture_dir, sequence) : o.plates;
    for (size_t k = 0; k < names.size(); ++k) {
      const fs::path f = dir / (names[k] + ".png");
      if (!fs::exists(f)) {
        throw InputError(f.string(), 0, "",
                         "no clean plate for camera " + names[k] + " (give --plates DIR, or a method that learns the background: median, mog2, knn)");
      }
      plates[k] = capture::ReadColorImage(f);
      if (plates[k].width != sizes[k].first || plates[k].height != sizes[k].second) {
        throw InputError(f.string(), 0, "",
                         "the clean plate is " + std::to_string(plates[k].width) + "x" + std::to_string(plates[k].height) + ", camera " + names[k] +
                             "'s images " + std::to_string(sizes[k].first) + "x" + std::to_string(sizes[k].second));
      }
    }
  }
  const bool learned = method == SegmentMethod::kMog2 || method == SegmentMethod::kKnn;  // frames read twice
  Progress progress("segment " + sequence + " (" + res.method + ")", static_cast<int64_t>(names.size()) * seq.frames * (learned ? 2 : 1));
  if (!o.progress) progress.Finish();
  res.cameras = names;
  res.foreground_share.assign(names.size(), 0.0);
  auto load = [&](size_t k, int f) { return capture::ReadColorImage(capture::ColorPath(capture_dir, sequence, names[k], f)); };
  ParallelFor(
      static_cast<int>(names.size()),
      [&](int ki) {
        const size_t k = static_cast<size_t>(ki);
        const Image8* r = roi[k].empty() ? nullptr : &roi[k];
        double share = 0;
        auto emit = [&](int f, const Image8& mask) {
          capture::WriteImagePng(mask, capture::MaskPath(capture_dir, sequence, names[k], f));
          size_t fg = 0;
          for (uint8_t v : mask.data) fg += v != 0;
          share += static_cast<double>(fg) / static_cast<double>(mask.data.size());
          if (o.progress) progress.Advance();
        };
        Image8 current;
        auto frame = [&](int f) -> const Image8& { return current = load(k, f); };
        SegmentCamera(seq.frames, seq.frames, frame, &plates[k], o.segment, r, emit, [&] {
          if (o.progress) progress.Advance();
        });
        res.foreground_share[k] = share / seq.frames;
      },
      o.threads);
  progress.Finish();
  res.views = static_cast<int>(names.size()) * seq.frames;
  for (size_t k = 0; k < names.size(); ++k) {
    if (res.foreground_share[k] == 0) res.notes.push_back("camera " + names[k] + ": no foreground in any frame");
    if (res.foreground_share[k] > 0.6)
      res.notes.push_back("camera " + names[k] + ": " + std::to_string(static_cast<int>(100 * res.foreground_share[k])) +
                          " % of its image is foreground (background model wrong?)");
  }
  nlohmann::ordered_json rec;
  rec["method"] = res.method;
  const SegmentOptions& s = o.segment;
  rec["settings"] = {{"noise_sigma", s.distance.noise_sigma},
                     {"gain_share", s.distance.gain_share},
                     {"low", s.distance.low},
                     {"high", s.distance.high},
                     {"shadow_min", s.distance.shadow_min},
                     {"highlight_max", s.distance.highlight_max},
                     {"open_px", s.open_px},
                     {"close_px", s.close_px},
                     {"fill_holes_share", s.fill_holes_share},
                     {"group_px", s.group_px},
                     {"speck_share", s.speck_share},
                     {"max_components", s.max_components},
                     {"min_component_share", s.min_component_share},
                     {"median_frames", s.median_frames},
                     {"learned_threshold", s.learned_threshold}};
  if (!o.roi.empty()) rec["roi"] = o.roi.string();
  rec["foreground_share"] = nlohmann::ordered_json::object();
  for (size_t k = 0; k < names.size(); ++k) rec["foreground_share"][names[k]] = res.foreground_share[k];
  rec["generated_by"] = "mmt segment " + VersionString();
  WriteFileAtomic(capture::SequenceDir(capture_dir, sequence) / "segment.json", rec.dump(2) + "\n");
  res.ms = timer.ElapsedMs();
  return res;
}

}  // namespace mmt::ingest
