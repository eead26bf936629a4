#pragma once
// A small synthetic capture for the command-line tests: 4 cameras at 160x120, a 6-frame turntable
// (the render's sources) and a 20-frame throw (to track and to render). Made once in the build tree
// by `mmt synth` (which resumes, so tests running at once share it) and reused.

#include <gtest/gtest.h>

#include <filesystem>

#include "mmt/core/atomic_file.h"
#include "mmt_command.h"

namespace mmt::testing {

inline std::filesystem::path SmallCapture() {
  const std::filesystem::path dir = std::filesystem::path(::mmt::testing::BinaryDir()) / "test_cache" / "robustness";
  const std::filesystem::path scene = dir / "robust.yaml";
  WriteFileAtomic(scene,
                  "name: robust\nseed: 7\nfps: 30\n"
                  "rig: {cameras: 4, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 150, width: 160, height: 120}\n"
                  "subjects:\n  - {name: subject1, base: subject1, cell_m: 0.015, target_edge_m: 0.025}\n"
                  "sequences:\n  - {name: turntable, type: turntable, frames: 6}\n  - {name: throw, type: throw, frames: 20}\n");
  const CommandResult r = Mmt("synth --scene " + scene.string() + " --out " + dir.string() + " --threads 1");
  EXPECT_EQ(r.code, 0) << r.out;
  return dir / "subject1";
}

}  // namespace mmt::testing
