// mmt bench all, model, track and render, and mmt render, spread over MPI ranks (docs/scale.md):
// the same figures alone and under mpirun with two and three ranks (bitwise, every accuracy key of every stage's JSON), the
// times labelled with their rank, every chart drawn; a rank killed mid-run ends the job naming the item it ran, leaves no
// report half-written, and the same command again resumes from the stages that finished.

#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "../support/mmt_command.h"
#include "../support/paths.h"
#include "../support/temp_dir.h"
#include "mmt/core/atomic_file.h"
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
    // Every chart drawn alone is drawn too, whichever rank ran its stage.
    for (const auto& e : fs::recursive_directory_iterator(dir / "alone")) {
      if (e.path().extension() != ".png") continue;
      const fs::path relative = fs::relative(e.path(), dir / "alone");
      EXPECT_TRUE(fs::exists(dir / run / relative)) << ranks << " ranks: no " << relative;
    }
  }
}

// The accuracy keys of one report, as its JSON's text writes them.
std::map<std::string, std::string> ReportAccuracy(const fs::path& json) {
  std::map<std::string, std::string> keys;
  const auto j = nlohmann::json::parse(ReadTextFile(json));
  for (const auto& [k, v] : j["metrics"].items())
    if (!IsTiming(k)) keys[k] = v.dump();
  return keys;
}

// mmt bench model spreads a build's turntable and then its joints' exercises as work items, mmt
// bench track its runs (the estimated model's, the strategies', the sweep's points), mmt render
// its frames in chunks, mmt bench render its variants and the estimated pipeline: the same figures, the same model and the same frames alone and on
// three ranks.
TEST(Ranks, BenchModelTrackRenderAndBenchRenderSameFiguresAloneAndOnThreeRanks) {
  testing::TempDir dir;
  const std::string scene = (fs::path(testing::SourceDir()) / "datasets_synthetic/scenes/demo_quick.yaml").string();
  auto run = [&](const std::string& name, const std::string& launcher) {
    const fs::path out = dir / name;
    const std::string common = " --scene " + scene + " --subjects subject1 --effects-scene none --threads 1 --cache " + (dir / "cache").string() +
                               " --model-dir " + (out / "models").string();
    const CommandResult model = Mmt("bench model --quick --no-sweep" + common + " --json " + (out / "model.json").string(), launcher);
    EXPECT_EQ(model.code, 0) << model.out;
    const CommandResult track =
        Mmt("bench track --motions throw --compare hierarchical,all_at_once --compare-motions throw --max-frames 4 "
            "--sweep-frames 3 --sweep-strategies hierarchical --sweep-dir " +
                (out / "sweep").string() + common + " --json " + (out / "track.json").string(),
            launcher);
    EXPECT_EQ(track.code, 0) << track.out;
    // The true subject rendered along the throw by the orbiting camera, its frames in chunks.
    const fs::path cap = dir / "cache/demo_quick/subject1";
    const CommandResult render = Mmt("render --truth --source " + (cap / "turntable").string() + " --motion " +
                                         (cap / "truth/throw/motion.bvh").string() + " --camera orbit --frames 9 --out " + (out / "render").string(),
                                     launcher);
    EXPECT_EQ(render.code, 0) << render.out;
    // bench render: its variants and the estimated pipeline (the model above) as items.
    const CommandResult bench_render = Mmt("bench render --scene " + scene + " --frames 2 --source-frames 6 --no-superres --threads 1 --cache " +
                                               (dir / "cache").string() + " --model-dir " + (out / "models").string() + " --figure-dir " +
                                               (out / "figures").string() + " --json " + (out / "bench_render.json").string(),
                                           launcher);
    EXPECT_EQ(bench_render.code, 0) << bench_render.out;
    return model.out + track.out + render.out + bench_render.out;
  };
  run("alone", "");
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto model = ReportAccuracy(dir / "alone/model.json"), track = ReportAccuracy(dir / "alone/track.json");
  const auto render = ReportAccuracy(dir / "alone/render/render.json");
  const auto bench_render = ReportAccuracy(dir / "alone/bench_render.json");
  ASSERT_GT(bench_render.size(), 40u);
  ASSERT_FALSE(std::isnan(nlohmann::json::parse(ReadTextFile(dir / "alone/bench_render.json"))["metrics"].value("psnr_db_estimated", NAN)));
  ASSERT_GT(model.size(), 20u);
  ASSERT_GT(track.size(), 20u);
  ASSERT_GT(render.size(), 9u);  // psnr_db of every frame among them
  const std::string model_yaml = ReadTextFile(dir / "alone/models/demo_quick/subject1/model.yaml");
  // Three ranks (two, checked by hand, and the queue's two-rank runs are in the test above: this
  // one's capture and models take a minute a run under CI).
  for (const int ranks : {3}) {
    const std::string name = "np" + std::to_string(ranks);
    const std::string out = run(name, std::string(kMpirun) + " -np " + std::to_string(ranks));
    ASSERT_FALSE(::testing::Test::HasFailure());
    EXPECT_EQ(ReportAccuracy(dir / name / "model.json"), model) << ranks << " ranks";
    EXPECT_EQ(ReportAccuracy(dir / name / "track.json"), track) << ranks << " ranks";
    EXPECT_EQ(ReadTextFile(dir / name / "models/demo_quick/subject1/model.yaml"), model_yaml) << ranks << " ranks: the model differs";
    EXPECT_TRUE(fs::exists(dir / name / "sweep/track_sweep.csv"));
    EXPECT_EQ(ReportAccuracy(dir / name / "render/render.json"), render) << ranks << " ranks";
    for (int f = 0; f < 9; ++f) {
      const std::string png = "render/frames/00000" + std::to_string(f) + ".png";
      EXPECT_EQ(ReadTextFile(dir / name / png), ReadTextFile(dir / "alone" / png)) << ranks << " ranks: " << png << " differs";
    }
    EXPECT_TRUE(fs::exists(dir / name / "render/video.mp4"));
    EXPECT_EQ(ReportAccuracy(dir / name / "bench_render.json"), bench_render) << ranks << " ranks";
    for (const char* f : {"figures/images/render_fig5.png", "figures/images/render_decomposition.png", "figures/render_decomposition.csv"})
      EXPECT_TRUE(fs::exists(dir / name / f)) << f;
    // The items' times are printed with the rank that ran them, and more than rank 0 ran some.
    EXPECT_NE(out.find("(rank 1)"), std::string::npos) << out;
  }
}

