#pragma once
// Loading any supported motion file by its extension, and the summary `mmt motion info` prints.

#include <filesystem>
#include <string>
#include <vector>

#include "mmt/motion/asf_amc.h"
#include "mmt/motion/clip.h"

namespace mmt::motion {

struct LoadMotionOptions {
  std::filesystem::path asf;  // for .amc: the skeleton; empty = FindAsfForAmc
  double amc_fps = 120.0;  // AMC files carry no frame rate
};

// .bvh, or .amc (+ its .asf). Throws mmt::InputError naming the file for anything else.
MotionClip LoadMotion(const std::filesystem::path& path, const LoadMotionOptions& options = {});

struct MotionSummary {
  std::string format;
  int frames = 0;
  double fps = 0.0;
  double frame_time_s = 0.0;
  double duration_s = 0.0;  // frames * frame time
  int joints = 0;
  int channels = 0;
  int end_sites = 0;
  std::vector<std::string> roots;
  std::vector<std::string> joint_names;
  double metres_per_unit = 0.0;  // 0 = not given by the format
};

MotionSummary Summarize(const MotionClip& clip);
// Human-readable lines for `mmt motion info`.
std::string FormatSummary(const MotionSummary& s, const std::string& file);

}  // namespace mmt::motion
