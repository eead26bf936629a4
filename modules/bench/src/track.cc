#include "mmt/bench/track.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include "mmt/bench/common.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/pipeline/model_builds.h"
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

// The model `mmt model build` makes of a subject, built once and reused: the folder, and the job
// that builds it when it is missing (or always with rebuild_models).
fs::path EstimatedModelDir(const synth::Scene& scene, const std::string& subject, const BenchTrackOptions& o) {
  return o.model_dir / scene.name / subject;
}
bool NeedsBuilding(const fs::path& dir, const BenchTrackOptions& o) {
  return o.rebuild_models || !fs::exists(dir / "model.yaml") || !fs::exists(dir / "parts.ply");
}
pipeline::ModelJob EstimatedModelJob(const synth::Scene& scene, const std::string& subject, const BenchTrackOptions& o) {
  model::BuildOptions b = o.build;
  b.threads = o.threads;
  b.progress = o.progress;
  b.turntable.sequence = pipeline::ModelSequences(scene).front();
  auto capture = [&scene, subject, &o] {
    return pipeline::SyntheticCapture(scene, subject, pipeline::ModelSequences(scene), o.cache, o.threads, o.progress);
  };
  return {scene.name + " " + subject, capture, EstimatedModelDir(scene, subject, o), b};
}

