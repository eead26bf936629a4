// The work queue and its schedule (modules/dist): list scheduling longest first against worked
// examples, the queue in one process, and the same job under mpirun with 1, 2 and 3 ranks
// (work_queue_ranks.cc): the same results, spread over the ranks, and a failing or killed item
// ending the job with its name.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../support/mmt_command.h"
#include "../support/paths.h"
#include "../support/temp_dir.h"
#include "mmt/core/error.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/schedule.h"
#include "mmt/dist/work_queue.h"

namespace mmt::dist {
namespace {

TEST(Schedule, LongestFirstOrdersByCostThenIndex) {
  EXPECT_EQ(LongestFirst({2, 7, 2, 9, 0}), (std::vector<int>{3, 1, 0, 2, 4}));
  EXPECT_TRUE(LongestFirst({}).empty());
}

TEST(Schedule, GrahamsExampleOnTwoWorkers) {
  // 3 3 2 2 2 on two workers: longest first gives 3+2+2 = 7 on one of them, the best is 6 (3+3,
  // 2+2+2): Graham's 4/3 - 1/(3m) bound is met with equality.
  const Schedule s = SimulateLongestFirst({3, 3, 2, 2, 2}, 2);
  EXPECT_DOUBLE_EQ(s.makespan, 7);
  EXPECT_EQ(s.worker, (std::vector<int>{0, 1, 0, 1, 0}));
  EXPECT_EQ(s.last_item, 4);
  EXPECT_DOUBLE_EQ(s.start[4], 5);
  EXPECT_DOUBLE_EQ(s.load[0] + s.load[1], 12);
}

TEST(Schedule, OneWorkerSumsManyWorkersTakeTheLongest) {
  const std::vector<double> c = {4, 1, 6, 2};
  EXPECT_DOUBLE_EQ(SimulateLongestFirst(c, 1).makespan, 13);
  const Schedule wide = SimulateLongestFirst(c, 8);
  EXPECT_DOUBLE_EQ(wide.makespan, 6);
  EXPECT_EQ(wide.last_item, 2);  // the longest bounds it
  // The overhead goes on every item: with two workers 6.5 then 1.5 on one (the 1 goes where the
  // 6 ended, 6.5 < 4.5 + 2.5), 4.5 then 2.5 on the other.
  const Schedule two = SimulateLongestFirst(c, 2, 0.5);
  EXPECT_DOUBLE_EQ(two.makespan, 8.0);
  EXPECT_EQ(two.worker, (std::vector<int>{1, 0, 0, 1}));
}

TEST(Schedule, RefusesNoWorkersAndNegativeCosts) {
  EXPECT_THROW(SimulateLongestFirst({1}, 0), Error);
  EXPECT_THROW(SimulateLongestFirst({1, -2}, 2), Error);
}

TEST(WorkQueue, OneProcessRunsLongestFirstAndKeepsItemOrder) {
  ASSERT_EQ(Current().size, 1);
  std::vector<WorkItem> items = {{"a", 1}, {"b", 5}, {"c", 3}};
  std::vector<int> ran;
  const std::vector<ItemRun> runs = RunItems(items, [&](int i) {
    ran.push_back(i);
    return items[i].name + "!";
  });
  EXPECT_EQ(ran, (std::vector<int>{1, 2, 0}));
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[0].result, "a!");
  EXPECT_EQ(runs[1].result, "b!");
  EXPECT_EQ(runs[2].result, "c!");
  // An item's error reaches the caller in one process.
  EXPECT_THROW(RunItems(items, [](int i) -> std::string { throw Error("item " + std::to_string(i)); }), Error);
}

int FilesIn(const std::filesystem::path& dir, const std::string& extension) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir, ec)) n += e.path().extension() == extension;
  return n;
}

