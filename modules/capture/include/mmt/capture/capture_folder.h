#pragma once
// Reading a capture folder (docs/formats.md): the rig, the sequences and their frames' images.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "mmt/capture/rig.h"
#include "mmt/core/image.h"

namespace mmt::capture {

struct SequenceInfo {
  std::string name;
  int frames = 0;
};

// One frame seen by every camera.
struct FrameImages {
  std::vector<Image8> color;  // RGB, per camera (empty when not loaded)
  std::vector<Image8> mask;   // 0 / 255, per camera
};

class CaptureFolder {
 public:
  // Reads rig.yaml and the list of sequences (capture.json, or the folders under sequences/).
  // Throws InputError naming the file when the folder is not a capture folder.
  explicit CaptureFolder(const std::filesystem::path& dir);

  const std::filesystem::path& dir() const { return dir_; }
  const Rig& rig() const { return rig_; }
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

// A model (its name, from `model_file`'s "name") must be of the subject the capture holds: throws an
// InputError naming model_file and the field otherwise. An empty name or "unnamed" (a hand-made model) passes.
void CheckModelSubject(const std::string& model_name, const std::filesystem::path& model_file, const CaptureFolder& capture);

// Reads an 8-bit image: RGB for colour images, single-channel for masks (values > 127 -> 255).
Image8 ReadColorImage(const std::filesystem::path& path);
Image8 ReadMaskImage(const std::filesystem::path& path);
// Writes an RGB or single-channel image as PNG, atomically (parent folders are made).
void WriteImagePng(const Image8& image, const std::filesystem::path& path);

}  // namespace mmt::capture
