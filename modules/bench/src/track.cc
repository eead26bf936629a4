#include "mmt/bench/track.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "mmt/bench/common.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/scene.h"
#include "mmt/viz/chart.h"

namespace mmt::bench {
namespace fs = std::filesystem;
namespace {

struct RunFigures {
  track::TrackAccuracy accuracy;
  double ms_per_frame = 0;
  int lost = 0, recovered = 0, frames = 0;
};

// Tracks a motion from its true first-frame pose (the benchmark's protocol: the first frame's
// search is measured apart, by FirstFrameSearch).
RunFigures RunOne(const track::TrackModel& model, const fs::path& capture_dir, const std::string& motion, const track::TrackOptions& options,
                  int max_frames) {
  const capture::CaptureFolder cap(capture_dir);
  body::Pose first;
  if (!body::ReadPoseRow(capture::TruthDir(capture_dir) / motion / "poses.csv", 0, &first)) {
    throw Error("bench track: " + capture_dir.string() + " has no truth for " + motion);
  }
  // The true pose is of the true model; an estimated model's root and joint frames differ, so it
  // starts from the true root and DOFs, clamped to its own limits (tracking then corrects it).
  body::ClampToLimits(model.body, &first);
  const track::TrackSummary s = track::TrackSequence(model, cap, motion, options, 0, max_frames, &first);
  RunFigures f;
  if (!track::EvaluateAgainstTruth(model, s, capture_dir, motion, &f.accuracy)) {
    throw Error("bench track: " + capture_dir.string() + " has no truth for " + motion);
  }
  f.ms_per_frame = s.MsPerFrame();
  f.lost = s.lost_frames;
  f.recovered = s.recovered_frames;
  f.frames = static_cast<int>(s.frames.size());
  return f;
}

// The first frame from no guess (the tracker's heading and stride search): its MPJPE.
double FirstFrameSearch(const track::TrackModel& model, const fs::path& capture_dir, const std::string& motion, const track::TrackOptions& options) {
  const capture::CaptureFolder cap(capture_dir);
  track::TrackOptions o = options;
  o.progress = false;
  const track::TrackSummary s = track::TrackSequence(model, cap, motion, o, 0, 1);
  track::TrackAccuracy a;
  track::EvaluateAgainstTruth(model, s, capture_dir, motion, &a);
  return a.mpjpe_mm;
}

// The model `mmt model build` makes of a subject, built once and reused.
fs::path EstimatedModel(const synth::Scene& scene, const std::string& subject, const BenchTrackOptions& o) {
  const fs::path out = o.model_dir / scene.name / subject;
  if (!o.rebuild_models && fs::exists(out / "model.yaml") && fs::exists(out / "parts.ply")) return out;
  const std::vector<std::string> seqs = pipeline::ModelSequences(scene);
  const fs::path dir = pipeline::SyntheticCapture(scene, subject, seqs, o.cache, o.threads, o.progress);
  const capture::CaptureFolder cap(dir);
  model::BuildOptions b = o.build;
  b.threads = o.threads;
  b.progress = o.progress;
  b.turntable.sequence = seqs.front();
  const model::KinematicModel m = model::BuildKinematicModel(cap, b, out);
  model::WriteKinematicModel(m, out);
  return out;
}

// Frame-weighted pooling of runs.
struct Pool {
  double mpjpe = 0, angle = 0;
  int frames = 0, lost = 0;
  std::vector<double> ms;
  void Add(const RunFigures& f) {
    mpjpe += f.accuracy.mpjpe_mm * f.frames;
    angle += f.accuracy.angle_err_deg * f.frames;
    frames += f.frames;
    lost += f.lost;
    ms.push_back(f.ms_per_frame);
  }
  double Mpjpe() const { return frames ? mpjpe / frames : 0; }
  double Angle() const { return frames ? angle / frames : 0; }
};

void SetRun(const std::string& prefix, const RunFigures& f, BenchReport* rep) {
  rep->SetMetric(prefix + ".mpjpe_mm", f.accuracy.mpjpe_mm);
  rep->SetMetric(prefix + ".mpjpe_mm_max", f.accuracy.mpjpe_mm_max);
  rep->SetMetric(prefix + ".angle_err_deg", f.accuracy.angle_err_deg);
  rep->SetMetric(prefix + ".lost_frames", f.lost);
  rep->SetMetric(prefix + ".recovered_frames", f.recovered);
  rep->SetMetric(prefix + ".ms_per_frame", f.ms_per_frame);
}

void Say(const std::string& what, const RunFigures& f) {
  std::printf("%s: MPJPE %.1f mm (worst frame %.1f), angles %.2f deg, %d lost, %d recovered, %.1f ms a frame\n", what.c_str(), f.accuracy.mpjpe_mm,
              f.accuracy.mpjpe_mm_max, f.accuracy.angle_err_deg, f.lost, f.recovered, f.ms_per_frame);
  std::fflush(stdout);
}

void Sweep(const track::TrackModel& model, const fs::path& capture_dir, const std::string& motion, const BenchTrackOptions& o,
           std::vector<std::string>* wrote) {
  struct Point {
    std::string sweep;
    double value;
    track::TrackOptions options;
  };
  std::ostringstream csv;
  csv << "strategy,sweep,value,mpjpe_mm,angle_err_deg,lost_frames,ms_per_frame\n";
  const Eigen::Vector3d colors[] = {{0.12, 0.47, 0.71}, {0.84, 0.15, 0.16}, {0.17, 0.63, 0.17}, {0.58, 0.40, 0.74}, {1.0, 0.5, 0.05}};
  viz::ChartSpec chart;
  chart.title = "Tracking: best accuracy for the time (" + motion + ", " + std::to_string(o.sweep_frames) +
                " frames, true model; iterations, step tolerance, points, image scale)";
  chart.x_label = "ms per frame (cues and fit, 8 views)";
  chart.y_label = "MPJPE (mm)";
  chart.log_x = true;
  // Each strategy's default point, and its point with every iteration taken (step tolerance 0, the
  // default before 2026-12-24; where the sweep has it), as markers beside the curves.
  viz::ChartSeries defaults{"each strategy's default", {}, {}, {0, 0, 0}, false, viz::ChartMarker::kDiamond};
  viz::ChartSeries former{"every iteration (the default before 2026-12-24)", {}, {}, {0.5, 0.5, 0.5}, false, viz::ChartMarker::kCross};
  for (size_t si = 0; si < o.sweep_strategies.size(); ++si) {
    const std::string& strategy = o.sweep_strategies[si];
    track::TrackOptions base = o.track;
    base.strategy = strategy;
    base.progress = false;
    base.threads = o.threads;
    std::vector<Point> points = {{"default", 0, base}};
    for (int it : o.sweep_iterations) {
      Point p{"iterations", static_cast<double>(it), base};
      p.options.iterations = it;
      points.push_back(p);
    }
    for (double tol : o.sweep_step_tolerances) {
      Point p{"step_tolerance", tol, base};
      p.options.step_tolerance = tol;
      points.push_back(p);
    }
    for (int n : o.sweep_points) {
      Point p{"model_points", static_cast<double>(n), base};
      p.options.model_points = n;
      p.options.hull_points = n * base.hull_points / std::max(1, base.model_points);
      points.push_back(p);
    }
    for (double sc : o.sweep_scales) {
      Point p{"image_scale", sc, base};
      p.options.image_scale = sc;
      points.push_back(p);
    }
    viz::ChartSeries series{strategy, {}, {}, colors[si % 5]};
    std::vector<std::pair<double, double>> xy;
    for (const Point& p : points) {
      const RunFigures f = RunOne(model, capture_dir, motion, p.options, o.sweep_frames);
      char line[256];
      std::snprintf(line, sizeof(line), "%s,%s,%g,%.3f,%.3f,%d,%.2f\n", strategy.c_str(), p.sweep.c_str(), p.value, f.accuracy.mpjpe_mm,
                    f.accuracy.angle_err_deg, f.lost, f.ms_per_frame);
      csv << line;
      std::printf("sweep %s %s=%g: MPJPE %.2f mm, %.1f ms a frame\n", strategy.c_str(), p.sweep.c_str(), p.value, f.accuracy.mpjpe_mm,
                  f.ms_per_frame);
      std::fflush(stdout);
      xy.emplace_back(f.ms_per_frame, f.accuracy.mpjpe_mm);
      viz::ChartSeries* mark = p.sweep == "default" ? &defaults : p.sweep == "step_tolerance" && p.value == 0 ? &former : nullptr;
      if (mark) {
        mark->x.push_back(f.ms_per_frame);
        mark->y.push_back(f.accuracy.mpjpe_mm);
      }
    }
    // The strategy's curve: its best accuracy for the time spent (the points no other point of
    // it beats in both), in order of time; the CSV has every point.
    std::sort(xy.begin(), xy.end());
    double best = std::numeric_limits<double>::infinity();
    for (const auto& [x, y] : xy) {
      if (y >= best) continue;
      best = y;
      series.x.push_back(x);
      series.y.push_back(y);
    }
    chart.series.push_back(series);
  }
  for (const viz::ChartSeries& mark : {defaults, former})
    if (!mark.x.empty()) chart.series.push_back(mark);
  WriteSweep(o.sweep_dir, "track_sweep", csv.str(), chart, "bench track", wrote);
}

}  // namespace

BenchReport BenchTrack(const BenchTrackOptions& o) {
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::vector<std::string> subjects = pipeline::ChooseSubjects(scene, o.subjects);
  const fs::path effects_path = EffectsScenePath(scene_path, o.effects_scene);
  const bool effects = effects_path != "none" && o.estimated;
  track::CheckTrackStrategy(o.track.strategy);
  for (const auto& s : o.compare_strategies) track::CheckTrackStrategy(s);
  for (const auto& s : o.sweep_strategies) track::CheckTrackStrategy(s);

  BenchReport rep;
  rep.stage = "track";
  rep.scene = scene_path.string();
  std::string list, motions;
  for (const auto& s : subjects) list += (list.empty() ? "" : ",") + s;
  for (const auto& m : o.motions) motions += (motions.empty() ? "" : ",") + m;
  rep.SetConfig("subjects", list);
  rep.SetConfig("motions", motions);
  rep.SetConfig("effects_scene", effects ? effects_path.string() : std::string("none"));
  rep.SetConfig("strategy", o.track.strategy);
  rep.SetConfig("model_points", static_cast<int64_t>(o.track.model_points));
  rep.SetConfig("hull_points", static_cast<int64_t>(o.track.hull_points));
  rep.SetConfig("iterations", static_cast<int64_t>(o.track.iterations));
  rep.SetConfig("step_tolerance", o.track.step_tolerance);
  rep.SetConfig("image_scale", o.track.image_scale);
  rep.SetConfig("max_frames", static_cast<int64_t>(o.max_frames));
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));

  track::TrackOptions to = o.track;
  to.threads = o.threads;
  to.progress = o.progress;
  Pool truth_clean, est_clean, est_fx;
  int searches = 0, search_failures = 0;
  fs::path first_capture;
  track::TrackModel first_model;
  std::vector<std::string> motion_names = o.motions;
  for (const auto& m : o.compare_motions)
    if (std::find(motion_names.begin(), motion_names.end(), m) == motion_names.end()) motion_names.push_back(m);
  std::vector<std::pair<fs::path, track::TrackModel>> true_models;
  for (const auto& subject : subjects) {
    const fs::path dir = pipeline::SyntheticCapture(scene, subject, motion_names, o.cache, o.threads, o.progress);
    track::TrackModel truth = track::LoadTrueModel(dir);
    // Every motion of one model and capture: tracked from the true first pose, and the first
    // frame searched from no guess.
    auto run_motions = [&](const track::TrackModel& model, const fs::path& capture_dir, const std::string& tag, const std::string& label,
                           Pool* pool) {
      for (const auto& motion : o.motions) {
        const RunFigures f = RunOne(model, capture_dir, motion, to, o.max_frames);
        Say(subject + " " + motion + " (" + label + ")", f);
        SetRun(subject + "." + motion + "." + tag, f, &rep);
        pool->Add(f);
        const double search = FirstFrameSearch(model, capture_dir, motion, to);
        rep.SetMetric(subject + "." + motion + "." + tag + ".first_frame_search_mpjpe_mm", search);
        search_failures += search > 50.0;
        ++searches;
      }
    };
    run_motions(truth, dir, "true_model", "true model, clean", &truth_clean);
    if (o.estimated)
      run_motions(track::LoadModelFolder(EstimatedModel(scene, subject, o)), dir, "estimated_model", "estimated model, clean", &est_clean);
    if (effects) {
      const synth::Scene fx = synth::LoadScene(effects_path);
      const track::TrackModel est = track::LoadModelFolder(EstimatedModel(fx, subject, o));
      run_motions(est, pipeline::SyntheticCapture(fx, subject, o.motions, o.cache, o.threads, o.progress), "effects", "estimated model, effects",
                  &est_fx);
    }
    if (first_capture.empty()) {
      first_capture = dir;
      first_model = truth;
    }
    true_models.emplace_back(dir, std::move(truth));
  }
  rep.SetMetric("mpjpe_mm", truth_clean.Mpjpe());
  rep.SetMetric("angle_err_deg", truth_clean.Angle());
  if (o.estimated) {
    rep.SetMetric("mpjpe_mm_estimated_model", est_clean.Mpjpe());
    rep.SetMetric("angle_err_deg_estimated_model", est_clean.Angle());
  }
  if (effects) {
    rep.SetMetric("mpjpe_mm_effects", est_fx.Mpjpe());
    rep.SetMetric("angle_err_deg_effects", est_fx.Angle());
  }
  rep.SetMetric("lost_frames", truth_clean.lost + est_clean.lost + est_fx.lost);
  rep.SetMetric("lost_frames_true_model", truth_clean.lost);
  rep.SetMetric("lost_frames_estimated_model", est_clean.lost);
  rep.SetMetric("lost_frames_effects", est_fx.lost);
  rep.SetMetric("frames_tracked", truth_clean.frames + est_clean.frames + est_fx.frames);
  rep.SetMetric("ms_per_frame", Median(truth_clean.ms));
  rep.SetMetric("first_frame_searches", searches);
  rep.SetMetric("first_frame_search_failures", search_failures);  // MPJPE above 50 mm

  // The strategies side by side (true model, clean), each on the same motions.
  std::vector<std::string> strategies = o.compare_strategies;
  if (strategies.empty())
    for (const auto& [name, description] : track::ListTrackStrategies()) strategies.push_back(name);
  for (const auto& strategy : strategies) {
    Pool pool;
    track::TrackOptions so = to;
    so.strategy = strategy;
    so.progress = false;
    for (const auto& [dir, truth] : true_models) {
      for (const auto& motion : o.compare_motions) {
        const RunFigures f = RunOne(truth, dir, motion, so, o.max_frames);
        Say("strategy " + strategy + ": " + dir.filename().string() + " " + motion, f);
        pool.Add(f);
      }
    }
    const std::string p = "strategy." + strategy + ".";
    rep.SetMetric(p + "mpjpe_mm", pool.Mpjpe());
    rep.SetMetric(p + "angle_err_deg", pool.Angle());
    rep.SetMetric(p + "lost_frames", pool.lost);
    rep.SetMetric(p + "ms_per_frame", Median(pool.ms));
  }

  std::vector<std::string> wrote;
  if (!o.sweep_dir.empty() && !o.motions.empty()) Sweep(first_model, first_capture, o.motions.front(), o, &wrote);
  for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  return rep;
}

}  // namespace mmt::bench
