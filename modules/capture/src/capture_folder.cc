#include "mmt/capture/capture_folder.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "mmt/capture/layout.h"
#include "mmt/capture/png.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace fs = std::filesystem;

// PNG (every capture folder's format) through libpng, so a damaged file is one error line; other
// formats through OpenCV.
Image8 ReadColorImage(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) ThrowInputError(path.string(), 0, "", "no such image");
  if (fs::is_directory(path, ec)) ThrowInputError(path.string(), 0, "", "is a folder, not an image");
  if (LooksLikePng(path)) return ReadPng(path, 3);
  cv::Mat bgr = cv::imread(path.string(), cv::IMREAD_COLOR);
  if (bgr.empty()) ThrowInputError(path.string(), 0, "", "cannot be decoded as an image");
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  Image8 img(rgb.cols, rgb.rows, 3);
  std::memcpy(img.data.data(), rgb.data, img.data.size());
  return img;
}

void WriteImagePng(const Image8& image, const fs::path& path) {
  if (image.data.size() != static_cast<size_t>(image.width) * image.height * image.channels)
    throw Error(path.string() + ": image to write has an inconsistent size");
  WritePng(path, image.width, image.height, image.channels, image.data.data());
}

Image8 ReadMaskImage(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) ThrowInputError(path.string(), 0, "", "no such mask");
  if (fs::is_directory(path, ec)) ThrowInputError(path.string(), 0, "", "is a folder, not a mask");
  if (LooksLikePng(path)) return DecodeMaskPng(ReadTextFile(path), path.string());
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (m.empty()) ThrowInputError(path.string(), 0, "", "cannot be decoded as an image");
  Image8 img(m.cols, m.rows, 1);
  for (int y = 0; y < m.rows; ++y) {
    const uint8_t* row = m.ptr<uint8_t>(y);
    for (int x = 0; x < m.cols; ++x) img.at(x, y) = row[x] > 127 ? 255 : 0;
  }
  return img;
}

namespace {

// The rig of a capture folder; a folder that is not there is named as such, not as its missing rig.
Rig ReadCaptureRig(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowInputError(dir.string(), 0, "", fs::exists(dir, ec) ? "not a folder" : "no such capture folder");
  return ReadRig(RigPath(dir));
}

// Every camera folder of a sequence is one of the rig's, and every camera of the rig has one: a rig
// with fewer cameras than the images (or more) is a contradiction, not something to guess around.
void CheckCameraFolders(const fs::path& dir, const Rig& rig, const std::string& sequence) {
  const fs::path seq = SequenceDir(dir, sequence);
  std::error_code ec;
  if (!fs::is_directory(seq, ec)) return;  // named when one of its frames is asked for
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(seq, ec)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  const std::string rig_says = "the rig " + RigPath(dir).string() + " has " + std::to_string(rig.size()) + " cameras";
  for (const std::string& n : names) {
    bool known = false;
    for (const Camera& c : rig.cameras) known = known || c.name == n;
    if (!known)
      ThrowInputError((seq / n).string(), 0, "",
                      "a camera folder of no camera of the rig (" + rig_says + ", " + std::to_string(names.size()) + " camera folders are here)");
  }
  for (const Camera& c : rig.cameras) {
    if (!std::binary_search(names.begin(), names.end(), c.name))
      ThrowInputError((seq / c.name).string(), 0, "", "no images of rig camera '" + c.name + "' (" + rig_says + ")");
  }
}

}  // namespace

