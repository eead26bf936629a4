// mmt bench all spread over MPI ranks (docs/scale.md): the same figures alone and under mpirun
// with two and three ranks (bitwise, every accuracy key of every stage's JSON), the stages' times
// labelled with their rank; a rank killed mid-run ends the job naming the item it ran, leaves no
// report half-written, and the same command again resumes from the stages that finished.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "../support/mmt_command.h"
#include "../support/temp_dir.h"
#include "mmt/core/text.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::Mmt;

// Six of the eight stages (the model and the mesh, which needs models, take two thirds of the
// quick bench's time and run in Cli.BenchAllQuick): six work items for two or three ranks.
constexpr const char* kStages = "motion,synth,hull,align,track,render";
constexpr const char* kMpirun = "mpirun --oversubscribe --allow-run-as-root";

std::string Args(const testing::TempDir& dir, const std::string& run) {
  return "bench all --quick --threads 1 --stages " + std::string(kStages) + " --out-dir " + (dir / run).string() + " --benchmarks-md " +
         (dir / (run + ".md")).string() + " --cache " + (dir / "cache").string() + " --model-dir " + (dir / (run + "_models")).string();
}

// Keys that are times or rates of time (they differ run to run), by name.
bool IsTiming(const std::string& key) {
  static const std::regex timing("(^|[._])(ms|us|s)(_|$)|ms_|_ms|per_s|speedup|overhead|mb_per|dense_over_hull");
  return std::regex_search(key, timing);
}

// Every stage's accuracy keys, as the JSON's text writes them (so "bitwise" is the text's digits,
// which round-trip the doubles).
std::map<std::string, std::string> AccuracyKeys(const fs::path& out) {
  std::map<std::string, std::string> keys;
  std::stringstream stages(kStages);
  std::string stage;
  while (std::getline(stages, stage, ',')) {
    const auto j = nlohmann::json::parse(ReadTextFile(out / ("bench_" + stage + ".json")));
    for (const auto& [k, v] : j["metrics"].items()) {
      if (!IsTiming(k)) keys[stage + "." + k] = v.dump();
    }
  }
  return keys;
}

TEST(Ranks, BenchAllQuickSameFiguresAloneAndOnTwoAndThreeRanks) {
  testing::TempDir dir;
  const CommandResult alone = Mmt(Args(dir, "alone"));
  ASSERT_EQ(alone.code, 0) << alone.out;
  const auto reference = AccuracyKeys(dir / "alone");
  ASSERT_GT(reference.size(), 60u) << "too few accuracy keys to compare";
  for (const int ranks : {2, 3}) {
    const std::string run = "np" + std::to_string(ranks);
    const CommandResult r = Mmt(Args(dir, run), std::string(kMpirun) + " -np " + std::to_string(ranks));
    ASSERT_EQ(r.code, 0) << r.out;
    const auto keys = AccuracyKeys(dir / run);
    EXPECT_EQ(keys.size(), reference.size());
    int differ = 0;
    for (const auto& [k, v] : reference) {
      const auto it = keys.find(k);
      if (it == keys.end() || it->second != v) {
        if (++differ <= 10) ADD_FAILURE() << ranks << " ranks: " << k << " = " << (it == keys.end() ? "missing" : it->second) << ", alone " << v;
      }
    }
    EXPECT_EQ(differ, 0) << ranks << " ranks";
    // The stages' times are labelled with the rank that ran them, and more than one rank ran some.
    const std::string md = ReadTextFile(dir / (run + ".md"));
    std::set<std::string> labels;
    const std::regex label("\\(rank [0-9]+\\) \\|");
    for (auto it = std::sregex_iterator(md.begin(), md.end(), label); it != std::sregex_iterator(); ++it) labels.insert(it->str());
    EXPECT_GE(labels.size(), 2u) << md;
    EXPECT_FALSE(fs::exists(dir / run / ".bench_all_items")) << "the staged items are moved into place and removed";
  }
}

TEST(Ranks, AKilledRankEndsTheJobAndTheRerunResumes) {
  testing::TempDir dir;
  const fs::path out = dir / "run", log = dir / "log.txt", rc = dir / "rc.txt";
  const std::string exe = testing::MmtExecutable();
  // The job in the background, two ranks (its output to a file, so that nothing holds the pipe
  // Run reads to its end).
  testing::Run("(" + std::string(kMpirun) + " -np 2 " + exe + " " + Args(dir, "run") + " > " + log.string() + " 2>&1; echo $? > " + rc.string() +
               ") < /dev/null > /dev/null 2>&1 &");
  // Once a stage has finished, a rank is killed (the newest of the two mmt processes).
  const auto start = std::chrono::steady_clock::now();
  bool finished_one = false;
  while (!finished_one && std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    if (fs::exists(out / ".bench_all_items")) {
      for (const auto& e : fs::directory_iterator(out / ".bench_all_items")) finished_one = finished_one || fs::exists(e.path() / "report.json");
    }
  }
  ASSERT_TRUE(finished_one) << ReadTextFile(log);
  const CommandResult pids = testing::Run("pgrep -n -f '^" + exe + " bench all.*" + out.string() + " '");
  ASSERT_EQ(pids.code, 0) << pids.out;
  const int pid = std::stoi(pids.out);
  const auto killed_at = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(pid, SIGKILL), 0);
  while (!fs::exists(rc) && std::chrono::steady_clock::now() - killed_at < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(fs::exists(rc)) << "the job did not end within 60 s of the kill";
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  EXPECT_LT(took, 15.0) << "the job ended " << took << " s after the kill";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the rc file written, the log closed
  EXPECT_NE(std::stoi(ReadTextFile(rc)), 0);
  const std::string text = ReadTextFile(log);
  EXPECT_NE(text.find("signal 9"), std::string::npos) << text;  // mpirun names the rank
  EXPECT_NE(text.find("work items in progress (rank"), std::string::npos) << text;  // we name its item
  EXPECT_NE(text.find("'bench all: "), std::string::npos) << text;
  // Nothing half-written: rank 0 writes the reports and the summary only once every stage is done.
  for (const auto& e : fs::directory_iterator(out)) EXPECT_NE(e.path().filename().string().rfind("bench_", 0), 0u) << e.path();
  EXPECT_FALSE(fs::exists(dir / "run.md"));
  // The same command again, alone: the finished stages are kept, the rest run.
  const CommandResult again = Mmt(Args(dir, "run"));
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("(kept from the run before)"), std::string::npos) << again.out;
  std::stringstream stages(kStages);
  std::string stage;
  while (std::getline(stages, stage, ',')) EXPECT_TRUE(fs::exists(out / ("bench_" + stage + ".json"))) << stage;
}

}  // namespace
}  // namespace mmt
