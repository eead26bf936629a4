#include "mmt/motion/motion_io.h"

#include <cstdio>

#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/motion/bvh.h"

namespace mmt::motion {

MotionClip LoadMotion(const std::filesystem::path& path, const LoadMotionOptions& options) {
  const std::string ext = ToLower(path.extension().string());
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowInputError(path.string(), 0, "", "no such file");
  if (std::filesystem::is_directory(path, ec))
    ThrowInputError(path.string(), 0, "", "a folder, not a motion file (a .bvh, or an .amc with its .asf)");
  if (ext == ".bvh") {
    MotionClip clip = ReadBvh(path);
    clip.source = path.string();
    return clip;
  }
  if (ext == ".amc") {
    std::filesystem::path asf = options.asf.empty() ? FindAsfForAmc(path) : options.asf;
    if (asf.empty()) {
      ThrowInputError(path.string(), 0, "", "no ASF skeleton found beside it (CMU's <subject>.asf); give --asf FILE");
    }
    AmcOptions o;
    o.fps = options.amc_fps;
    MotionClip clip = ReadAsfAmc(asf, path, o);
    clip.source = path.string();
    return clip;
  }
  if (ext == ".asf") ThrowInputError(path.string(), 0, "", "an ASF file is a skeleton without motion: give the .amc file (and --asf)");
  ThrowInputError(path.string(), 0, "",
                  ext.empty() ? std::string("no file extension: a motion file is a .bvh, or an .amc with its .asf")
                              : "unknown motion format '" + Excerpt(ext) + "' (supported: .bvh, .amc with .asf)");
}

MotionSummary Summarize(const MotionClip& clip) {
  MotionSummary s;
  s.format = clip.format;
  s.frames = clip.num_frames();
  s.fps = clip.fps();
  s.frame_time_s = clip.frame_time_s;
  s.duration_s = clip.duration_s();
  s.joints = static_cast<int>(clip.joints.size());
  s.channels = clip.num_channels;
  s.metres_per_unit = clip.metres_per_unit;
  for (const auto& j : clip.joints) {
    s.joint_names.push_back(j.name);
    if (j.parent < 0) s.roots.push_back(j.name);
    if (j.has_end_site) ++s.end_sites;
  }
  return s;
}

std::string FormatSummary(const MotionSummary& s, const std::string& file) {
  char buf[512];
  std::string out = "file:       " + file + "\n";
  out += "format:     " + s.format + "\n";
  std::snprintf(buf, sizeof(buf),
                "frames:     %d\nfps:        %.6g\nframe time: %.9g s\nduration:   %.3f s\n"
                "joints:     %d (%d end sites)\nchannels:   %d\n",
                s.frames, s.fps, s.frame_time_s, s.duration_s, s.joints, s.end_sites, s.channels);
  out += buf;
  if (s.metres_per_unit > 0) {
    std::snprintf(buf, sizeof(buf), "units:      %.6g m per file unit\n", s.metres_per_unit);
    out += buf;
  }
  std::string roots;
  for (const auto& r : s.roots) roots += (roots.empty() ? "" : ", ") + r;
  out += "root:       " + roots + "\n";
  std::string names;
  for (const auto& n : s.joint_names) names += (names.empty() ? "" : " ") + n;
  out += "joint list: " + names + "\n";
  return out;
}

}  // namespace mmt::motion
