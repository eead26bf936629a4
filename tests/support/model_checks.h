#pragma once
// Checks on a model folder written by mmt model build.

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <filesystem>

#include "mmt/model/kinematic.h"

namespace mmt::testing {

// Reads the folder back, checks the body model, and expects every part to hold surface points.
inline model::KinematicModel ExpectModelFolderReadsBack(const std::filesystem::path& dir) {
  model::KinematicModel km = model::ReadKinematicModel(dir);
  km.body.Check();
  std::array<int, body::kNumParts> count{};
  for (uint8_t l : km.labels) ++count[l];
  for (int p = 0; p < body::kNumParts; ++p) EXPECT_GT(count[p], 0) << body::PartName(p);
  return km;
}

}  // namespace mmt::testing