std::string PackRun(const RunFigures& f, double search_mpjpe) {
  ByteWriter w;
  w.Put(f.accuracy.mpjpe_mm);
  w.Put(f.accuracy.mpjpe_mm_max);
  w.Put(f.accuracy.angle_err_deg);
  w.Put(f.ms_per_frame);
  w.Put(f.lost);
  w.Put(f.recovered);
  w.Put(f.frames);
  w.Put(search_mpjpe);
  return w.bytes();
}
RunFigures UnpackRun(const std::string& bytes, double* search_mpjpe) {
  ByteReader r(bytes);
  RunFigures f;
  f.accuracy.mpjpe_mm = r.Get<double>();
  f.accuracy.mpjpe_mm_max = r.Get<double>();
  f.accuracy.angle_err_deg = r.Get<double>();
  f.ms_per_frame = r.Get<double>();
  f.lost = r.Get<int>();
  f.recovered = r.Get<int>();
  f.frames = r.Get<int>();
  *search_mpjpe = r.Get<double>();
  return f;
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

// One tracked run of the bench, a work item: a model on a capture, one motion, the options; with
// the first frame searched from no guess when asked.
enum class ModelKind { kTrue, kEstimated, kEffects };
struct RunSpec {
  std::string what;  // for messages ("" for the sweep's points: their lines come from rank 0)
  int subject = 0;  // index into the bench's subjects
  ModelKind model = ModelKind::kTrue;
  std::string motion;
  track::TrackOptions options;
  int max_frames = -1;
  bool search = false;
};

// A point of the sweep: its strategy (index into sweep_strategies), what it varies, its value.
struct SweepPoint {
  int strategy = 0;
  std::string sweep;
  double value = 0;
};

// The sweep's points, every strategy's in turn.
std::vector<std::pair<SweepPoint, track::TrackOptions>> SweepPoints(const BenchTrackOptions& o) {
  std::vector<std::pair<SweepPoint, track::TrackOptions>> points;
  for (size_t si = 0; si < o.sweep_strategies.size(); ++si) {
    const int st = static_cast<int>(si);
    track::TrackOptions base = o.track;
    base.strategy = o.sweep_strategies[si];
    base.progress = false;
    base.threads = o.threads;
    points.push_back({{st, "default", 0}, base});
    for (int it : o.sweep_iterations) {
      points.push_back({{st, "iterations", static_cast<double>(it)}, base});
      points.back().second.iterations = it;
    }
    for (double tol : o.sweep_step_tolerances) {
      points.push_back({{st, "step_tolerance", tol}, base});
      points.back().second.step_tolerance = tol;
    }
    for (int n : o.sweep_points) {
      points.push_back({{st, "model_points", static_cast<double>(n)}, base});
      points.back().second.model_points = n;
      points.back().second.hull_points = n * base.hull_points / std::max(1, base.model_points);
    }
    for (double sc : o.sweep_scales) {
      points.push_back({{st, "image_scale", sc}, base});
      points.back().second.image_scale = sc;
    }
  }
  return points;
}

void WriteTrackSweep(const std::vector<SweepPoint>& points, const std::vector<RunFigures>& figures, const std::string& motion,
                     const BenchTrackOptions& o, std::vector<std::string>* wrote) {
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
    viz::ChartSeries series{strategy, {}, {}, colors[si % 5]};
    std::vector<std::pair<double, double>> xy;
    for (size_t i = 0; i < points.size(); ++i) {
      const SweepPoint& p = points[i];
      if (p.strategy != static_cast<int>(si)) continue;
      const RunFigures& f = figures[i];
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
  const synth::Scene fx = effects ? synth::LoadScene(effects_path) : synth::Scene();
  const dist::World& world = dist::Current();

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
  rep.SetConfig("ranks", static_cast<int64_t>(world.size));  // the times are each run's on its rank

  // The estimated models that are missing, built over the ranks first (model_builds.h).
  if (o.estimated) {
    std::vector<pipeline::ModelJob> jobs;
    for (const auto& subject : subjects) {
      if (NeedsBuilding(EstimatedModelDir(scene, subject, o), o)) jobs.push_back(EstimatedModelJob(scene, subject, o));
      if (effects && NeedsBuilding(EstimatedModelDir(fx, subject, o), o)) jobs.push_back(EstimatedModelJob(fx, subject, o));
    }
    // Rank 0 writes them before it serves the runs below, which load them.
    pipeline::BuildModels(jobs);
  }

  track::TrackOptions to = o.track;
  to.threads = o.threads;
  to.progress = o.progress && world.size == 1;  // one bar per run makes no sense with runs in parallel
  std::vector<std::string> motion_names = o.motions;
  for (const auto& m : o.compare_motions)
    if (std::find(motion_names.begin(), motion_names.end(), m) == motion_names.end()) motion_names.push_back(m);

  // Every run, in the order the report lists them: each subject's motions with the true model,
  // the estimated model and with the effects; then the strategies side by side (true model,
  // clean, each on the same motions); then the sweep's points.
  std::vector<RunSpec> specs;
  for (size_t si = 0; si < subjects.size(); ++si) {
    const int sub = static_cast<int>(si);
    auto add_motions = [&](ModelKind kind, const std::string& label) {
      for (const auto& motion : o.motions)
        specs.push_back({subjects[si] + " " + motion + " (" + label + ")", sub, kind, motion, to, o.max_frames, true});
    };
    add_motions(ModelKind::kTrue, "true model, clean");
    if (o.estimated) add_motions(ModelKind::kEstimated, "estimated model, clean");
    if (effects) add_motions(ModelKind::kEffects, "estimated model, effects");
  }
  const size_t compare_from = specs.size();
  std::vector<std::string> strategies = o.compare_strategies;
  if (strategies.empty())
    for (const auto& [name, description] : track::ListTrackStrategies()) strategies.push_back(name);
  for (const auto& strategy : strategies) {
    track::TrackOptions so = to;
    so.strategy = strategy;
    so.progress = false;
    for (size_t si = 0; si < subjects.size(); ++si) {
      for (const auto& motion : o.compare_motions)
        specs.push_back(
            {"strategy " + strategy + ": " + subjects[si] + " " + motion, static_cast<int>(si), ModelKind::kTrue, motion, so, o.max_frames, false});
    }
  }
  const size_t sweep_from = specs.size();
  const bool sweep = !o.sweep_dir.empty() && !o.motions.empty() && !subjects.empty();
  std::vector<SweepPoint> sweep_points;
  if (sweep) {
    for (const auto& [p, options] : SweepPoints(o)) {
      sweep_points.push_back(p);
      specs.push_back({"", 0, ModelKind::kTrue, o.motions.front(), options, o.sweep_frames, false});
    }
  }

  std::vector<dist::WorkItem> items;
  for (size_t i = 0; i < specs.size(); ++i) {
    const RunSpec& r = specs[i];
    const double frames = r.max_frames > 0 ? r.max_frames : 100;
    const std::string what = i < sweep_from ? r.what : "sweep " + sweep_points[i - sweep_from].sweep + " point " + std::to_string(i - sweep_from);
    items.push_back({"track " + what, frames * (r.search ? 1.2 : 1.0)});
  }
  // Each rank keeps the models it has loaded: (subject, kind) -> model.
  std::map<std::pair<int, ModelKind>, track::TrackModel> models;
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int i) {
    const RunSpec& r = specs[i];
    const std::string& subject = subjects[r.subject];
    const fs::path dir = r.model == ModelKind::kEffects ? pipeline::SyntheticCapture(fx, subject, o.motions, o.cache, o.threads, o.progress)
                                                        : pipeline::SyntheticCapture(scene, subject, motion_names, o.cache, o.threads, o.progress);
    auto found = models.find({r.subject, r.model});
    if (found == models.end()) {
      track::TrackModel m = r.model == ModelKind::kTrue        ? track::LoadTrueModel(dir)
                            : r.model == ModelKind::kEstimated ? track::LoadModelFolder(EstimatedModelDir(scene, subject, o))
                                                               : track::LoadModelFolder(EstimatedModelDir(fx, subject, o));
      found = models.emplace(std::make_pair(r.subject, r.model), std::move(m)).first;
    }
    const RunFigures f = RunOne(found->second, dir, r.motion, r.options, r.max_frames);
    if (!r.what.empty()) Say(r.what + dist::RankLabel(world.rank), f);
    const double search = r.search ? FirstFrameSearch(found->second, dir, r.motion, r.options) : std::nan("");
    return PackRun(f, search);
  });
  if (!dist::WritesOutputs()) return {};  // rank 0 writes the report, the sweep's table and chart

  std::vector<RunFigures> figures;
  std::vector<double> searches_mm;
  for (const dist::ItemRun& run : runs) {
    double search = 0;
    figures.push_back(UnpackRun(run.result, &search));
    searches_mm.push_back(search);
  }
  Pool truth_clean, est_clean, est_fx;
  int searches = 0, search_failures = 0;
  for (size_t i = 0; i < compare_from; ++i) {
    const RunSpec& r = specs[i];
    const std::string tag = r.model == ModelKind::kTrue ? "true_model" : r.model == ModelKind::kEstimated ? "estimated_model" : "effects";
    const std::string key = subjects[r.subject] + "." + r.motion + "." + tag;
    SetRun(key, figures[i], &rep);
    (r.model == ModelKind::kTrue ? truth_clean : r.model == ModelKind::kEstimated ? est_clean : est_fx).Add(figures[i]);
    rep.SetMetric(key + ".first_frame_search_mpjpe_mm", searches_mm[i]);
    search_failures += searches_mm[i] > 50.0;
    ++searches;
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

  size_t i = compare_from;
  for (const auto& strategy : strategies) {
    Pool pool;
    for (size_t n = 0; n < subjects.size() * o.compare_motions.size(); ++n) pool.Add(figures[i++]);
    const std::string p = "strategy." + strategy + ".";
    rep.SetMetric(p + "mpjpe_mm", pool.Mpjpe());
    rep.SetMetric(p + "angle_err_deg", pool.Angle());
    rep.SetMetric(p + "lost_frames", pool.lost);
    rep.SetMetric(p + "ms_per_frame", Median(pool.ms));
  }

  std::vector<std::string> wrote;
  if (sweep) WriteTrackSweep(sweep_points, std::vector<RunFigures>(figures.begin() + sweep_from, figures.end()), o.motions.front(), o, &wrote);
  for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  AddItemTimes(&rep);  // for mmt bench scale
  return rep;
}

}  // namespace mmt::bench
