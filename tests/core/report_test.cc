#include "mmt/core/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "../support/temp_dir.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

TEST(BenchReport, JsonHasTheFiveKeysInOrder) {
  BenchReport r;
  r.stage = "hull";
  r.scene = "datasets_synthetic/scenes/paper.yaml";
  r.SetConfig("voxel_mm", 5.0);
  r.SetConfig("cameras", int64_t{8});
  r.SetConfig("strategy", std::string("octree"));
  r.SetConfig("colour", true);
  r.SetMetric("hull_iou", 0.97);
  r.SetMetric("missing", std::nan(""));
  r.SetTiming("hull_ms", 12.5);
  r.SetMetric("hull_iou", 0.98);  // replaces, keeps position

  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(ToJson(r));
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"stage", "scene", "config", "metrics", "timings_ms"}));
  EXPECT_EQ(j["stage"], "hull");
  EXPECT_EQ(j["config"]["voxel_mm"], 5.0);
  EXPECT_EQ(j["config"]["cameras"], 8);
  EXPECT_EQ(j["config"]["strategy"], "octree");
  EXPECT_EQ(j["config"]["colour"], true);
  EXPECT_EQ(j["metrics"]["hull_iou"], 0.98);
  EXPECT_TRUE(j["metrics"]["missing"].is_null()) << "NaN must be written as null, not as invalid JSON";
  EXPECT_EQ(j["timings_ms"]["hull_ms"], 12.5);
  EXPECT_EQ(j["metrics"].begin().key(), "hull_iou");
  EXPECT_DOUBLE_EQ(r.Metric("hull_iou"), 0.98);
  EXPECT_TRUE(std::isnan(r.Metric("absent")));
}

TEST(BenchReport, RequestedSettingsGoBeforeTheUsedOnesAndReadBack) {
  BenchReport r;
  r.stage = "render";
  r.requested = {{"n", "9"}, {"weighting", "ulr"}};
  r.SetConfig("n", int64_t{9});
  r.SetConfig("weighting", std::string("ulr"));
  const std::string text = ToJson(r);
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"stage", "scene", "requested", "config", "metrics", "timings_ms"}));
  EXPECT_EQ(j["requested"]["n"], "9");
  const BenchReport back = ParseReport(text, "render.json");
  EXPECT_EQ(back.requested, r.requested);
  try {
    ParseReport(R"({"requested": {"n": 9}})", "render.json");
    FAIL() << "a requested value that is not text must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("requested.n"), std::string::npos) << e.what();
  }
}

TEST(BenchReport, ConfigValuesOfTextKeepTheirJsonType) {
  EXPECT_EQ(ConfigValueOfText("5"), ConfigValue(int64_t{5}));
  EXPECT_EQ(ConfigValueOfText("-3"), ConfigValue(int64_t{-3}));
  EXPECT_EQ(ConfigValueOfText("0.5"), ConfigValue(0.5));
  EXPECT_EQ(ConfigValueOfText("1e-06"), ConfigValue(1e-6));
  EXPECT_EQ(ConfigValueOfText("paper"), ConfigValue(std::string("paper")));
  EXPECT_EQ(ConfigValueOfText("5 cm"), ConfigValue(std::string("5 cm")));
  EXPECT_EQ(ConfigValueOfText("inf"), ConfigValue(std::string("inf")));
  EXPECT_EQ(ConfigValueOfText(""), ConfigValue(std::string()));
}

TEST(BenchReport, WriteJsonWritesTheFile) {
  testing::TempDir dir;
  BenchReport r;
  r.stage = "motion";
  r.SetMetric("frames", 2752);
  WriteJson(r, dir / "out/bench.json");
  const auto j = nlohmann::json::parse(ReadTextFile(dir / "out/bench.json"));
  EXPECT_EQ(j["metrics"]["frames"], 2752);
  EXPECT_TRUE(j["config"].is_object());
  EXPECT_TRUE(j["timings_ms"].is_object());
}

}  // namespace
}  // namespace mmt
