#include "mmt/capture/layout.h"

#include <cstdio>

namespace mmt::capture {

std::string FrameName(int frame) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d", frame);
  return buf;
}

std::filesystem::path RigPath(const std::filesystem::path& capture) { return capture / "rig.yaml"; }

std::filesystem::path SequenceDir(const std::filesystem::path& capture, const std::string& sequence) { return capture / "sequences" / sequence; }

std::filesystem::path ColorPath(const std::filesystem::path& capture, const std::string& sequence, const std::string& camera, int frame) {
  return SequenceDir(capture, sequence) / camera / "color" / (FrameName(frame) + ".png");
}

std::filesystem::path MaskPath(const std::filesystem::path& capture, const std::string& sequence, const std::string& camera, int frame) {
  return SequenceDir(capture, sequence) / camera / "mask" / (FrameName(frame) + ".png");
}

std::filesystem::path TruthDir(const std::filesystem::path& capture) { return capture / "truth"; }

}  // namespace mmt::capture
