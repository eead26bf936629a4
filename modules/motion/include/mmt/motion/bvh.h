#pragma once
// BVH (Biovision Hierarchy) reading and writing, for any valid file: arbitrary hierarchies and
// several roots, any channel order, position channels on any joint, End Sites, any frame time.
// Bad input throws mmt::InputError naming the file, the line and the field.

#include <filesystem>
#include <string>
#include <string_view>

#include "mmt/motion/clip.h"

namespace mmt::motion {

MotionClip ParseBvh(std::string_view text, const std::string& file_name);
MotionClip ReadBvh(const std::filesystem::path& path);

// BVH text; joints are written depth first (children in index order) with each frame's values in
// that order. Numbers are written in the shortest form that reads back bit-exactly.
std::string FormatBvh(const MotionClip& clip);
// Writes FormatBvh(clip) atomically.
void WriteBvh(const MotionClip& clip, const std::filesystem::path& path);

}  // namespace mmt::motion