// `mpirun -np 2 mmt ARGS` in the background, its output to `log` and, once it ends, its exit status
// to `rc` (files, so that nothing holds the pipe Run reads to its end).
void StartOnTwoRanks(const std::string& args, const fs::path& log, const fs::path& rc) {
  testing::Run("(" + std::string(kMpirun) + " -np 2 " + testing::MmtExecutable() + " " + args + " > " + log.string() + " 2>&1; echo $? > " +
               rc.string() + ") < /dev/null > /dev/null 2>&1 &");
}

// Whether the background job wrote its exit status within `limit`.
bool EndsWithin(const fs::path& rc, std::chrono::seconds limit) {
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(rc) && std::chrono::steady_clock::now() - start < limit) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  return fs::exists(rc);
}

TEST(Ranks, AKilledRankEndsTheJobAndTheRerunResumes) {
  testing::TempDir dir;
  const fs::path out = dir / "run", log = dir / "log.txt", rc = dir / "rc.txt";
  const std::string exe = testing::MmtExecutable();
  StartOnTwoRanks(Args(dir, "run"), log, rc);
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
  ASSERT_TRUE(EndsWithin(rc, std::chrono::seconds(60))) << "the job did not end within 60 s of the kill";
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

// mmt bench model over two ranks, a rank killed once the turntable and a few exercises have
// finished: the job ends without its report, and the same command again (alone) takes the
// finished items from what the job kept (<cache>/.kept_items) instead of building them again,
// with the figures and the model of a run that went through; once done it removes them.
TEST(Ranks, AKilledBenchModelResumesFromItsFinishedItems) {
  testing::TempDir dir;
  // A tiny world (small images, eight frames a sequence): its figures matter only as equal or not.
  const std::string scene = (dir / "tiny.yaml").string();
  WriteFileAtomic(scene,
                  "name: tiny_model\nseed: 11\nfps: 30\n"
                  "rig: {cameras: 8, radius_m: 3.5, height_m: 1.3, look_at: [0.0, 0.0, 0.95], focal_px: 150, width: 160, height: 120}\n"
                  "subjects:\n  - {name: subject1, base: subject1, cell_m: 0.015, target_edge_m: 0.025}\n"
                  "sequences:\n  - {name: turntable, type: turntable, frames: 8}\n  - {name: exercise, type: exercises, frames: 8}\n");
  const fs::path kept = dir / "cache/.kept_items";
  auto args = [&](const std::string& run) {
    return "bench model --quick --no-sweep --scene " + scene + " --subjects subject1 --effects-scene none --threads 1 --cache " +
           (dir / "cache").string() + " --model-dir " + (dir / (run + "_models")).string() + " --json " + (dir / (run + ".json")).string();
  };
  const CommandResult reference = Mmt(args("reference"));
  ASSERT_EQ(reference.code, 0) << reference.out;
  ASSERT_FALSE(fs::exists(kept) && !fs::is_empty(kept)) << "a job that went through keeps nothing";
  int items = 0;  // the turntable and each joint's exercise, timed as items.<round>.<item>
  const nlohmann::json report = nlohmann::json::parse(ReadTextFile(dir / "reference.json"));
  for (const auto& [k, v] : report["timings_ms"].items()) items += k.rfind("items.", 0) == 0;
  ASSERT_GE(items, 8);
  auto kept_items = [&] {
    int n = 0;
    std::error_code ec;
    for (const auto& job : fs::directory_iterator(kept, ec))
      for (const auto& e : fs::directory_iterator(job.path(), ec)) n += e.path().extension() == ".item";
    return n;
  };
  const fs::path log = dir / "log.txt", rc = dir / "rc.txt";
  const std::string exe = testing::MmtExecutable();
  StartOnTwoRanks(args("run"), log, rc);
  const auto start = std::chrono::steady_clock::now();
  while (kept_items() < 4 && !fs::exists(rc) && std::chrono::steady_clock::now() - start < std::chrono::seconds(300))
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_GE(kept_items(), 4) << ReadTextFile(log);
  const CommandResult pids = testing::Run("pgrep -n -f '^" + exe + " bench model.*" + (dir / "run.json").string() + "'");
  ASSERT_EQ(pids.code, 0) << pids.out;
  ASSERT_EQ(::kill(std::stoi(pids.out), SIGKILL), 0);
  ASSERT_TRUE(EndsWithin(rc, std::chrono::seconds(60))) << "the job did not end within 60 s of the kill";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the rc file written, the log closed
  EXPECT_NE(std::stoi(ReadTextFile(rc)), 0) << ReadTextFile(log);
  EXPECT_FALSE(fs::exists(dir / "run.json")) << "no report from a job that stopped";
  const int kept_before = kept_items();
  ASSERT_GE(kept_before, 4);
  ASSERT_LT(kept_before, items) << "the kill came after every item had finished";

  const CommandResult again = Mmt(args("run"));
  ASSERT_EQ(again.code, 0) << again.out;
  const std::regex said("mmt: ([0-9]+) of ([0-9]+) work items kept from the run before");
  int taken = 0;
  for (auto it = std::sregex_iterator(again.out.begin(), again.out.end(), said); it != std::sregex_iterator(); ++it) taken += std::stoi((*it)[1]);
  EXPECT_EQ(taken, kept_before) << again.out;
  EXPECT_EQ(ReportAccuracy(dir / "run.json"), ReportAccuracy(dir / "reference.json"));
  EXPECT_EQ(ReadTextFile(dir / "run_models/tiny_model/subject1/model.yaml"), ReadTextFile(dir / "reference_models/tiny_model/subject1/model.yaml"));
  EXPECT_EQ(kept_items(), 0) << "the job that went through removed what was kept";
}

}  // namespace
}  // namespace mmt
