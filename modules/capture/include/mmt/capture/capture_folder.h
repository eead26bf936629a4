#pragma once
// Reading a capture folder (docs/formats.md): the rig, the sequences and their frames' images.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/core/image.h"

namespace mmt::capture {

struct SequenceInfo {
  std::string name;
  int frames = 0;
};

// What capture.json says (docs/formats.md): the sequences and their frame counts, and optionally
// who was captured, the frame rate, the box the subject stays in and the number of cameras.
struct CaptureInfo {
  std::vector<SequenceInfo> sequences;
  std::string subject;  // empty when not given
  double fps = 30.0;
  bool has_volume = false;
  Eigen::Vector3d volume_min = Eigen::Vector3d::Zero(), volume_max = Eigen::Vector3d::Zero();
  int cameras = 0;  // 0 when not given
};

// Parses capture.json's text; throws InputError naming `file`, the line (for text that is not
// JSON: a truncated file is named as such) and the field.
CaptureInfo ParseCaptureInfo(std::string_view text, const std::string& file);

// One frame seen by every camera.
struct FrameImages {
  std::vector<Image8> color;  // RGB, per camera (empty when not loaded)
  std::vector<Image8> mask;  // 0 / 255, per camera
};

class CaptureFolder {
 public:
  // Reads rig.yaml and the list of sequences (capture.json, or the folders under sequences/).
  // Throws InputError naming the file when the folder is not a capture folder.
  explicit CaptureFolder(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const Rig& rig() const { return rig_; }
  // The same images seen through another calibration of the same cameras (names and image sizes
  // as rig.yaml's, else an Error naming the camera): what a bench runs on a calibrated rig.
  void ReplaceRig(const Rig& rig);
  const std::vector<SequenceInfo>& sequences() const { return sequences_; }
  // The box the subject stays in, when capture.json gives one ("volume": {"min": [x, y, z],
  // "max": [x, y, z]}, metres, world frame): hulls carve it instead of the default 2 m cube.
  bool has_volume() const { return has_volume_; }
  const Eigen::Vector3d& volume_min() const { return volume_min_; }
  const Eigen::Vector3d& volume_max() const { return volume_max_; }
  // Who was captured: capture.json "subject", or the folder's name when it does not say. Models
  // built from the capture carry this name (model.yaml "name"), so a model can be matched to it.
  const std::string& subject() const { return subject_; }
  // Frame rate (capture.json "fps"; 30 when it does not say).
  double fps() const { return fps_; }
  // Throws InputError listing the sequences there are when `name` is not one of them.
  const SequenceInfo& Sequence(const std::string& name) const;

  // Colour (when asked) and masks of one frame of a sequence, one per camera of the rig. Errors name
  // the missing or unreadable file, and a size that differs from the rig's.
  FrameImages LoadFrame(const std::string& sequence, int frame, bool color = true) const;

 private:
  std::filesystem::path dir_;
  Rig rig_;
  std::vector<SequenceInfo> sequences_;
  bool has_volume_ = false;
  double fps_ = 30.0;
  std::string subject_;
  Eigen::Vector3d volume_min_ = Eigen::Vector3d::Zero(), volume_max_ = Eigen::Vector3d::Zero();
};

// "CAPTURE/SEQ", as --source and --performance take a capture folder and one of its sequences.
// Throws InputError in the user's terms: a capture folder given without a sequence (its sequences
// listed), a path whose folder holds no capture.
struct CaptureSequence {
  std::filesystem::path capture;
  std::string sequence;
};
CaptureSequence ParseCaptureSequence(const std::string& spec, const std::string& option);

// A model (its name, from `model_file`'s "name") must be of the subject the capture holds: throws an
// InputError naming model_file and the field otherwise. An empty name or "unnamed" (a hand-made model) passes.
void CheckModelSubject(const std::string& model_name, const std::filesystem::path& model_file, const CaptureFolder& capture);

// Reads an 8-bit image: RGB for colour images, single-channel for masks (values > 127 -> 255).
Image8 ReadColorImage(const std::filesystem::path& path);
Image8 ReadMaskImage(const std::filesystem::path& path);
// Writes an RGB or single-channel image as PNG, atomically (parent folders are made).
void WriteImagePng(const Image8& image, const std::filesystem::path& path);

}  // namespace mmt::capture
