// mmt bench scale's simulation (modules/bench/src/scale.cc) on a bench all run's folder made by
// hand: the items read from their reports, makespans and speed-ups worked out by hand, the
// bound the longest item sets, and a folder with no items refused naming it.

#include <gtest/gtest.h>

#include <cmath>

#include "../support/temp_dir.h"
#include "mmt/bench/scale.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"

namespace mmt {
namespace {

void WriteStage(const testing::TempDir& dir, const std::string& stage, double ms) {
  BenchReport r;
  r.stage = stage;
  r.SetConfig("bench_all_stage_ms", ms);
  r.SetMetric("some_accuracy", 1.0);
  WriteJson(r, dir / ("bench_" + stage + ".json"));
}

TEST(BenchScale, MakespansOfABenchAllRunByHand) {
  testing::TempDir dir;
  WriteStage(dir, "model", 5000);
  WriteStage(dir, "track", 3000);
  WriteStage(dir, "mesh", 2000);
  BenchReport other;  // another bench's report in the same folder is not an item
  other.stage = "hull";
  WriteJson(other, dir / "bench_hull.json");
  BenchReport timing;
  timing.stage = "all";
  timing.SetTiming("gather", 100);
  WriteJson(timing, dir / "bench_all_timing.json");

  const std::vector<bench::ScaleItem> items = bench::BenchAllItems(dir.path());
  ASSERT_EQ(items.size(), 3u);
  EXPECT_DOUBLE_EQ(bench::BenchAllGatherMs(dir.path()), 100);
  const bench::ScaleResult r = bench::SimulateScale(items, {1, 2, 4}, 0.0, 100);
  ASSERT_EQ(r.rows.size(), 3u);
  // One rank: everything in turn, then the gathering: 10.1 s.
  EXPECT_DOUBLE_EQ(r.rows[0].makespan_ms, 10100);
  EXPECT_DOUBLE_EQ(r.rows[0].speedup, 1);
  // Two: model | track, mesh = 5 s each, then the gathering; the longest of the two that end
  // together, the model, is named.
  EXPECT_DOUBLE_EQ(r.rows[1].makespan_ms, 5100);
  EXPECT_NEAR(r.rows[1].speedup, 10100.0 / 5100.0, 1e-12);
  EXPECT_EQ(r.rows[1].bound, "model");
  // Four: no better than two, the model's 5 s bound it.
  EXPECT_DOUBLE_EQ(r.rows[2].makespan_ms, 5100);
  EXPECT_NEAR(r.rows[2].efficiency, 10100.0 / 5100.0 / 4, 1e-12);
  EXPECT_EQ(r.longest, "model");
  EXPECT_NEAR(r.max_speedup, 10100.0 / 5100.0, 1e-12);
  // An overhead per item counts with more than one rank only.
  const bench::ScaleResult o = bench::SimulateScale(items, {1, 2}, 50.0, 0);
  EXPECT_DOUBLE_EQ(o.rows[0].makespan_ms, 10000);
  EXPECT_DOUBLE_EQ(o.rows[1].makespan_ms, 5100);  // 3050 + 2050 on one rank
  EXPECT_NE(bench::ScaleMarkdown(r).find("| 2 | 5.1 s | 1.98 | 0.99 | model |"), std::string::npos) << bench::ScaleMarkdown(r);
  EXPECT_EQ(bench::ScaleCsv(r).substr(0, 42), "ranks,makespan_s,speedup,efficiency,bound\n");
}

TEST(BenchScale, AFolderWithoutItemsIsRefusedByName) {
  testing::TempDir dir;
  try {
    bench::BenchAllItems(dir.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos) << e.what();
  }
  EXPECT_THROW(bench::SimulateScale({}, {1}, 0, 0), Error);
  EXPECT_THROW(bench::SimulateScale({{"a", 1}}, {0}, 0, 0), Error);
}

}  // namespace
}  // namespace mmt
