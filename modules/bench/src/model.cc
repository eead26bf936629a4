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
#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/eval/model_eval.h"
#include "mmt/hull/hull_io.h"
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

SubjectFigures RunSubject(const synth::Scene& scene, const std::string& subject, const BenchModelOptions& o, fs::path* capture_dir,
                          model::KinematicModel* built = nullptr) {
  const std::vector<std::string> seqs = pipeline::ModelSequences(scene);
  const fs::path dir = pipeline::SyntheticCapture(scene, subject, seqs, o.cache, o.threads, o.progress);
  *capture_dir = dir;
  const capture::CaptureFolder cap(dir);
  model::BuildOptions b = o.build;
  b.threads = o.threads;
  b.progress = o.progress;
  b.turntable.sequence = seqs.front();
  const fs::path out = o.model_dir / scene.name / subject;
  Timer t;
  const model::KinematicModel m = model::BuildKinematicModel(cap, b, out);
  SubjectFigures f;
  f.ms_total = t.ElapsedMs();
  model::WriteKinematicModel(m, out);
  f.accuracy = eval::EvaluateKinematicModel(cap, m, seqs.front());
  for (const auto& j : m.joints) f.ill_conditioned += j.ill_conditioned;
  if (built) *built = m;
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
// `built` is the model the bench built of that capture with the default settings: the sweep's
// default point is that build's joints and times rather than the same work done again.
void Sweep(const fs::path& capture_dir, const BenchModelOptions& o, const std::string& turntable, const model::KinematicModel* built,
           std::vector<std::string>* wrote) {
  const capture::CaptureFolder cap(capture_dir);
  std::array<Eigen::Vector3d, body::kNumJoints> centres, axes;
  eval::TrueJoints(cap, turntable, &centres, &axes);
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

  std::ostringstream csv;
  csv << "sweep,voxel_mm,moving_points,solver_iterations,joint_err_mm_mean,joint_err_mm_max,hinge_err_deg_mean,ms_per_joint,turntable_ms\n";
  viz::ChartSeries by_voxel{"refined voxel 10, 7.5, 5 mm", {}, {}, Eigen::Vector3d(0.12, 0.47, 0.71)};
  viz::ChartSeries by_points{"model points per frame 100, 200, 400", {}, {}, Eigen::Vector3d(0.84, 0.15, 0.16)};
  viz::ChartSeries by_iter{"solver iterations 6, 12, 25", {}, {}, Eigen::Vector3d(0.17, 0.63, 0.17)};
  std::map<double, std::pair<hull::SurfaceCloud, double>> surfaces;  // voxel -> surface, turntable ms
  struct Row {
    Point p;
    double err_mean, err_max, hinge, ms, tt_ms;
  };
  std::vector<Row> rows;
  double built_turntable_ms = -1;
  if (built && !o.build.reuse_turntable) {
    for (const auto& [k, v] : built->timings_ms) {
      if (k == "turntable") built_turntable_ms = v;
    }
  }
  for (const Point& p : points) {
    const bool from_build = p.sweep == "default" && built_turntable_ms >= 0;
    if (!from_build && !surfaces.count(p.voxel)) {
      model::TurntableOptions to = o.build.turntable;
      to.sequence = turntable;
      to.refined_voxel_m = p.voxel;
      to.threads = o.threads;
      to.progress = false;
      Timer t;
      const model::TurntableResult r = model::BuildTurntableModel(cap, to);
      surfaces[p.voxel] = {r.refined_surface, t.ElapsedMs()};
    }
    const double tt_ms = from_build ? built_turntable_ms : surfaces[p.voxel].second;
    model::ExerciseOptions eo = d;
    eo.moving_points = p.points;
    eo.solver_iterations = p.iterations;
    eo.threads = o.threads;
    model::ModelSurface ms;
    if (!from_build) ms = model::ToModelSurface(surfaces[p.voxel].first, p.voxel);
    double sum = 0, mx = 0, hinge = 0, ms_sum = 0;
    int hinges = 0;
    for (int j : joints) {
      Eigen::Vector3d centre, axis;
      if (from_build) {
        centre = built->joints[j].centre;
        axis = built->joints[j].axis;
        ms_sum += built->joints[j].ms;
      } else {
        Timer t;
        const model::ExerciseResult r = model::EstimateJoint(cap, o.build.exercise_prefix + body::JointTable(j).name, j, ms, eo);
        ms_sum += t.ElapsedMs();
        centre = r.centre;
        axis = r.axis;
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

  std::vector<SubjectFigures> clean;
  fs::path first_capture;
  model::KinematicModel first_model;
  for (const auto& s : subjects) {
    fs::path dir;
    const bool first = first_capture.empty();
    clean.push_back(RunSubject(scene, s, o, &dir, first ? &first_model : nullptr));
    if (first) first_capture = dir;
  }
  Report(subjects, clean, "", "", &rep);
  if (effects) {
    const synth::Scene fx = synth::LoadScene(effects_path);
    std::vector<SubjectFigures> figs;
    for (const auto& s : subjects) {
      fs::path dir;
      figs.push_back(RunSubject(fx, s, o, &dir));
    }
    Report(subjects, figs, "_effects", "effects.", &rep);
  }
  std::vector<std::string> wrote;
  if (!o.sweep_dir.empty()) Sweep(first_capture, o, pipeline::TurntableSequences(scene).front(), &first_model, &wrote);
  for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  return rep;
}

}  // namespace mmt::bench
