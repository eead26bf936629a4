#pragma once
// Where the tests find ../shared/realdata (or $MMT_REALDATA). When it is absent, the tests that
// need it are skipped with a message naming the missing path, as shared/realdata/README.md asks.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "paths.h"

namespace mmt::testing {

inline std::filesystem::path RealDataDir() {
  if (const char* env = std::getenv("MMT_REALDATA")) return env;
  return std::filesystem::path(::mmt::testing::SourceDir()) / ".." / "shared" / "realdata";
}

// Path of a real-data file, or empty when it is not there.
inline std::filesystem::path RealDataFile(const std::string& relative) {
  const auto p = RealDataDir() / relative;
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p : std::filesystem::path();
}

}  // namespace mmt::testing

// Skips the current test when a real-data file is missing, saying which.
#define MMT_REQUIRE_REALDATA(var, relative)                                                        \
  const std::filesystem::path var = ::mmt::testing::RealDataFile(relative);                        \
  if (var.empty()) {                                                                               \
    GTEST_SKIP() << "real data missing: " << (::mmt::testing::RealDataDir() / (relative)).string() \
                 << " (set MMT_REALDATA to the folder of ../shared/realdata)";                     \
  }