CaptureInfo ParseCaptureInfo(std::string_view text, const std::string& file) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based, where parsing stopped: a truncated file stops past its end.
    const bool cut = e.byte >= text.size();
    ThrowInputError(file, LineOfOffset(text, e.byte ? e.byte - 1 : 0), "",
                    std::string(cut ? "not valid JSON: it ends too early (truncated?)" : "not valid JSON") +
                        "; write it again with the tool that made it (mmt synth, mmt import)");
  } catch (const nlohmann::json::exception& e) {  // a number beyond double's range (found by fuzz_capture_json)
    ThrowInputError(file, 0, "", std::string("not valid JSON: ") + (e.id == 406 ? "a number too large" : "a malformed value"));
  }
  if (!j.is_object()) ThrowInputError(file, 0, "", "not a JSON object of the capture's subject, cameras and sequences (docs/formats.md)");
  CaptureInfo info;
  if (!j.contains("sequences") || !j["sequences"].is_array()) ThrowInputError(file, 0, "sequences", "missing or not a list of {name, frames}");
  for (const auto& s : j["sequences"]) {
    if (!s.is_object() || !s.contains("name") || !s.contains("frames") || !s["name"].is_string() || !s["frames"].is_number_integer()) {
      ThrowInputError(file, 0, "sequences", "each entry needs a name and a frame count");
    }
    const std::string name = s["name"].get<std::string>();
    const long long frames = s["frames"].get<long long>();
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..") {
      ThrowInputError(file, 0, "sequences", "'" + Excerpt(name) + "' is not a sequence folder's name");
    }
    if (frames < 0 || frames > 100000000) ThrowInputError(file, 0, "sequences", Excerpt(name) + ": " + std::to_string(frames) + " frames");
    for (const SequenceInfo& other : info.sequences)
      if (other.name == name) ThrowInputError(file, 0, "sequences", "'" + Excerpt(name) + "' listed twice");
    info.sequences.push_back({name, static_cast<int>(frames)});
  }
  if (j.contains("subject")) {
    if (!j["subject"].is_string() || j["subject"].get<std::string>().empty()) ThrowInputError(file, 0, "subject", "must be a non-empty string");
    info.subject = j["subject"].get<std::string>();
  }
  if (j.contains("fps")) {
    if (!j["fps"].is_number() || !(j["fps"].get<double>() > 0) || !std::isfinite(j["fps"].get<double>())) {
      ThrowInputError(file, 0, "fps", "must be a positive number");
    }
    info.fps = j["fps"].get<double>();
  }
  if (j.contains("volume")) {
    const auto& v = j["volume"];
    auto corner = [&](const char* key, Eigen::Vector3d* out) {
      if (!v.is_object() || !v.contains(key) || !v[key].is_array() || v[key].size() != 3) {
        ThrowInputError(file, 0, std::string("volume.") + key, "needs three numbers (metres)");
      }
      for (int k = 0; k < 3; ++k) {
        if (!v[key][k].is_number() || !std::isfinite(v[key][k].get<double>()))
          ThrowInputError(file, 0, std::string("volume.") + key, "needs three numbers (metres)");
        (*out)[k] = v[key][k].get<double>();
      }
    };
    corner("min", &info.volume_min);
    corner("max", &info.volume_max);
    if (!(info.volume_max.array() > info.volume_min.array()).all()) ThrowInputError(file, 0, "volume", "max must exceed min on every axis");
    info.has_volume = true;
  }
  if (j.contains("cameras")) {
    if (!j["cameras"].is_number_integer() || j["cameras"].get<long long>() < 1 || j["cameras"].get<long long>() > 100000) {
      ThrowInputError(file, 0, "cameras", "must be a number of cameras");
    }
    info.cameras = static_cast<int>(j["cameras"].get<long long>());
  }
  return info;
}

void CaptureFolder::ReplaceRig(const Rig& rig) {
  if (rig.size() != rig_.size())
    throw Error(dir_.string() + ": a rig of " + std::to_string(rig.size()) + " cameras for a capture of " + std::to_string(rig_.size()));
  for (int k = 0; k < rig.size(); ++k) {
    if (rig[k].name != rig_[k].name || rig[k].width != rig_[k].width || rig[k].height != rig_[k].height)
      throw Error(dir_.string() + ": camera " + std::to_string(k) + " of the replacement rig is " + rig[k].name + " " + std::to_string(rig[k].width) +
                  "x" + std::to_string(rig[k].height) + ", the capture's " + rig_[k].name + " " + std::to_string(rig_[k].width) + "x" +
                  std::to_string(rig_[k].height));
  }
  rig.Check();
  rig_ = rig;
}

