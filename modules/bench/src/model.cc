#include "mmt/bench/model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "mmt/bench/common.h"
#include "mmt/body/body_model.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/eval/model_eval.h"
#include "mmt/hull/hull_io.h"
#include "mmt/pipeline/model_builds.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/scene.h"
#include "mmt/viz/chart.h"

namespace mmt::bench {
namespace fs = std::filesystem;
namespace {

std::string Fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

struct SubjectFigures {
  eval::ModelAccuracy accuracy;
  double ms_total = 0;
  int ill_conditioned = 0;
};

// A subject's figures from its model, built by BuildModels.
SubjectFigures Figures(const synth::Scene& scene, const std::string& subject, const pipeline::BuiltModel& b) {
  const capture::CaptureFolder cap(b.capture_dir);
  SubjectFigures f;
  f.ms_total = b.ms_total;
  f.accuracy = eval::EvaluateKinematicModel(cap, b.model, pipeline::ModelSequences(scene).front());
  for (const auto& j : b.model.joints) f.ill_conditioned += j.ill_conditioned;
  std::printf("%s %s: joint error mean %.1f mm, max %.1f mm; hinge axis %.2f deg; labels %.4f; %.0f s\n", scene.name.c_str(), subject.c_str(),
              f.accuracy.joint_err_mm_mean, f.accuracy.joint_err_mm_max, f.accuracy.hinge_err_deg_mean, f.accuracy.label_accuracy, f.ms_total / 1000);
  std::fflush(stdout);
  return f;
}

// Pooled over subjects: joint errors over every joint, labels and time as means.
void Report(const std::vector<std::string>& subjects, const std::vector<SubjectFigures>& figs, const std::string& suffix,
            const std::string& sub_prefix, BenchReport* rep) {
  double sum = 0, mx = 0, hinge = 0, labels = 0, ms = 0;
  int n = 0, ill = 0;
  for (const auto& f : figs) {
    for (double e : f.accuracy.joint_err_mm) sum += e, ++n, mx = std::max(mx, e);
    hinge += f.accuracy.hinge_err_deg_mean / figs.size();
    labels += f.accuracy.label_accuracy / figs.size();
    ms += f.ms_total / figs.size();
    ill += f.ill_conditioned;
  }
  rep->SetMetric("joint_err_mm_mean" + suffix, sum / std::max(n, 1));
  rep->SetMetric("joint_err_mm_max" + suffix, mx);
  rep->SetMetric("hinge_err_deg_mean" + suffix, hinge);
  rep->SetMetric("label_accuracy" + suffix, labels);
  rep->SetMetric("ms_total" + suffix, ms);
  rep->SetMetric("ill_conditioned_joints" + suffix, ill);
  for (size_t s = 0; s < subjects.size(); ++s) {
    const std::string p = subjects[s] + "." + sub_prefix;
    const eval::ModelAccuracy& a = figs[s].accuracy;
    rep->SetMetric(p + "joint_err_mm_mean", a.joint_err_mm_mean);
    rep->SetMetric(p + "joint_err_mm_max", a.joint_err_mm_max);
    rep->SetMetric(p + "hinge_err_deg_mean", a.hinge_err_deg_mean);
    rep->SetMetric(p + "label_accuracy", a.label_accuracy);
    rep->SetMetric(p + "ms_total", figs[s].ms_total);
    for (int j = 0; j < body::kNumJoints; ++j) rep->SetMetric(p + "joint_err_mm." + body::JointTable(j).name, a.joint_err_mm[j]);
    for (int j : {body::kElbowL, body::kElbowR, body::kKneeL, body::kKneeR}) {
      rep->SetMetric(p + "hinge_err_deg." + body::JointTable(j).name, a.hinge_err_deg[j]);
    }
  }
}

// The sweep: the left joints of one subject under different settings, against truth.
// `built` is the model the bench built of that capture with the default settings (on rank 0; the
// other ranks pass null with `have_built` the same): the sweep's default point is that build's
// joints and times rather than the same work done again. The other points' turntables, then their
// joints, are work items spread over the ranks.
void Sweep(const fs::path& capture_dir, const BenchModelOptions& o, const std::string& turntable, bool have_built, const model::KinematicModel* built,
           std::vector<std::string>* wrote) {
  const capture::CaptureFolder cap(capture_dir);
  const std::vector<int> joints = {body::kShoulderL, body::kElbowL, body::kHipL, body::kKneeL};
  struct Point {
    std::string sweep;
    double voxel;
    int points, iterations;
  };
  std::vector<Point> points;
  const model::ExerciseOptions d = o.build.exercise;
  points.push_back({"default", o.build.turntable.refined_voxel_m, d.moving_points, d.solver_iterations});
  for (double v : o.sweep_voxels_m) points.push_back({"voxel", v, d.moving_points, d.solver_iterations});
  for (int p : o.sweep_points) points.push_back({"points", o.build.turntable.refined_voxel_m, p, d.solver_iterations});
  for (int it : o.sweep_iterations) points.push_back({"iterations", o.build.turntable.refined_voxel_m, d.moving_points, it});
  const bool default_from_build = have_built && !o.build.reuse_turntable;
  auto from_build = [&](const Point& p) { return p.sweep == "default" && default_from_build; };

  // The turntables the points need, one per voxel size.
  std::vector<double> voxels;
  for (const Point& p : points)
    if (!from_build(p) && std::find(voxels.begin(), voxels.end(), p.voxel) == voxels.end()) voxels.push_back(p.voxel);
  std::vector<dist::WorkItem> items;
  for (double v : voxels) items.push_back({"model sweep: turntable at voxel " + Fmt(v * 1000) + " mm", 1 / (v * v * v)});
  const std::vector<dist::ItemRun> tt_runs = dist::RunItemsForAll(items, [&](int i) {
    model::TurntableOptions to = o.build.turntable;
    to.sequence = turntable;
    to.refined_voxel_m = voxels[i];
    to.threads = o.threads;
    to.progress = false;
    Timer t;
    model::TurntableResult r = model::BuildTurntableModel(cap, to);
    model::ModelTurntable tt{std::move(r.refined_surface), std::move(r.refined), t.ElapsedMs()};
    return model::PackTurntable(tt);
  });
  std::map<double, model::ModelTurntable> surfaces;  // voxel -> its turntable
  for (size_t i = 0; i < voxels.size(); ++i) surfaces[voxels[i]] = model::UnpackTurntable(tt_runs[i].result);

  // Every point's joints.
  struct Estimate {
    int point, joint;
  };
  std::vector<Estimate> estimates;
  items.clear();
  for (size_t pi = 0; pi < points.size(); ++pi) {
    if (from_build(points[pi])) continue;
    for (int j : joints) {
      estimates.push_back({static_cast<int>(pi), j});
      items.push_back({"model sweep: " + points[pi].sweep + " point " + std::to_string(pi) + " joint " + body::JointTable(j).name,
                       static_cast<double>(points[pi].points) * points[pi].iterations});
    }
  }
  const std::vector<dist::ItemRun> joint_runs = dist::RunItems(items, [&](int i) {
    const Point& p = points[estimates[i].point];
    const int j = estimates[i].joint;
    model::ExerciseOptions eo = d;
    eo.moving_points = p.points;
    eo.solver_iterations = p.iterations;
    eo.threads = o.threads;
    const model::ModelTurntable& tt = surfaces.at(p.voxel);
    Timer t;
    const model::ExerciseResult r =
        model::EstimateJoint(cap, o.build.exercise_prefix + body::JointTable(j).name, j, model::ToModelSurface(tt.surface, p.voxel), eo);
    ByteWriter w;
    w.Put(r.centre);
    w.Put(r.axis);
    w.Put(t.ElapsedMs());
    return w.bytes();
  });
  if (!dist::WritesOutputs()) return;

  std::array<Eigen::Vector3d, body::kNumJoints> centres, axes;
  eval::TrueJoints(cap, turntable, &centres, &axes);
  std::ostringstream csv;
  csv << "sweep,voxel_mm,moving_points,solver_iterations,joint_err_mm_mean,joint_err_mm_max,hinge_err_deg_mean,ms_per_joint,turntable_ms\n";
  viz::ChartSeries by_voxel{"refined voxel 10, 7.5, 5 mm", {}, {}, Eigen::Vector3d(0.12, 0.47, 0.71)};
  viz::ChartSeries by_points{"model points per frame 100, 200, 400", {}, {}, Eigen::Vector3d(0.84, 0.15, 0.16)};
  viz::ChartSeries by_iter{"solver iterations 6, 12, 25", {}, {}, Eigen::Vector3d(0.17, 0.63, 0.17)};
  struct Row {
    Point p;
    double err_mean, err_max, hinge, ms, tt_ms;
  };
  std::vector<Row> rows;
  double built_turntable_ms = 0;
  if (built) {
    for (const auto& [k, v] : built->timings_ms)
      if (k == "turntable") built_turntable_ms = v;
  }
  size_t next = 0;  // into estimates, which run through the points in order
  for (size_t pi = 0; pi < points.size(); ++pi) {
    const Point& p = points[pi];
    const double tt_ms = from_build(p) ? built_turntable_ms : surfaces.at(p.voxel).ms;
    double sum = 0, mx = 0, hinge = 0, ms_sum = 0;
    int hinges = 0;
    for (int j : joints) {
      Eigen::Vector3d centre, axis;
      if (from_build(p)) {
        centre = built->joints[j].centre;
        axis = built->joints[j].axis;
        ms_sum += built->joints[j].ms;
      } else {
        ByteReader in(joint_runs[next++].result);
        centre = in.Get<Eigen::Vector3d>();
        axis = in.Get<Eigen::Vector3d>();
        ms_sum += in.Get<double>();
      }
      const double e = (centre - centres[j]).norm() * 1000;
      sum += e;
      mx = std::max(mx, e);
      if (body::JointTable(j).dof == 1) {
        Eigen::Vector3d a = axis.normalized();
        hinge += std::acos(std::clamp(a.dot(axes[j].normalized()), -1.0, 1.0)) * 180 / M_PI;
        ++hinges;
      }
    }
    Row row{p, sum / joints.size(), mx, hinge / std::max(1, hinges), ms_sum / joints.size(), tt_ms};
    rows.push_back(row);
    csv << p.sweep << ',' << Fmt(p.voxel * 1000) << ',' << p.points << ',' << p.iterations << ',' << Fmt(row.err_mean) << ',' << Fmt(row.err_max)
        << ',' << Fmt(row.hinge) << ',' << Fmt(row.ms) << ',' << Fmt(tt_ms) << '\n';
    std::printf("sweep %s voxel %.1f mm, %d points, %d iterations: joint error %.1f mm (max %.1f), hinge %.2f deg, %.0f ms a joint\n",
                p.sweep.c_str(), p.voxel * 1000, p.points, p.iterations, row.err_mean, row.err_max, row.hinge, row.ms);
    std::fflush(stdout);
  }
  // Each series runs through the default point, sorted by its parameter.
  auto series = [&](const std::string& name, viz::ChartSeries* s, auto key) {
    std::vector<const Row*> r;
    for (const Row& row : rows) {
      if (row.p.sweep == name || row.p.sweep == "default") r.push_back(&row);
    }
    std::sort(r.begin(), r.end(), [&](const Row* a, const Row* b) { return key(a->p) < key(b->p); });
    for (const Row* x : r) {
      s->x.push_back(x->ms);
      s->y.push_back(x->err_mean);
    }
  };
  series("voxel", &by_voxel, [](const Point& p) { return -p.voxel; });
  series("points", &by_points, [](const Point& p) { return p.points; });
  series("iterations", &by_iter, [](const Point& p) { return p.iterations; });
  viz::ChartSpec chart;
  chart.title = "Joint centres from the exercises: accuracy against time (left shoulder, elbow, hip, knee)";
  chart.x_label = "ms per joint (exercise of 24 frames, 8 views)";
  chart.y_label = "joint centre error (mm, mean of 4 joints)";
  chart.series = {by_voxel, by_points, by_iter};
  WriteSweep(o.sweep_dir, "model_sweep", csv.str(), chart, "bench model", wrote);
}

}  // namespace

BenchReport BenchModel(const BenchModelOptions& o) {
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::vector<std::string> subjects = pipeline::ChooseSubjects(scene, o.subjects);
  const fs::path effects_path = EffectsScenePath(scene_path, o.effects_scene);
  const bool effects = effects_path != "none";

  BenchReport rep;
  rep.stage = "model";
  rep.scene = scene_path.string();
  std::string list;
  for (const auto& s : subjects) list += (list.empty() ? "" : ",") + s;
  rep.SetConfig("subjects", list);
  rep.SetConfig("effects_scene", effects ? effects_path.string() : std::string("none"));
  rep.SetConfig("moving_points", static_cast<int64_t>(o.build.exercise.moving_points));
  rep.SetConfig("solver_iterations", static_cast<int64_t>(o.build.exercise.solver_iterations));
  rep.SetConfig("color_weight", o.build.exercise.color_weight);
  rep.SetConfig("refined_voxel_m", o.build.turntable.refined_voxel_m);
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  rep.SetConfig("ranks", static_cast<int64_t>(dist::Current().size));  // the times are each item's on its rank

  // Every model (the clean scene's subjects, then the effects scene's) built over the ranks.
  const synth::Scene fx = effects ? synth::LoadScene(effects_path) : synth::Scene();
  std::vector<pipeline::ModelJob> jobs;
  auto add_jobs = [&](const synth::Scene& sc) {
    model::BuildOptions b = o.build;
    b.threads = o.threads;
    b.progress = o.progress;
    b.turntable.sequence = pipeline::ModelSequences(sc).front();
    for (const auto& s : subjects) {
      auto capture = [&sc, s, &o] { return pipeline::SyntheticCapture(sc, s, pipeline::ModelSequences(sc), o.cache, o.threads, o.progress); };
      jobs.push_back({sc.name + " " + s, capture, o.model_dir / sc.name / s, b});
    }
  };
  add_jobs(scene);
  if (effects) add_jobs(fx);
  const std::vector<pipeline::BuiltModel> built = pipeline::BuildModels(jobs);
  const bool root = dist::WritesOutputs();
  if (root) {
    Timer gather;  // rank 0's own work between the rounds, for mmt bench scale
    std::vector<SubjectFigures> clean, figs;
    for (size_t i = 0; i < subjects.size(); ++i) clean.push_back(Figures(scene, subjects[i], built[i]));
    Report(subjects, clean, "", "", &rep);
    if (effects) {
      for (size_t i = 0; i < subjects.size(); ++i) figs.push_back(Figures(fx, subjects[i], built[subjects.size() + i]));
      Report(subjects, figs, "_effects", "effects.", &rep);
    }
    double ms = gather.ElapsedMs();
    for (const auto& b : built) ms += b.ms_gather;
    rep.SetTiming("gather", ms);
  }
  std::vector<std::string> wrote;
  if (!o.sweep_dir.empty() && !subjects.empty()) {
    const fs::path first_capture = jobs.front().capture();
    Sweep(first_capture, o, pipeline::TurntableSequences(scene).front(), true, root ? &built.front().model : nullptr, &wrote);
  }
  for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  AddItemTimes(&rep);  // for mmt bench scale
  return rep;
}

}  // namespace mmt::bench
