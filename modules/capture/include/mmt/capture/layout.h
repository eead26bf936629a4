#pragma once
// Paths of a capture folder (docs/formats.md):
//   <capture>/rig.yaml
//   <capture>/sequences/<seq>/<cam>/color/<frame:06d>.png
//   <capture>/sequences/<seq>/<cam>/mask/<frame:06d>.png
//   <capture>/truth/...   (synthetic captures only; no algorithm reads it unless asked for truth)

#include <filesystem>
#include <string>

namespace mmt::capture {

std::filesystem::path RigPath(const std::filesystem::path& capture);
std::filesystem::path SequenceDir(const std::filesystem::path& capture, const std::string& sequence);
std::filesystem::path ColorPath(const std::filesystem::path& capture, const std::string& sequence, const std::string& camera, int frame);
std::filesystem::path MaskPath(const std::filesystem::path& capture, const std::string& sequence, const std::string& camera, int frame);
std::filesystem::path TruthDir(const std::filesystem::path& capture);
// "000042"
std::string FrameName(int frame);

}  // namespace mmt::capture
