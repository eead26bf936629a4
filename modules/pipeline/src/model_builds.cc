#include "mmt/pipeline/model_builds.h"

#include <cstdio>

#include "mmt/capture/capture_folder.h"
#include "mmt/core/bytes.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"

namespace mmt::pipeline {
namespace fs = std::filesystem;

std::vector<BuiltModel> BuildModels(const std::vector<ModelJob>& jobs) {
  if (jobs.empty()) return {};
  const int rank = dist::Current().rank;
  // The turntables, each with its capture made first where it is missing. Every rank gets every
  // refined hull: the exercises need them wherever they run.
  std::vector<dist::WorkItem> items;
  for (const ModelJob& j : jobs) items.push_back({"model turntable " + j.name, 1});
  const std::vector<dist::ItemRun> tt_runs = dist::RunItemsForAll(items, [&](int i) {
    const model::BuildOptions& o = jobs[i].options;
    const fs::path dir = jobs[i].capture();
    const capture::CaptureFolder cap(dir);
    model::ExerciseSequences(cap, o.exercise_prefix);  // every exercise there before the work starts
    const model::ModelTurntable tt = model::BuildModelTurntable(cap, o, jobs[i].model_dir);
    std::printf("%s: turntable %.1f s%s\n", jobs[i].name.c_str(), tt.ms / 1000, dist::RankLabel(rank).c_str());
    std::fflush(stdout);
    ByteWriter w;
    w.PutString(dir.string());
    w.PutString(model::PackTurntable(tt));
    return w.bytes();
  });
  std::vector<fs::path> captures;
  std::vector<model::ModelTurntable> turntables;
  for (const dist::ItemRun& r : tt_runs) {
    ByteReader in(r.result);
    captures.emplace_back(in.GetString());
    turntables.push_back(model::UnpackTurntable(in.GetString()));
  }

  // Every joint of every model, the longer exercises first.
  struct Exercise {
    int job, joint;
  };
  std::vector<Exercise> exercises;
  items.clear();
  for (size_t j = 0; j < jobs.size(); ++j) {
    const capture::CaptureFolder cap(captures[j]);
    const model::BuildOptions& o = jobs[j].options;
    for (int joint = 0; joint < body::kNumJoints; ++joint) {
      const std::string seq = o.exercise_prefix + body::JointTable(joint).name;
      double frames = 1;
      for (const auto& s : cap.sequences())
        if (s.name == seq) frames = s.frames;
      exercises.push_back({static_cast<int>(j), joint});
      items.push_back({"model " + jobs[j].name + " joint " + body::JointTable(joint).name, frames * (body::JointTable(joint).dof == 1 ? 1 : 2)});
    }
  }
  const std::vector<dist::ItemRun> ex_runs = dist::RunItems(items, [&](int i) {
    const Exercise& e = exercises[i];
    const model::BuildOptions& o = jobs[e.job].options;
    const capture::CaptureFolder cap(captures[e.job]);
    const model::ExerciseResult r = model::EstimateModelJoint(cap, o, turntables[e.job], e.joint);
    if (o.progress) {
      std::printf("%s: joint %s %.1f s%s\n", jobs[e.job].name.c_str(), body::JointTable(e.joint).name, r.ms / 1000, dist::RankLabel(rank).c_str());
      std::fflush(stdout);
    }
    return model::PackExercise(r);
  });
  if (!dist::WritesOutputs()) return {};

  std::vector<BuiltModel> built(jobs.size());
  std::vector<std::array<model::ExerciseResult, body::kNumJoints>> by_job(jobs.size());
  std::vector<double> ms_exercises(jobs.size(), 0);
  for (size_t i = 0; i < exercises.size(); ++i) {
    const Exercise& e = exercises[i];
    by_job[e.job][e.joint] = model::UnpackExercise(ex_runs[i].result);
    ms_exercises[e.job] += by_job[e.job][e.joint].ms;
  }
  for (size_t j = 0; j < jobs.size(); ++j) {
    Timer t;
    const capture::CaptureFolder cap(captures[j]);
    built[j].model = model::AssembleKinematicModel(turntables[j], by_job[j], cap.subject(), ms_exercises[j]);
    built[j].capture_dir = captures[j];
    for (const auto& [k, ms] : built[j].model.timings_ms)
      if (k == "total") built[j].ms_total = ms;
    model::WriteKinematicModel(built[j].model, jobs[j].model_dir);
    built[j].ms_gather = t.ElapsedMs();
  }
  return built;
}

}  // namespace mmt::pipeline
