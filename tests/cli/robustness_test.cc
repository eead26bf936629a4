// Runs that lose nothing when they fail: mmt track and mmt render killed at random moments leave
// complete files only, and the rerun resumes from the complete frames to the uninterrupted run's
// result.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <random>
#include <string>
#include <vector>

#include "../support/mmt_command.h"
#include "../support/small_capture.h"
#include "../support/temp_dir.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"
#include "mmt/motion/bvh.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::CommandResult;
using testing::Mmt;
using testing::SmallCapture;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Every file under `dir` but the temporaries (hidden, ".tmp-" in the name) is complete: JSON
// parses, CSV rows have the header's columns and end in a newline, BVH and rig files read, PNGs
// decode, an MP4 opens with frames. Returns the temporaries found.
int ExpectCompleteFiles(const fs::path& dir) {
  int temporaries = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const fs::path& p = e.path();
    if (IsTemporaryName(p.filename().string())) {
      ++temporaries;
      continue;
    }
    const std::string ext = p.extension().string();
    if (ext == ".json") {
      EXPECT_FALSE(nlohmann::json::parse(ReadTextFile(p), nullptr, false).is_discarded()) << p;
    } else if (ext == ".csv" || ext == ".txt") {
      const std::string text = ReadTextFile(p);
      if (text.empty()) {
        ADD_FAILURE() << p << ": empty";
        continue;
      }
      EXPECT_EQ(text.back(), '\n') << p;
      if (ext == ".csv") {
        const auto lines = SplitLines(text);
        const auto columns = std::count(lines[0].begin(), lines[0].end(), ',');
        for (const auto& line : lines)
          if (!line.empty()) EXPECT_EQ(std::count(line.begin(), line.end(), ','), columns) << p << ": " << line;
      }
    } else if (ext == ".bvh") {
      EXPECT_NO_THROW(motion::ReadBvh(p)) << p;
    } else if (ext == ".yaml") {
      EXPECT_NO_THROW(capture::ReadRig(p)) << p;
    } else if (ext == ".png") {
      EXPECT_FALSE(cv::imread(p.string(), cv::IMREAD_UNCHANGED).empty()) << p;
    } else if (ext == ".mp4") {
      cv::VideoCapture v(p.string());
      EXPECT_TRUE(v.isOpened()) << p;
      EXPECT_GT(v.get(cv::CAP_PROP_FRAME_COUNT), 0) << p;
    } else {
      ADD_FAILURE() << p << ": an output this test does not know how to check";
    }
  }
  return temporaries;
}

int CountFiles(const fs::path& dir, const std::string& ext) {
  int n = 0;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().extension() == ext && !IsTemporaryName(e.path().filename().string());
  return n;
}

