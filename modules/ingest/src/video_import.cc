#include "mmt/ingest/video_import.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <sstream>

#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/version.h"

namespace mmt::ingest {
namespace fs = std::filesystem;
namespace {

cv::VideoCapture OpenVideo(const fs::path& path) {
  if (!fs::exists(path)) throw InputError(path.string(), 0, "", "no such video");
  cv::VideoCapture cap(path.string(), cv::CAP_FFMPEG);
  if (!cap.isOpened()) throw InputError(path.string(), 0, "", "OpenCV (FFmpeg) cannot open it as a video");
  return cap;
}

Image8 RgbOf(const cv::Mat& bgr) {
  Image8 out(bgr.cols, bgr.rows, 3);
  cv::Mat dst(bgr.rows, bgr.cols, CV_8UC3, out.data.data());
  cv::cvtColor(bgr, dst, cv::COLOR_BGR2RGB);
  return out;
}

std::string Fps(double fps) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f fps", fps);
  return b;
}

// The clean plate of camera `name` (video `video`) in `dir`: an image, or the median of a video of
// the empty studio. Empty when there is none.
Image8 FindPlate(const fs::path& dir, const std::string& name, const fs::path& video) {
  for (const std::string& stem : {name, video.stem().string()}) {
    for (const char* ext : {".png", ".jpg", ".jpeg", ".PNG", ".JPG"}) {
      const fs::path f = dir / (stem + ext);
      if (fs::exists(f)) return capture::ReadColorImage(f);
    }
    for (const char* ext : {".mp4", ".avi", ".mov", ".mkv", ".MP4", ".MOV"}) {
      const fs::path f = dir / (stem + ext);
      if (!fs::exists(f)) continue;
      cv::VideoCapture cap = OpenVideo(f);
      std::vector<Image8> frames;
      cv::Mat bgr;
      while (cap.read(bgr)) frames.push_back(RgbOf(bgr));
      if (frames.empty()) throw InputError(f.string(), 0, "", "the clean plate's video has no frames");
      std::vector<const Image8*> sample;
      for (int i : EvenlySpaced(static_cast<int>(frames.size()), SegmentOptions{}.median_frames)) sample.push_back(&frames[i]);
      return MedianBackground(sample);
    }
  }
  return {};
}

// Removes a folder when the import does not finish.
struct Staging {
  fs::path dir;
  bool keep = false;
  ~Staging() {
    if (keep) return;
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};

}  // namespace

VideoInfo ProbeVideo(const fs::path& path) {
  cv::VideoCapture cap = OpenVideo(path);
  VideoInfo info;
  info.path = path;
  info.fps_nominal = cap.get(cv::CAP_PROP_FPS);
  cv::Mat bgr, grey, small, prev;
  while (cap.read(bgr)) {
    if (bgr.empty()) break;
    if (info.frames == 0) {
      info.width = bgr.cols;
      info.height = bgr.rows;
    } else if (bgr.cols != info.width || bgr.rows != info.height) {
      throw InputError(path.string(), 0, "",
                       "frame " + std::to_string(info.frames) + " is " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) + ", the first " +
                           std::to_string(info.width) + "x" + std::to_string(info.height));
    }
    info.times_s.push_back(cap.get(cv::CAP_PROP_POS_MSEC) / 1000.0);
    cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
    const int w = std::min(96, grey.cols);
    const int h = std::max(1, static_cast<int>(std::lround(static_cast<double>(grey.rows) * w / grey.cols)));
    cv::resize(grey, small, cv::Size(w, h), 0, 0, cv::INTER_AREA);
    small.convertTo(small, CV_32F);
    info.motion_energy.push_back(prev.empty() ? 0.0 : cv::mean(cv::abs(small - prev))[0]);
    prev = small.clone();
    ++info.frames;
  }
  if (info.frames == 0) throw InputError(path.string(), 0, "", "the video has no frames (OpenCV decoded none)");
  // Timestamps from the first frame; a container without them gets the nominal rate's.
  const double t0 = info.times_s.front();
  bool monotone = true;
  for (size_t i = 0; i < info.times_s.size(); ++i) {
    info.times_s[i] -= t0;
    if (i > 0 && !(info.times_s[i] > info.times_s[i - 1])) monotone = false;
  }
  if (!monotone || info.frames < 2) {
    const double fps = info.fps_nominal > 0 ? info.fps_nominal : 30.0;
    for (int i = 0; i < info.frames; ++i) info.times_s[i] = i / fps;
  }
  if (info.frames >= 2) {
    std::vector<double> dt;
    for (size_t i = 1; i < info.times_s.size(); ++i) dt.push_back(info.times_s[i] - info.times_s[i - 1]);
    const double med = Median(dt);
    info.fps = 1.0 / med;
    for (double d : dt) info.variable_rate |= std::abs(d - med) > 0.25 * med;
  } else {
    info.fps = info.fps_nominal > 0 ? info.fps_nominal : 30.0;
  }
  return info;
}