CaptureFolder::CaptureFolder(const fs::path& dir) : dir_(dir), rig_(ReadCaptureRig(dir)) {
  std::error_code ec;
  const fs::path info_file = dir / "capture.json";
  if (fs::exists(info_file, ec)) {
    const CaptureInfo info = ParseCaptureInfo(ReadTextFile(info_file), info_file.string());
    sequences_ = info.sequences;
    subject_ = info.subject;
    fps_ = info.fps;
    has_volume_ = info.has_volume;
    volume_min_ = info.volume_min;
    volume_max_ = info.volume_max;
    if (info.cameras > 0 && info.cameras != rig_.size()) {
      ThrowInputError(info_file.string(), 0, "cameras",
                      "says " + std::to_string(info.cameras) + " cameras, the rig " + RigPath(dir).string() + " has " + std::to_string(rig_.size()));
    }
  } else {
    // Without capture.json: every folder under sequences/, frames counted on the first camera.
    for (const auto& e : fs::directory_iterator(dir / "sequences", ec)) {
      if (!e.is_directory()) continue;
      int n = 0;
      for ([[maybe_unused]] const auto& f : fs::directory_iterator(e.path() / rig_[0].name / "mask", ec)) ++n;
      sequences_.push_back({e.path().filename().string(), n});
    }
    std::sort(sequences_.begin(), sequences_.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  }
  if (subject_.empty()) subject_ = fs::absolute(dir_).lexically_normal().filename().string();
  if (subject_.empty()) subject_ = fs::absolute(dir_).lexically_normal().parent_path().filename().string();
  for (const SequenceInfo& s : sequences_) CheckCameraFolders(dir_, rig_, s.name);
}

CaptureSequence ParseCaptureSequence(const std::string& spec, const std::string& option) {
  fs::path p(spec);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "CAPTURE/SEQ/"
  std::error_code ec;
  if (fs::exists(RigPath(p), ec)) {
    const CaptureFolder folder(p);
    std::string list;
    for (const SequenceInfo& s : folder.sequences()) list += (list.empty() ? "" : ", ") + s.name;
    ThrowInputError(spec, 0, option,
                    "a capture folder; give one of its sequences too, as " + option + " " + (p / "SEQ").string() +
                        " (its sequences: " + (list.empty() ? std::string("none") : list) + ")");
  }
  CaptureSequence cs{p.parent_path(), p.filename().string()};
  if (cs.capture.empty() || cs.sequence.empty()) ThrowInputError(spec, 0, option, "expected CAPTURE/SEQ (a capture folder and one of its sequences)");
  if (!fs::exists(RigPath(cs.capture), ec)) {
    ThrowInputError(spec, 0, option,
                    "expected CAPTURE/SEQ, but " + cs.capture.string() +
                        (fs::is_directory(cs.capture, ec) ? " is not a capture folder (no rig.yaml)" : " does not exist"));
  }
  return cs;
}

void CheckModelSubject(const std::string& model_name, const fs::path& model_file, const CaptureFolder& capture) {
  if (model_name.empty() || model_name == "unnamed" || model_name == capture.subject()) return;
  ThrowInputError(model_file.string(), 0, "name",
                  "a model of '" + model_name + "', but the capture " + capture.dir().string() + " is of '" + capture.subject() + "'");
}

const SequenceInfo& CaptureFolder::Sequence(const std::string& name) const {
  for (const auto& s : sequences_) {
    if (s.name == name) return s;
  }
  std::string list;
  for (const auto& s : sequences_) list += (list.empty() ? "" : ", ") + s.name;
  ThrowInputError(dir_.string(), 0, "sequence", "no sequence '" + name + "' (there are: " + list + ")");
}

FrameImages CaptureFolder::LoadFrame(const std::string& sequence, int frame, bool color) const {
  const SequenceInfo& s = Sequence(sequence);
  if (frame < 0 || frame >= s.frames) {
    ThrowInputError(dir_.string(), 0, "frame",
                    "frame " + std::to_string(frame) + " of sequence '" + sequence + "', which has " + std::to_string(s.frames) + " frames");
  }
  FrameImages out;
  for (const Camera& cam : rig_.cameras) {
    const fs::path mp = MaskPath(dir_, sequence, cam.name, frame);
    out.mask.push_back(ReadMaskImage(mp));
    if (out.mask.back().width != cam.width || out.mask.back().height != cam.height) {
      ThrowInputError(mp.string(), 0, "",
                      "is " + std::to_string(out.mask.back().width) + "x" + std::to_string(out.mask.back().height) + ", the rig says " +
                          std::to_string(cam.width) + "x" + std::to_string(cam.height));
    }
    if (color) {
      const fs::path cp = ColorPath(dir_, sequence, cam.name, frame);
      out.color.push_back(ReadColorImage(cp));
      if (out.color.back().width != cam.width || out.color.back().height != cam.height) {
        ThrowInputError(cp.string(), 0, "", "size differs from the rig's");
      }
    }
  }
  return out;
}

}  // namespace mmt::capture
