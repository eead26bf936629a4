#include "mmt/bench/motion.h"

#include <unistd.h>
#include <algorithm>

#include "mmt/body/exercise.h"
#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/synth/scene.h"

namespace mmt::bench {
BenchReport BenchMotion(const BenchMotionOptions& o) {
  if (o.repeats < 1) throw Error("bench motion: repeats must be at least 1");
  namespace fs = std::filesystem;
  const std::filesystem::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const body::BodyModel model = body::MakeBodyModel(scene.subjects.front().dims, scene.subjects.front().name);
  fs::path file = o.file;
  fs::path temp;
  if (file.empty()) {
    std::vector<body::Pose> poses;
    for (int j = 0; j < body::kNumJoints; ++j) {
      for (const auto& p : body::ExerciseMotion(model, j, 60)) poses.push_back(p);
    }
    temp = fs::temp_directory_path() / ("mmt-bench-motion-" + std::to_string(::getpid()) + ".bvh");
    motion::WriteBvh(motion::ModelMotionToClip(model, poses, 1.0 / 30), temp);
    file = temp;
  }
  motion::LoadMotionOptions lo;
  lo.asf = o.asf;

  std::vector<double> read_ms, retarget_ms, fk_ms;
  motion::MotionClip clip;
  motion::RetargetReport rr;
  std::vector<body::Pose> poses;
  for (int r = 0; r < o.repeats; ++r) {
    Timer t;
    clip = motion::LoadMotion(file, lo);
    read_ms.push_back(t.ElapsedMs());
    t.Reset();
    poses = motion::RetargetToModel(clip, model, {}, &rr);
    retarget_ms.push_back(t.ElapsedMs());
    t.Reset();
    double checksum = 0;
    for (const auto& p : poses) checksum += body::WorldFromParts(model, p)[body::kLowerLegR].translation.x();
    fk_ms.push_back(t.ElapsedMs());
    if (!std::isfinite(checksum)) throw Error("bench motion: forward kinematics produced a non-finite value");
  }
  const auto bytes = static_cast<double>(fs::file_size(file));
  if (!temp.empty()) fs::remove(temp);

  BenchReport rep;
  rep.stage = "motion";
  rep.scene = o.file.empty() ? "built-in exercise motion (480 frames)" : o.file.string();
  rep.SetConfig("file", o.file.empty() ? std::string("built-in") : o.file.string());
  rep.SetConfig("repeats", static_cast<int64_t>(o.repeats));
  rep.SetConfig("scene", scene_path.string());
  rep.SetConfig("model", model.name);
  const double frames = std::max(1, clip.num_frames());
  rep.SetMetric("frames", clip.num_frames());
  rep.SetMetric("joints", static_cast<double>(clip.joints.size()));
  rep.SetMetric("read_mb_per_s", bytes / 1e6 / (Median(read_ms) / 1e3));
  rep.SetMetric("retarget_us_per_frame", Median(retarget_ms) * 1e3 / frames);
  rep.SetMetric("fk_us_per_pose", Median(fk_ms) * 1e3 / frames);
  double hinge = 0;
  for (double h : rr.hinge_residual_deg_mean) hinge += h / 4;
  rep.SetMetric("hinge_residual_deg_mean", hinge);
  rep.SetTiming("read", Median(read_ms));
  rep.SetTiming("retarget", Median(retarget_ms));
  rep.SetTiming("fk", Median(fk_ms));
  return rep;
}

}  // namespace mmt::bench