int BestLag(const std::vector<double>& a, const std::vector<double>& b, int max_lag, double* score) {
  const int na = static_cast<int>(a.size()), nb = static_cast<int>(b.size());
  const int min_overlap = std::max(4, std::min(na, nb) / 2);
  int best = 0;
  double best_r = -2;
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    // a[j] against b[j + lag], frames from 1 (the first has no difference).
    const int j0 = std::max(1, 1 - lag), j1 = std::min(na, nb - lag);
    const int n = j1 - j0;
    if (n < min_overlap) continue;
    double sa = 0, sb = 0;
    for (int j = j0; j < j1; ++j) {
      sa += a[j];
      sb += b[j + lag];
    }
    const double ma = sa / n, mb = sb / n;
    double sab = 0, saa = 0, sbb = 0;
    for (int j = j0; j < j1; ++j) {
      const double x = a[j] - ma, y = b[j + lag] - mb;
      sab += x * y;
      saa += x * x;
      sbb += y * y;
    }
    const double r = (saa > 0 && sbb > 0) ? sab / std::sqrt(saa * sbb) : 0.0;
    if (r > best_r) {
      best_r = r;
      best = lag;
    }
  }
  if (score) *score = best_r;
  return best;
}

VideoImportResult ImportVideos(const VideoImportOptions& o) {
  const size_t n = o.videos.size();
  if (n == 0) throw InputError("--videos", 0, "", "no videos given");
  if (o.sequence.empty() || o.sequence.find('/') != std::string::npos || o.sequence[0] == '.') {
    throw InputError("--sequence", 0, "", "'" + o.sequence + "' is not a sequence folder's name");
  }
  capture::Rig rig = capture::ReadRig(o.rig);
  if (static_cast<size_t>(rig.size()) != n) {
    throw InputError(
        o.rig.string(), 0, "cameras",
        "has " + std::to_string(rig.size()) + " cameras but --videos gives " + std::to_string(n) + " videos (one per camera, in the rig's order)");
  }
  if (!o.auto_offsets && !o.offsets.empty() && o.offsets.size() != n) {
    throw InputError("--offsets", 0, "", std::to_string(o.offsets.size()) + " offsets for " + std::to_string(n) + " videos");
  }
  if (o.start_s < 0) throw InputError("--start", 0, "", "must not be negative");
  VideoImportResult res;
  for (const auto& c : rig.cameras) res.cameras.push_back(c.name);

  // Pass 1: every video decoded once (sizes, timestamps, motion energy).
  res.videos.resize(n);
  {
    Progress progress("import: reading videos", static_cast<int64_t>(n));
    if (!o.progress) progress.Finish();
    ParallelFor(
        static_cast<int>(n),
        [&](int k) {
          res.videos[k] = ProbeVideo(o.videos[k]);
          if (o.progress) progress.Advance();
        },
        o.threads);
  }
  for (size_t k = 0; k < n; ++k) {
    const VideoInfo& v = res.videos[k];
    capture::Camera& c = rig.cameras[k];
    const bool cropped = v.width <= c.width && v.height <= c.height && c.width - v.width <= 16 && c.height - v.height <= 16;
    if ((v.width != c.width || v.height != c.height) && cropped && o.crop_to_videos) {
      res.notes.push_back(c.name + ": " + std::to_string(c.width) + "x" + std::to_string(c.height) + " in the rig, " + std::to_string(v.width) + "x" +
                          std::to_string(v.height) + " in " + v.path.filename().string() +
                          ": taken as cropped at the right and bottom (pixel coordinates kept)");
      c.width = v.width;
      c.height = v.height;
    }
    if (v.width != c.width || v.height != c.height) {
      const bool turned = v.width == c.height && v.height == c.width;
      throw InputError(v.path.string(), 0, "",
                       "frames are " + std::to_string(v.width) + "x" + std::to_string(v.height) + " but camera " + c.name + " of " + o.rig.string() +
                           " is " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                           (turned    ? " (turned: the rig was calibrated in the other orientation; OpenCV applies the video's rotation tag)"
                            : cropped ? " (an encoder's crop of the right and bottom edge, as H.264 crops 1088 to 1080? --crop-to-videos takes it so)"
                                      : " (the video of another camera, or a calibration at another resolution?)"));
    }
    if (std::abs(v.fps - res.videos[0].fps) > 0.005 * res.videos[0].fps) {
      throw InputError(v.path.string(), 0, "",
                       "runs at " + Fps(v.fps) + " but " + res.videos[0].path.filename().string() + " at " + Fps(res.videos[0].fps) +
                           ": the cameras' frame rates differ (convert the videos to one rate first, e.g. ffmpeg -i IN -r RATE OUT)");
    }
    if (v.variable_rate)
      res.notes.push_back(v.path.filename().string() + ": variable frame rate; frames picked by their timestamps at " + Fps(v.fps));
  }
  res.fps = res.videos[0].fps;

  // Offsets.
  res.offsets.assign(n, 0);
  res.offset_scores.assign(n, 1.0);
  if (o.auto_offsets) {
    int shortest = res.videos[0].frames;
    for (const auto& v : res.videos) shortest = std::min(shortest, v.frames);
    const int max_lag = o.max_offset_frames > 0 ? o.max_offset_frames : std::max(1, shortest / 4);
    std::vector<int> lag(n, 0);
    for (size_t k = 1; k < n; ++k) lag[k] = BestLag(res.videos[0].motion_energy, res.videos[k].motion_energy, max_lag, &res.offset_scores[k]);
    const int lo = *std::min_element(lag.begin(), lag.end());
    for (size_t k = 0; k < n; ++k) res.offsets[k] = lag[k] - lo;
    for (size_t k = 1; k < n; ++k) {
      if (res.offset_scores[k] < 0.3) {
        char b[64];
        std::snprintf(b, sizeof b, "%.2f", res.offset_scores[k]);
        res.notes.push_back(res.cameras[k] + ": its motion energy correlates weakly with " + res.cameras[0] + "'s (" + b + "): check its offset");
      }
    }
  } else if (!o.offsets.empty()) {
    res.offsets = o.offsets;
  }

  // Which decoded frame is frame i of the sequence, per camera; the frames every camera has.
  const double dt = 1.0 / res.fps;
  std::vector<int> available(n, 0);
  auto source_time = [&](size_t k, int i) { return o.start_s + (res.offsets[k] + i) * dt; };
  for (size_t k = 0; k < n; ++k) {
    const auto& t = res.videos[k].times_s;
    if (source_time(k, 0) < -0.5 * dt) {
      throw InputError("--offsets", 0, "", res.cameras[k] + "'s offset " + std::to_string(res.offsets[k]) + " starts before its video's first frame");
    }
    const double last = t.back() + 0.5 * dt;
    const double span = last - source_time(k, 0);
    available[k] = span >= 0 ? static_cast<int>(std::floor(span / dt + 1e-9)) + 1 : 0;  // i = 0 .. floor(span / dt)
  }
  int common = *std::min_element(available.begin(), available.end());
  if (common <= 0) {
    std::string why;
    for (size_t k = 0; k < n; ++k) {
      why += (k ? ", " : "") + res.cameras[k] + " " + std::to_string(res.videos[k].frames) + " frames from offset " + std::to_string(res.offsets[k]);
    }
    throw InputError("--offsets", 0, "", "the offsets and --start leave no frame every camera has (" + why + ")");
  }
  if (o.frames > 0 && o.frames <= common) {
    common = o.frames;
  } else if (o.frames > common) {
    const size_t k = static_cast<size_t>(std::min_element(available.begin(), available.end()) - available.begin());
    res.notes.push_back(res.videos[k].path.filename().string() + " ends early: " + std::to_string(common) + " frames imported, not " +
                        std::to_string(o.frames));
  }
  res.frames = common;
  std::vector<std::vector<int>> source(n);
  for (size_t k = 0; k < n; ++k) {
    const auto& t = res.videos[k].times_s;
    int repeated = 0, skipped = 0, prev = -1;
    for (int i = 0; i < common; ++i) {
      const double want = source_time(k, i);
      const auto it = std::lower_bound(t.begin(), t.end(), want);
      int j = static_cast<int>(it - t.begin());
      if (j >= static_cast<int>(t.size()) || (j > 0 && want - t[j - 1] < t[j] - want)) j = std::max(0, j - 1);
      if (j == prev) ++repeated;
      if (prev >= 0 && j > prev + 1) skipped += j - prev - 1;
      source[k].push_back(j);
      prev = j;
    }
    if (repeated || skipped) {
      res.notes.push_back(res.cameras[k] + ": " + std::to_string(repeated) + " frames repeated and " + std::to_string(skipped) +
                          " skipped to keep the common rate");
    }
  }

  // Clean plates, read before anything is written.
  std::vector<Image8> plates(n);
  if (!o.clean_plate.empty()) {
    if (!fs::is_directory(o.clean_plate)) throw InputError(o.clean_plate.string(), 0, "", "--clean-plate: not a folder");
    for (size_t k = 0; k < n; ++k) {
      plates[k] = FindPlate(o.clean_plate, res.cameras[k], o.videos[k]);
      if (plates[k].empty()) {
        throw InputError(o.clean_plate.string(), 0, "",
                         "no clean plate for camera " + res.cameras[k] + " (" + res.cameras[k] + ".png or " + o.videos[k].stem().string() +
                             ".png, .jpg or a video of the empty studio)");
      }
      if (plates[k].width != rig.cameras[k].width || plates[k].height != rig.cameras[k].height) {
        throw InputError(o.clean_plate.string(), 0, "",
                         "the clean plate of " + res.cameras[k] + " is " + std::to_string(plates[k].width) + "x" + std::to_string(plates[k].height) +
                             ", its video's frames " + std::to_string(rig.cameras[k].width) + "x" + std::to_string(rig.cameras[k].height));
      }
    }
  }

  // Pass 2: the frames written into a staging capture folder, segmented there, then moved in.
  fs::create_directories(o.out);
  Staging staging{o.out / (".import-" + o.sequence + ".partial")};
  fs::remove_all(staging.dir);
  fs::create_directories(staging.dir);
  capture::WriteRig(rig, capture::RigPath(staging.dir));
  {
    Progress progress("import " + o.sequence, static_cast<int64_t>(n) * common);
    if (!o.progress) progress.Finish();
    ParallelFor(
        static_cast<int>(n),
        [&](int ki) {
          const size_t k = static_cast<size_t>(ki);
          cv::VideoCapture cap = OpenVideo(o.videos[k]);
          cv::Mat bgr;
          int j = -1;
          Image8 rgb;
          for (int i = 0; i < common; ++i) {
            while (j < source[k][i]) {
              if (!cap.read(bgr) || bgr.empty())
                throw Error(o.videos[k].string() + ": decoding stopped at frame " + std::to_string(j + 1) + " (read before)");
              ++j;
              if (j == source[k][i]) rgb = RgbOf(bgr);
            }
            capture::WriteImagePng(rgb, capture::ColorPath(staging.dir, o.sequence, res.cameras[k], i));
            if (o.progress) progress.Advance();
          }
          if (!plates[k].empty()) capture::WriteImagePng(plates[k], staging.dir / "background" / o.sequence / (res.cameras[k] + ".png"));
        },
        o.threads);
  }
  nlohmann::ordered_json info;
  info["subject"] = o.out.filename().string();
  info["fps"] = res.fps;
  info["cameras"] = static_cast<int>(n);
  info["sequences"] = nlohmann::ordered_json::array({{{"name", o.sequence}, {"frames", common}}});
  WriteFileAtomic(staging.dir / "capture.json", info.dump(2) + "\n");
  // Masks: the capture folder has them for every frame (docs/formats.md); `mmt segment` redoes them.
  SegmentSequenceOptions so;
  so.segment = o.segment;
  so.segment.method = o.clean_plate.empty() ? SegmentMethod::kMedian : SegmentMethod::kCleanPlate;
  so.threads = o.threads;
  so.progress = o.progress;
  const SegmentSequenceResult seg = SegmentSequence(staging.dir, o.sequence, so);
  res.segment_method = seg.method;
  for (const auto& note : seg.notes) res.notes.push_back(note);

  // capture.json of the folder: its other sequences kept, this one replaced, the source recorded.
  nlohmann::ordered_json merged;
  const fs::path info_file = o.out / "capture.json";
  if (fs::exists(info_file)) {
    std::ifstream in(info_file);
    std::stringstream text;
    text << in.rdbuf();
    (void)capture::ParseCaptureInfo(text.str(), info_file.string());  // a damaged one is an error, not overwritten
    merged = nlohmann::ordered_json::parse(text.str());
    const capture::Rig old = fs::exists(capture::RigPath(o.out)) ? capture::ReadRig(capture::RigPath(o.out)) : rig;
    bool same = old.size() == rig.size();
    for (int k = 0; same && k < rig.size(); ++k) same = old.cameras[k].name == rig.cameras[k].name;
    if (!same)
      throw InputError(capture::RigPath(o.out).string(), 0, "cameras",
                       "the folder's rig has other cameras than " + o.rig.string() + ": import into a new folder");
  } else {
    merged = info;
    merged["sequences"] = nlohmann::ordered_json::array();
  }
  merged["fps"] = res.fps;
  merged["cameras"] = static_cast<int>(n);
  nlohmann::ordered_json seqs = nlohmann::ordered_json::array();
  for (const auto& s : merged["sequences"])
    if (s.value("name", "") != o.sequence) seqs.push_back(s);
  seqs.push_back({{"name", o.sequence}, {"frames", common}});
  merged["sequences"] = seqs;
  nlohmann::ordered_json src;
  src["videos"] = nlohmann::ordered_json::array();
  for (size_t k = 0; k < n; ++k) {
    const VideoInfo& v = res.videos[k];
    src["videos"].push_back({{"camera", res.cameras[k]},
                             {"file", fs::absolute(v.path).lexically_normal().string()},
                             {"frames", v.frames},
                             {"fps", v.fps},
                             {"fps_container", v.fps_nominal},
                             {"variable_rate", v.variable_rate},
                             {"offset_frames", res.offsets[k]},
                             {"first_frame", source[k].front()}});
  }
  src["offsets"] = res.offsets;
  src["offsets_from"] = o.auto_offsets ? "motion energy cross-correlation" : (o.offsets.empty() ? "none (all 0)" : "--offsets");
  if (o.auto_offsets) src["offset_scores"] = res.offset_scores;
  src["start_s"] = o.start_s;
  src["segmentation"] = res.segment_method;
  src["imported_by"] = "mmt import video " + VersionString();
  if (!merged.contains("sources") || !merged["sources"].is_object()) merged["sources"] = nlohmann::ordered_json::object();
  merged["sources"][o.sequence] = src;

  // Move in: the sequence (and its plates) replaced whole, then the rig and capture.json.
  const fs::path seq_dir = capture::SequenceDir(o.out, o.sequence);
  fs::remove_all(seq_dir);
  fs::create_directories(seq_dir.parent_path());
  fs::rename(capture::SequenceDir(staging.dir, o.sequence), seq_dir);
  if (!o.clean_plate.empty()) {
    const fs::path bg = o.out / "background" / o.sequence;
    fs::remove_all(bg);
    fs::create_directories(bg.parent_path());
    fs::rename(staging.dir / "background" / o.sequence, bg);
  }
  capture::WriteRig(rig, capture::RigPath(o.out));
  WriteFileAtomic(info_file, merged.dump(2) + "\n");
  return res;
}

}  // namespace mmt::ingest
