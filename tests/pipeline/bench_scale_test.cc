// mmt bench scale's simulation (modules/bench/src/scale.cc) on a bench all run's folder and a
// spread bench's report made by hand: the items read from them, makespans and speed-ups worked out
// by hand (rounds one after the other, builds split and whole), the bound the longest item sets,
// and a folder or report with no items refused.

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

// A spread bench's report (mmt bench model --json): two builds' turntables in round 0, their
// joints in round 1, another item in round 2; rounds one after the other; the same with each
// build one item again (--whole-builds).
TEST(BenchScale, RoundsOfSplitBuildsAndWholeBuildsByHand) {
  testing::TempDir dir;
  BenchReport r;
  r.stage = "model";
  r.SetTiming("total", 1e9);  // not an item
  for (const char* b : {"paper subject1", "paper subject2"}) {
    r.SetTiming(std::string("items.0.model turntable ") + b, 1000);
    for (const char* j : {"elbow_l", "elbow_r", "knee_l", "knee_r"}) r.SetTiming(std::string("items.1.model ") + b + " joint " + j, 500);
  }
  r.SetTiming("items.2.model sweep: point 1", 600);
  r.SetTiming("gather", 400);
  WriteJson(r, dir / "model.json");
  const std::vector<bench::ScaleItem> split = bench::ReportItems(dir / "model.json", false);
  ASSERT_EQ(split.size(), 11u);
  EXPECT_EQ(split[0].name, "model turntable paper subject1");
  EXPECT_EQ(split[0].round, 0);
  EXPECT_EQ(split[2].round, 1);
  EXPECT_EQ(split[10].round, 2);
  EXPECT_DOUBLE_EQ(bench::ReportGatherMs(dir / "model.json"), 400);
  const bench::ScaleResult s = bench::SimulateScale(split, {1, 2, 4}, 0.0, 400);
  // Alone: 2000 + 4000 + 600 + 400 = 7000 ms.
  EXPECT_DOUBLE_EQ(s.rows[0].makespan_ms, 7000);
  // Two ranks: 1000 (a turntable each) + 2000 (four joints each) + 600 + 400.
  EXPECT_DOUBLE_EQ(s.rows[1].makespan_ms, 4000);
  // Four: 1000 + 1000 + 600 + 400; the rounds' longest items bound it: 7000 / (1000 + 500 + 600 + 400).
  EXPECT_DOUBLE_EQ(s.rows[2].makespan_ms, 3000);
  EXPECT_NEAR(s.max_speedup, 7000.0 / 2500.0, 1e-12);
  EXPECT_EQ(s.longest, "model turntable paper subject1");

  // Whole builds: 3000 ms each, in round 0; the sweep's point stays in its round.
  const std::vector<bench::ScaleItem> whole = bench::ReportItems(dir / "model.json", true);
  ASSERT_EQ(whole.size(), 3u);
  EXPECT_EQ(whole[0].name, "model paper subject1");
  EXPECT_DOUBLE_EQ(whole[0].ms, 3000);
  EXPECT_EQ(whole[0].round, 0);
  EXPECT_EQ(whole[2].round, 2);
  const bench::ScaleResult w = bench::SimulateScale(whole, {2, 4}, 0.0, 400);
  EXPECT_DOUBLE_EQ(w.rows[0].makespan_ms, 4000);  // one build a rank, then the sweep's point
  EXPECT_DOUBLE_EQ(w.rows[1].makespan_ms, 4000);  // no better: a build bounds it
  EXPECT_EQ(w.rows[1].bound, "model paper subject1");
  EXPECT_NEAR(w.max_speedup, 7000.0 / 4000.0, 1e-12);

  BenchReport none;
  WriteJson(none, dir / "none.json");
  EXPECT_THROW(bench::ReportItems(dir / "none.json", false), InputError);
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