// A job stopped by an item's error keeps the items that finished; the same job again (same what
// and settings) takes them instead of running them, item by item and round by round; other
// settings, or none, run everything; Done() removes what was kept.
TEST(WorkQueue, FinishedItemsAreKeptForARerunWithTheSameSettings) {
  ASSERT_EQ(Current().size, 1);
  testing::TempDir dir;
  const std::vector<WorkItem> items = {{"a", 1}, {"b", 5}, {"c", 3}};
  std::vector<int> ran;
  bool fail_c = true;
  auto job = [&](const std::string& settings, bool done) {
    ran.clear();
    KeepFinishedItems keep(dir / "kept", "test job", settings);
    // Two rounds of the same names: kept apart by their occurrence. Inside an item of the first, a
    // round of its own, part of that item (not kept on its own).
    const std::vector<ItemRun> first = RunItems(items, [&](int i) {
      ran.push_back(i);
      if (i == 2 && fail_c) throw Error("c fails");
      const std::vector<ItemRun> inner = RunItems({{"inner", 1}}, [](int) { return std::string("in"); });
      return items[i].name + "1" + inner[0].result;
    });
    const std::vector<ItemRun> second = RunItems(items, [&](int i) {
      ran.push_back(10 + i);
      return items[i].name + "2";
    });
    if (done) keep.Done();
    std::vector<std::string> results;
    for (const auto& r : first) results.push_back(r.result + (r.kept ? " kept" : ""));
    for (const auto& r : second) results.push_back(r.result + (r.kept ? " kept" : ""));
    return std::make_pair(keep.dir(), results);
  };
  // Longest first: b, then c fails; a never ran.
  EXPECT_THROW(job("threads = 1", false), Error);
  EXPECT_EQ(ran, (std::vector<int>{1, 2}));
  std::filesystem::path kept_dir;
  for (const auto& e : std::filesystem::directory_iterator(dir / "kept")) kept_dir = e.path();
  ASSERT_FALSE(kept_dir.empty());
  EXPECT_EQ(FilesIn(kept_dir, ".item"), 1) << "b alone finished";
  // Again: b is taken as kept; c and a run, then the second round.
  fail_c = false;
  auto [folder, results] = job("threads = 1", false);
  EXPECT_EQ(folder, kept_dir);
  EXPECT_EQ(ran, (std::vector<int>{2, 0, 11, 12, 10}));
  EXPECT_EQ(results, (std::vector<std::string>{"a1in", "b1in kept", "c1in", "a2", "b2", "c2"}));
  EXPECT_EQ(FilesIn(kept_dir, ".item"), 6) << "both rounds' items, not the inner rounds";
  // A third time, everything kept: nothing runs, the same results.
  std::tie(folder, results) = job("threads = 1", true);
  EXPECT_TRUE(ran.empty());
  EXPECT_EQ(results, (std::vector<std::string>{"a1in kept", "b1in kept", "c1in kept", "a2 kept", "b2 kept", "c2 kept"}));
  EXPECT_FALSE(std::filesystem::exists(dir / "kept")) << "Done() removes what was kept (and the folder it made)";
  // A kept file cut short is run again; other settings keep apart; no settings keep nothing.
  job("threads = 1", false);
  for (const auto& e : std::filesystem::directory_iterator(kept_dir))
    if (e.path().extension() == ".item") std::filesystem::resize_file(e.path(), 10);
  std::tie(folder, results) = job("threads = 1", false);
  EXPECT_EQ(ran.size(), 6u) << "every cut-short item runs again";
  std::tie(folder, results) = job("threads = 2", false);
  EXPECT_NE(folder, kept_dir);
  EXPECT_EQ(ran.size(), 6u);
  std::tie(folder, results) = job("", false);
  EXPECT_TRUE(folder.empty());
  EXPECT_EQ(ran.size(), 6u);
}

// The helper job under mpirun with `ranks` ranks (two cores here: oversubscribed beyond them).
// Under AddressSanitizer the leak check is off for the job: Open MPI keeps what its plugins
// allocate until exit (and unloads them first, so no suppression can name them); the queue's
// own allocations are checked by the one-process test above.
testing::CommandResult RunRanks(int ranks, const std::string& env = "") {
  const std::string helper = std::string(testing::BinaryDir()) + "/tests/dist_work_queue_ranks";
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string no_leaks = asan ? "ASAN_OPTIONS='" + std::string(asan) + ":detect_leaks=0' " : "";
  return testing::Run(no_leaks + env + " mpirun --oversubscribe --allow-run-as-root -np " + std::to_string(ranks) + " " + helper);
}

struct Parsed {
  std::map<int, std::string> results;
  std::map<int, int> rank_of;
  int ranks_used = 0;
  int kept = 0;  // items taken from the run before
};

Parsed Parse(const std::string& out) {
  Parsed p;
  std::istringstream in(out);
  std::string word;
  while (in >> word) {
    if (word == "result") {
      int i = -1, r = -1;
      std::string value, rank_word;
      in >> i >> value >> rank_word >> r;
      p.results[i] = value;
      p.rank_of[i] = r;
      int kept = 0;
      if (in >> word >> kept && word == "kept") p.kept += kept;
    } else if (word == "ranks") {
      in >> p.ranks_used;
    }
  }
  return p;
}

TEST(WorkQueueMpi, SameResultsOverOneTwoAndThreeRanks) {
  if (!BuiltWithMpi()) GTEST_SKIP() << "built without MPI (MMT_WITH_MPI=OFF)";
  const testing::CommandResult one = RunRanks(1);
  ASSERT_EQ(one.code, 0) << one.out;
  const Parsed p1 = Parse(one.out);
  ASSERT_EQ(p1.results.size(), 7u) << one.out;
  for (int ranks : {2, 3}) {
    const testing::CommandResult r = RunRanks(ranks);
    ASSERT_EQ(r.code, 0) << r.out;
    const Parsed p = Parse(r.out);
    EXPECT_EQ(p.results, p1.results) << ranks << " ranks:\n" << r.out;
    // Every rank took items: 7 items of 30-210 ms leave none idle.
    EXPECT_EQ(p.ranks_used, ranks) << r.out;
    // The longest item is handed out first, so it never waits behind a short one: with two ranks
    // the two longest run at once, on different ranks.
    EXPECT_NE(p.rank_of.at(6), p.rank_of.at(5)) << r.out;
  }
}