std::string Join(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

// Random moments, reproducible: MMT_KILL_SEED replays a run's (printed) seed.
std::mt19937 KillClock() {
  const char* env = std::getenv("MMT_KILL_SEED");
  const unsigned seed = env ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : std::random_device{}();
  std::printf("kill moments: MMT_KILL_SEED=%u\n", seed);
  return std::mt19937(seed);
}

// Runs `args` to the end, watching `record_dir`: when the first frame was complete, and the end.
struct Timeline {
  double first_s = 0, end_s = 0;
};
Timeline Watch(const std::vector<std::string>& args, const fs::path& record_dir) {
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = testing::SpawnMmt(args);
  Timeline t;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (t.first_s == 0 && CountFiles(record_dir, ".json") > 0) t.first_s = Seconds(t0);
    usleep(2000);
  }
  t.end_s = Seconds(t0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Join(args);
  if (t.first_s == 0) t.first_s = t.end_s;
  return t;
}

struct KillOutcome {
  bool killed = false;  // SIGKILL ended it (it had not finished)
  int records = 0;  // frames complete when it died
};

// Spawns `args` and kills it `delay_s` after its start, or, with `after_first`, after its first
// frame is complete; then checks what it left behind.
KillOutcome KillAt(const std::vector<std::string>& args, double delay_s, bool after_first, const fs::path& out_dir, const fs::path& record_dir) {
  const pid_t pid = testing::SpawnMmt(args);
  EXPECT_GT(pid, 0);
  int status = 0;
  bool ended = false;
  if (after_first) {
    while (CountFiles(record_dir, ".json") == 0 && !(ended = waitpid(pid, &status, WNOHANG) != 0)) usleep(1000);
  }
  if (!ended) {
    usleep(static_cast<useconds_t>(delay_s * 1e6));
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  }
  KillOutcome k;
  k.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  if (fs::exists(out_dir)) ExpectCompleteFiles(out_dir);
  k.records = CountFiles(record_dir, ".json");
  return k;
}

// Six runs of `args(out)` killed at random moments: even ones before the first frame is complete
// (from 30 % of the time the reference took to it), odd ones while the frames are made and written
// (after the first, up to the time the rest took). After each, `rerun(k, out, outcome)` checks what
// the rerun makes of what was left. Returns how many kills landed before the end.
template <typename Args, typename Rerun>
int KillSeries(const char* what, const Args& args, const fs::path& dir, const std::string& record_subdir, const Timeline& ref, const Rerun& rerun) {
  std::mt19937 clock = KillClock();
  std::uniform_real_distribution<double> before(0.3 * ref.first_s, ref.first_s), during(0, 0.95 * (ref.end_s - ref.first_s));
  int killed = 0, mid_run = 0;
  std::string log;
  for (int k = 0; k < 6; ++k) {
    const fs::path out = dir / ("kill" + std::to_string(k));
    const bool after_first = k % 2;
    double delay = after_first ? during(clock) : before(clock);
    KillOutcome o = KillAt(args(out), delay, after_first, out, out / record_subdir);
    // A busy machine can make a run finish before its moment: try again sooner, twice at most.
    for (int retry = 0; retry < 2 && !o.killed; ++retry) {
      fs::remove_all(out);
      delay *= 0.5;
      o = KillAt(args(out), delay, after_first, out, out / record_subdir);
    }
    killed += o.killed;
    mid_run += o.killed && o.records > 0 && o.records < 20;
    log += " " + std::to_string(o.records);
    rerun(k, out, o);
  }
  std::printf(
      "%s: reference %.2f s (first frame complete at %.2f s); %d of 6 kills landed before the end (%d with some but not all frames complete); frames "
      "complete:%s\n",
      what, ref.end_s, ref.first_s, killed, mid_run, log.c_str());
  return killed;
}

TEST(Robustness, KilledTrackLeavesCompleteFilesAndResumes) {
  const fs::path cap = SmallCapture();
  testing::TempDir dir;
  auto args = [&](const fs::path& out) {
    return std::vector<std::string>{
        "track", "--capture", cap.string(), "--sequence", "throw", "--truth", "model", "--threads", "1", "--out", (out / "motion.bvh").string()};
  };
  const Timeline ref = Watch(args(dir / "ref"), dir / "ref" / "motion.frames");
  const std::string ref_poses = ReadTextFile(dir / "ref" / "motion.poses.csv");
  EXPECT_EQ(SplitLines(ref_poses).size(), 21u) << "header and 20 frames";

  const int killed = KillSeries("track", args, dir.path(), "motion.frames", ref, [&](int k, const fs::path& out, const KillOutcome& o) {
    // The rerun resumes after the complete frames and ends where the uninterrupted run ended.
    const CommandResult r = Mmt(Join(args(out)));
    ASSERT_EQ(r.code, 0) << r.out;
    if (o.records > 0) EXPECT_NE(r.out.find("resuming at frame " + std::to_string(o.records)), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(ReadTextFile(out / "motion.json"));
    EXPECT_EQ(j["resumed_frames"], o.records);
    EXPECT_EQ(j["frames"], 20);
    EXPECT_EQ(ReadTextFile(out / "motion.poses.csv"), ref_poses) << "kill " << k;
    EXPECT_EQ(ExpectCompleteFiles(out), 0) << "the rerun clears what the killed run left";
  });
  EXPECT_GE(killed, 3);
  // Other settings start over instead of resuming from frames they did not make.
  const CommandResult other = Mmt(Join(args(dir / "ref")) + " --iterations 4 --count 3");
  ASSERT_EQ(other.code, 0) << other.out;
  EXPECT_EQ(other.out.find("resuming"), std::string::npos) << other.out;
  EXPECT_EQ(CountFiles(dir / "ref" / "motion.frames", ".json"), 3);
}

TEST(Robustness, KilledRenderLeavesCompleteFilesAndResumes) {
  const fs::path cap = SmallCapture();
  testing::TempDir dir;
  const std::string motion = (cap / "truth" / "throw" / "motion.bvh").string();
  auto args = [&](const fs::path& out) {
    return std::vector<std::string>{"render",          "--truth", "--source", (cap / "turntable").string(),
                                    "--motion",        motion,    "--camera", "orbit",
                                    "--source-frames", "6",       "--out",    out.string()};
  };
  const Timeline ref = Watch(args(dir / "ref"), dir / "ref" / "record");
  const auto ref_json = nlohmann::json::parse(ReadTextFile(dir / "ref" / "render.json"));
  ASSERT_EQ(ref_json["metrics"]["frames"], 20);

  const int killed = KillSeries("render", args, dir.path(), "record", ref, [&](int k, const fs::path& out, const KillOutcome& o) {
    const CommandResult r = Mmt(Join(args(out)));
    ASSERT_EQ(r.code, 0) << r.out;
    if (o.records > 0) EXPECT_NE(r.out.find(std::to_string(o.records) + " of 20 frames complete"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(ReadTextFile(out / "render.json"));
    EXPECT_EQ(j["metrics"]["resumed_frames"], o.records);
    EXPECT_NEAR(j["metrics"]["psnr_db"].get<double>(), ref_json["metrics"]["psnr_db"].get<double>(), 1e-9);
    EXPECT_EQ(j["metrics"]["hole_fraction"], ref_json["metrics"]["hole_fraction"]);
    // Every frame is the uninterrupted run's, pixel for pixel; the video holds all 20.
    for (int f = 0; f < 20; ++f) {
      char name[16];
      std::snprintf(name, sizeof(name), "%06d.png", f);
      const cv::Mat a = cv::imread((dir / "ref" / "frames" / name).string()), b = cv::imread((out / "frames" / name).string());
      ASSERT_FALSE(b.empty()) << name;
      EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "kill " << k << ", frame " << f;
    }
    cv::VideoCapture video((out / "video.mp4").string());
    EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_COUNT), 20);
    EXPECT_EQ(ExpectCompleteFiles(out), 0) << "the rerun clears what the killed run left";
  });
  EXPECT_GE(killed, 3);
  // A rerun of a complete folder renders nothing; other settings start over.
  const CommandResult again = Mmt(Join(args(dir / "ref")));
  ASSERT_EQ(again.code, 0) << again.out;
  EXPECT_NE(again.out.find("20 of 20 frames complete"), std::string::npos) << again.out;
  const CommandResult other = Mmt(Join(args(dir / "ref")) + " --n 1 --frames 2 --no-video");
  ASSERT_EQ(other.code, 0) << other.out;
  EXPECT_EQ(other.out.find("frames complete"), std::string::npos) << other.out;
  EXPECT_EQ(CountFiles(dir / "ref" / "frames", ".png"), 2);
  EXPECT_FALSE(fs::exists(dir / "ref" / "video.mp4"));
}

}  // namespace
}  // namespace mmt
