#pragma once
// Acclaim ASF (skeleton) and AMC (motion) files, as the CMU motion capture database ships them.
// The clip they give has one joint per ASF bone, placed at the bone's start, with BVH-style
// channels: each bone's local rotation C M C^-1 (C from the bone's `axis`, M from its AMC values
// composed in `dof` order) is written as ZYX Euler angles, so FK on the clip gives the ASF's joint
// positions. Lengths stay in the ASF's units; metres_per_unit converts (CMU: 0.0254 / 0.45).

#include <filesystem>
#include <string>
#include <string_view>

#include "mmt/motion/clip.h"

namespace mmt::motion {

struct AmcOptions {
  double fps = 120.0;  // AMC files carry no frame rate; CMU's are 120 fps
};

MotionClip ParseAsfAmc(std::string_view asf_text, const std::string& asf_name, std::string_view amc_text, const std::string& amc_name,
                       const AmcOptions& options = {});
MotionClip ReadAsfAmc(const std::filesystem::path& asf, const std::filesystem::path& amc, const AmcOptions& options = {});

// The ASF that goes with an AMC file: CMU names them "<subject>_<trial>.amc" and "<subject>.asf";
// otherwise the only .asf in the folder. Empty when none is found.
std::filesystem::path FindAsfForAmc(const std::filesystem::path& amc);

}  // namespace mmt::motion
