#include "mmt/ibr/settings.h"

#include <gtest/gtest.h>

#include <set>

#include "mmt/core/error.h"

namespace mmt::ibr {
namespace {

// The registry lists every setting once, each with values and a line; what was asked (the settings
// away from their defaults) and what was used read the same names in the same order.
TEST(RenderSettings, RegistryListsEverySettingAndRecordsWhatWasAskedAndUsed) {
  const auto& list = ListRenderSettings();
  ASSERT_GE(list.size(), 10u);
  std::set<std::string> names;
  for (const RenderSettingInfo& s : list) {
    EXPECT_FALSE(s.values.empty()) << s.name;
    EXPECT_FALSE(s.description.empty()) << s.name;
    EXPECT_TRUE(names.insert(s.name).second) << s.name << " listed twice";
    EXPECT_EQ(RenderSettingHelp(s.name).find(s.description), 0u) << s.name;
  }
  const RenderOptions defaults;
  EXPECT_TRUE(RequestedRenderSettings(defaults).empty());
  const auto used = UsedRenderSettings(defaults);
  ASSERT_EQ(used.size(), list.size());
  for (size_t i = 0; i < list.size(); ++i) EXPECT_EQ(used[i].first, list[i].name);

  RenderOptions o;
  o.n = 9;
  o.weighting = Weighting::kUlr;
  o.psf_sigma_px = 0.25;
  o.supersample = true;
  using Pairs = std::vector<std::pair<std::string, std::string>>;
  EXPECT_EQ(RequestedRenderSettings(o), (Pairs{{"weighting", "ulr"}, {"n", "9"}, {"supersample", "1"}, {"psf_sigma_px", "0.25"}}));
  // Supersampling blends the edge itself: the sensor's edge model is off in use though not asked off.
  const auto u = UsedRenderSettings(o);
  auto value = [&](const std::string& name) {
    for (const auto& [k, v] : u)
      if (k == name) return v;
    return std::string("(absent)");
  };
  EXPECT_EQ(value("antialias_edges"), "0");
  EXPECT_EQ(value("n"), "9");
  EXPECT_EQ(value("weighting"), "ulr");
  EXPECT_EQ(value("avoid_source_edges"), "1");
}

TEST(RenderSettings, UnknownNamesAreRefusedWithTheKnownOnes) {
  try {
    RenderSettingHelp("blur");
    FAIL() << "an unknown setting must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("weighting"), std::string::npos) << e.what();
  }
  for (const WeightingInfo& w : ListWeightings()) {
    EXPECT_EQ(ParseWeighting(w.name), w.weighting);
    EXPECT_EQ(WeightingName(w.weighting), w.name);
    EXPECT_NE(WeightingHelp().find(w.name + ": " + w.description), std::string::npos);
  }
  try {
    ParseWeighting("cosine");
    FAIL() << "an unknown weighting must be refused";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("paper, ulr"), std::string::npos) << e.what();
  }
  std::set<std::string> methods;
  for (const RenderMethodInfo& m : ListRenderMethods()) EXPECT_TRUE(methods.insert(m.name).second) << m.name;
  for (const char* m : {"voxel", "textured_mesh", "n1", "n5", "n9", "ulr_n5", "superres"}) EXPECT_EQ(methods.count(m), 1u) << m;
}

}  // namespace
}  // namespace mmt::ibr