TEST(WorkQueueMpi, AFailingItemEndsTheJobNamingRankAndItem) {
  if (!BuiltWithMpi()) GTEST_SKIP() << "built without MPI (MMT_WITH_MPI=OFF)";
  const auto t0 = std::chrono::steady_clock::now();
  const testing::CommandResult r = RunRanks(2, "MMT_TEST_FAIL_ITEM=2");
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("work item 'item 2': item 2 failed on purpose"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rank "), std::string::npos) << r.out;
  EXPECT_LT(s, 30.0) << "the job took " << s << " s to end";
}

// A rank killed in the middle of a job that keeps its items (as mmt bench model and the others
// do): the job ends, the items that had finished stay kept, and the same job again takes them
// instead of running them, with the results of a job that ran through.
TEST(WorkQueueMpi, AKilledRankLeavesTheFinishedItemsKeptAndTheRerunTakesThem) {
  if (!BuiltWithMpi()) GTEST_SKIP() << "built without MPI (MMT_WITH_MPI=OFF)";
  testing::TempDir dir;
  const std::filesystem::path base = dir / "kept";
  const std::string keep = "MMT_TEST_KEEP_DIR=" + base.string();
  const Parsed reference = Parse(RunRanks(1).out);
  ASSERT_EQ(reference.results.size(), 7u);
  // Item 0, the shortest, is handed out last: by then at least five of the other six are done
  // (the longest first on two ranks: 6 5 | 4 3 | then 2 and 1, one of them finished).
  const testing::CommandResult killed = RunRanks(2, keep + " MMT_TEST_KILL_ITEM=0");
  EXPECT_NE(killed.code, 0) << killed.out;
  int kept_files = 0;
  for (const auto& e : std::filesystem::directory_iterator(base)) kept_files += FilesIn(e.path(), ".item");
  EXPECT_GE(kept_files, 5) << killed.out;
  EXPECT_LE(kept_files, 6) << "item 0 never finished";
  const testing::CommandResult again = RunRanks(2, keep);
  ASSERT_EQ(again.code, 0) << again.out;
  const Parsed p = Parse(again.out);
  EXPECT_EQ(p.results, reference.results) << again.out;
  EXPECT_EQ(p.kept, kept_files) << again.out;
  EXPECT_NE(again.out.find("work items kept from the run before"), std::string::npos) << again.out;
  EXPECT_FALSE(std::filesystem::exists(base)) << "the finished job removed what it kept";
}

// Rank 0 keeps the queue and works on items too; when it dies, only its own note tells which item
// it was on, and rank 1 prints it as the launcher stops it: with the job's items kept (the note in
// their folder) and without (in the temporary folder under the job's id).
TEST(WorkQueueMpi, ADeadRankZeroIsNamedWithItsItemByRankOne) {
  if (!BuiltWithMpi()) GTEST_SKIP() << "built without MPI (MMT_WITH_MPI=OFF)";
  for (const bool keeping : {false, true}) {
    SCOPED_TRACE(keeping ? "items kept" : "items not kept");
    testing::TempDir dir;
    const std::filesystem::path base = dir / "kept";
    const testing::CommandResult r = RunRanks(2, "MMT_TEST_KILL_RANK0=1" + (keeping ? " MMT_TEST_KEEP_DIR=" + base.string() : ""));
    EXPECT_NE(r.code, 0) << r.out;
    const std::string said = "helper: rank 0 kills itself on item ";
    const size_t at = r.out.find(said);
    ASSERT_NE(at, std::string::npos) << r.out;
    const int item = std::atoi(r.out.c_str() + at + said.size());
    const std::string named = ") was on work item 'item " + std::to_string(item) + "'";
    const size_t line = r.out.find(named);
    ASSERT_NE(line, std::string::npos) << r.out;
    const size_t line_start = r.out.rfind('\n', line) + 1;  // npos + 1: the first line
    EXPECT_EQ(r.out.compare(line_start, 13, "mmt: rank 0 ("), 0) << r.out;
    // Rank 1 removed the note it printed, and with it the kept items' folder that only the note
    // was in (rank 0 died on the first item handed out, before any finished).
    if (keeping) EXPECT_FALSE(std::filesystem::exists(base)) << r.out;
  }
}

}  // namespace
}  // namespace mmt::dist
