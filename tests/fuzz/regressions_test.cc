// Every input a fuzz harness once crashed, hung or leaked on (tests/fuzz/regressions/<harness>/),
// replayed through the same harness code: each must now end in mmt::Error or succeed.

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>

#include "../support/paths.h"
#include "harnesses.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

TEST(FuzzRegressions, EveryCrashFoundIsFixed) {
  const std::map<std::string, std::function<bool(std::string_view)>> harness = {{"bvh", fuzz::Bvh},
                                                                                {"asf_amc", fuzz::AsfAmc},
                                                                                {"rig", fuzz::Rig},
                                                                                {"scene", fuzz::Scene},
                                                                                {"ply", fuzz::Ply},
                                                                                {"model_yaml", fuzz::ModelYaml},
                                                                                {"capture_json", fuzz::CaptureJson},
                                                                                {"png_mask", fuzz::PngMask},
                                                                                {"report", fuzz::Report}};
  const std::filesystem::path dir = std::filesystem::path(::mmt::testing::SourceDir()) / "tests/fuzz/regressions";
  int replayed = 0;
  for (const auto& [name, run] : harness) {
    if (!std::filesystem::exists(dir / name)) continue;
    for (const auto& e : std::filesystem::directory_iterator(dir / name)) {
      SCOPED_TRACE(e.path().string());
      const std::string bytes = ReadTextFile(e.path());
      // Each crashed the reader once; malformed as they are, each must now be refused with
      // mmt::Error (a crash ends the test run).
      EXPECT_FALSE(run(bytes)) << "read without complaint";
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 12);  // rig (3 crashes, 4 hangs), scene, ply (2), model_yaml
}

}  // namespace
}  // namespace mmt
