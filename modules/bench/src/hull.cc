#include "mmt/bench/hull.h"

#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "mmt/align/strategy.h"
#include "mmt/bench/calibrate.h"
#include "mmt/bench/common.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/bytes.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/eval/turntable_eval.h"
#include "mmt/model/turntable.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/synthesize.h"
#include "mmt/viz/chart.h"

namespace mmt::bench {
namespace fs = std::filesystem;
namespace {

std::vector<const Image8*> Pointers(const std::vector<Image8>& images) {
  std::vector<const Image8*> p;
  for (const auto& i : images) p.push_back(&i);
  return p;
}

struct HullTimes {
  double octree_ms = 0, dense_ms = 0;
  hull::OccupancyGrid grid;
  int64_t cells_visited = 0;
  bool identical = false;
};

// Octree and dense carving of the same silhouettes, alternating, medians of `repeats` (dense:
// `dense_repeats`, 0 for none).
HullTimes TimeHulls(const std::vector<capture::Camera>& cams, const std::vector<const Image8*>& masks, const hull::HullOptions& ho, int repeats,
                    int dense_repeats) {
  HullTimes h;
  std::vector<double> oct, dense;
  hull::OccupancyGrid d;
  Timer t;
  for (int r = 0; r < std::max(repeats, dense_repeats); ++r) {
    if (r < repeats) {
      hull::HullStats st;
      t.Reset();
      h.grid = hull::CarveHull(cams, masks, ho, &st);
      oct.push_back(t.ElapsedMs());
      h.cells_visited = st.cells_visited;
    }
    if (r < dense_repeats) {
      t.Reset();
      d = hull::CarveHullDense(cams, masks, ho);
      dense.push_back(t.ElapsedMs());
    }
  }
  h.octree_ms = Median(oct);
  h.dense_ms = dense.empty() ? 0.0 : Median(dense);
  h.identical = dense.empty() || d.bits == h.grid.bits;
  return h;
}

std::string Fmt(double v, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof(b), "%.*g", digits + 2, v);
  return b;
}

// One frame's hull at each voxel size: time, IoU and distances against the true surface.
SweepFiles VoxelSweep(const capture::CaptureFolder& cap, const std::string& seq, const BenchHullOptions& o) {
  const auto frame = cap.LoadFrame(seq, 0, false);
  const auto masks = Pointers(frame.mask);
  const raster::TriangleMesh truth = raster::ReadPly(capture::TruthDir(cap.dir()) / seq / "surface_000000.ply");
  const std::vector<Eigen::Vector3f> samples = eval::SampleSurface(truth, 300000, 11);
  std::ostringstream csv;
  csv << "voxel_mm,voxels_per_side,octree_ms,dense_ms,octree_equals_dense,cells_visited,occupied,surface_voxels,iou,"
         "true_to_hull_mm_mean,true_to_hull_mm_p95,hull_to_true_mm_mean,hull_to_true_mm_p95\n";
  viz::ChartSeries oct{"octree", {}, {}, Eigen::Vector3d(0.12, 0.47, 0.71)};
  viz::ChartSeries dense{"dense grid", {}, {}, Eigen::Vector3d(0.84, 0.15, 0.16)};
  Progress progress("bench hull: voxel sweep", static_cast<int64_t>(o.sweep_voxels_m.size()), nullptr);
  for (const double v : o.sweep_voxels_m) {
    hull::HullOptions ho;
    ho.voxel_m = v;
    ho.threads = o.threads;
    // Fine grids are slow on the dense path: fewer repeats there (still the median of what ran).
    const int reps = v >= 0.005 ? o.repeats : std::max(1, o.repeats / 2);
    const int dense_reps = v >= 0.0078 ? o.repeats : v >= 0.005 ? 3 : 1;
    const HullTimes h = TimeHulls(cap.rig().cameras, masks, ho, reps, dense_reps);
    const double iou = hull::Iou(h.grid, eval::Voxelize(truth, h.grid));
    const hull::SurfaceCloud surface = hull::ExtractSurface(h.grid, {}, {}, o.threads);
    const eval::DistanceStats t2h = eval::Summarize(eval::NearestDistances(samples, surface.points));
    const eval::DistanceStats h2t = eval::Summarize(eval::NearestDistances(surface.points, samples));
    csv << Fmt(v * 1e3) << ',' << h.grid.nx << ',' << Fmt(h.octree_ms) << ',' << Fmt(h.dense_ms) << ',' << (h.identical ? 1 : 0) << ','
        << h.cells_visited << ',' << h.grid.Count() << ',' << surface.points.size() << ',' << Fmt(iou) << ',' << Fmt(t2h.mean * 1e3) << ','
        << Fmt(t2h.p95 * 1e3) << ',' << Fmt(h2t.mean * 1e3) << ',' << Fmt(h2t.p95 * 1e3) << '\n';
    oct.x.push_back(h.octree_ms);
    oct.y.push_back(iou);
    dense.x.push_back(h.dense_ms);
    dense.y.push_back(iou);
    if (o.progress) progress.Advance();
  }
  progress.Finish();
  viz::ChartSpec chart;
  chart.title = "Visual hull of one frame (8 views): IoU with the true volume against time, voxels 20 to 2.5 mm";
  chart.x_label = "carving time (ms, log scale)";
  chart.y_label = "IoU with the true volume";
  chart.log_x = true;
  chart.series = {oct, dense};
  return {"hull_voxel_sweep", csv.str(), chart};
}

struct PairFigures {
  double csps_per_frame = 0, csp_ms = 0, align_ms = 0, rot_mean = 0, rot_max = 0, trans_mean = 0;
};

// Aligns pairs (t, t+1) of observed frames from no guess (the default starts) and compares them
// with the truth.
PairFigures AlignPairs(const std::vector<align::FrameObservation>& obs, const std::vector<Rigid3d>& truth, const align::AlignOptions& ao,
                       const std::string& strategy) {
  PairFigures f;
  const auto s = align::MakeStrategy(strategy);
  std::vector<double> ms, csp_ms;
  const Eigen::Vector3d centre = hull::SurfaceCentroid(obs[0].surface);
  for (const auto& ob : obs) {
    f.csps_per_frame += static_cast<double>(ob.csps.size()) / obs.size();
    csp_ms.push_back(ob.ms_csp);
  }
  const int pairs = static_cast<int>(obs.size()) - 1;
  Timer t;
  for (int p = 0; p < pairs; ++p) {
    t.Reset();
    const align::AlignSummary sum = s->Align(obs[p], obs[p + 1], ao);
    ms.push_back(t.ElapsedMs());
    const Rigid3d true_pair = truth[p + 1] * truth[p].Inverse();
    const double e = eval::RotationErrorDeg(sum.motion, true_pair);
    f.rot_mean += e / pairs;
    f.rot_max = std::max(f.rot_max, e);
    f.trans_mean += eval::DisplacementError(sum.motion, true_pair, centre) * 1e3 / pairs;
  }
  f.align_ms = Median(ms);
  f.csp_ms = Median(csp_ms);
  return f;
}

// CSPs per boundary-pixel stride, and CSPs used per direction: time against rotation error.
SweepFiles CspSweep(const capture::CaptureFolder& cap, const std::string& seq, const BenchHullOptions& o) {
  const std::vector<Rigid3d> truth = eval::TrueTurntablePoses(cap, seq);
  const int frames = std::min<int>(o.sweep_pairs + 1, static_cast<int>(truth.size()));
  if (frames < 2) throw Error("bench hull: the CSP sweep needs at least two frames");
  std::vector<capture::FrameImages> images;
  for (int f = 0; f < frames; ++f) images.push_back(cap.LoadFrame(seq, f, true));
  align::AlignOptions ao;
  ao.threads = o.threads;
  ao.max_points = o.points;
  const std::vector<int> strides = {8, 4, 2, 1};
  const std::vector<int> counts = {100, 200, 400, 800, 1200, 1600, 3200};
  Progress progress("bench hull: CSP sweep", static_cast<int64_t>(strides.size() + counts.size() - 1), nullptr);
  std::ostringstream csv;
  csv << "sweep,pixel_stride,max_points,csps_per_frame,csp_ms,align_ms_per_pair,time_ms_per_pair,rot_err_deg_mean,rot_err_deg_max,"
         "trans_err_mm_mean,pairs\n";
  viz::ChartSeries by_stride{"pixel stride 8, 4, 2, 1 (" + std::to_string(ao.max_points) + " CSPs used)", {}, {}, Eigen::Vector3d(0.17, 0.63, 0.17)};
  viz::ChartSeries by_count{"CSPs used 100 to 3200 (stride 1)", {}, {}, Eigen::Vector3d(0.58, 0.40, 0.74)};
  auto row = [&](const char* sweep, int stride, int count, const PairFigures& f, viz::ChartSeries* series) {
    const double time = f.csp_ms + f.align_ms;
    csv << sweep << ',' << stride << ',' << count << ',' << Fmt(f.csps_per_frame) << ',' << Fmt(f.csp_ms) << ',' << Fmt(f.align_ms) << ','
        << Fmt(time) << ',' << Fmt(f.rot_mean) << ',' << Fmt(f.rot_max) << ',' << Fmt(f.trans_mean) << ',' << frames - 1 << '\n';
    series->x.push_back(time);
    series->y.push_back(f.rot_mean);
  };
  // Hulls, surfaces and distance transforms once; only the CSPs depend on the stride.
  align::ObserveOptions oo;
  oo.hull.threads = o.threads;
  oo.csps = false;
  std::vector<align::FrameObservation> obs;
  for (auto& im : images) obs.push_back(align::Observe(cap.rig().cameras, std::move(im), oo));
  for (const int stride : strides) {
    hull::CspOptions co;
    co.pixel_stride = stride;
    co.threads = o.threads;
    for (auto& ob : obs) {
      std::vector<const Image8*> masks = Pointers(ob.masks), colors = Pointers(ob.colors);
      Timer tc;
      ob.csps = hull::ComputeCsps(ob.cameras, masks, colors, ob.hull, co, nullptr, &ob.depth);
      ob.ms_csp = tc.ElapsedMs();
    }
    const PairFigures f = AlignPairs(obs, truth, ao, o.strategy);
    row("stride", stride, ao.max_points, f, &by_stride);
    if (o.progress) progress.Advance();
  }
  const std::vector<align::FrameObservation>& stride1 = obs;  // the last stride was 1
  for (const int count : counts) {
    align::AlignOptions c = ao;
    c.max_points = count;
    if (count == ao.max_points) {  // measured above: the stride-1 row
      by_count.x.push_back(by_stride.x.back());
      by_count.y.push_back(by_stride.y.back());
      continue;
    }
    const PairFigures f = AlignPairs(stride1, truth, c, o.strategy);
    row("max_points", 1, count, f, &by_count);
    if (o.progress) progress.Advance();
  }
  progress.Finish();
  // The default's point, and the default's before 2026-12-24 (800 CSPs), where the sweep has it.
  viz::ChartSeries now{"the default (" + std::to_string(ao.max_points) + " CSPs)",
                       {by_stride.x.back()},
                       {by_stride.y.back()},
                       {0, 0, 0},
                       false,
                       viz::ChartMarker::kDiamond};
  viz::ChartSeries former{"the default before 2026-12-24 (800 CSPs)", {}, {}, {0.5, 0.5, 0.5}, false, viz::ChartMarker::kCross};
  for (size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] == 800 && ao.max_points != 800) {
      former.x.push_back(by_count.x[i]);
      former.y.push_back(by_count.y[i]);
    }
  }
  viz::ChartSpec chart;
  chart.title = "CSP alignment of turntable pairs (" + o.strategy + ", no initial guess): rotation error against time";
  chart.x_label = "CSPs + alignment, ms per pair (log scale)";
  chart.y_label = "rotation error (deg, mean over pairs)";
  chart.log_x = true;
  chart.series = {by_stride, by_count, now};
  if (!former.x.empty()) chart.series.push_back(former);
  return {"csp_count_sweep", csv.str(), chart};
}

}  // namespace

BenchReport BenchHull(const BenchHullOptions& o) {
  if (o.repeats < 1) throw Error("bench hull: repeats must be at least 1");
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::vector<std::string> seqs = pipeline::TurntableSequences(scene);
  const std::string seq = seqs.front();
  const std::vector<std::string> subjects = pipeline::ChooseSubjects(scene, o.subjects);

  BenchReport rep;
  rep.stage = "hull";
  rep.scene = scene_path.string();
  std::string list;
  for (const auto& s : subjects) list += (list.empty() ? "" : ",") + s;
  rep.SetConfig("subjects", list);
  rep.SetConfig("sequence", seq);
  rep.SetConfig("strategy", o.strategy);
  rep.SetConfig("refined_miss_fraction", o.refined_miss_fraction);
  rep.SetConfig("points", static_cast<int64_t>(o.points));
  std::string effects;
  for (const auto& n : scene.effects.Names()) effects += (effects.empty() ? "" : ",") + n;
  rep.SetConfig("effects", effects.empty() ? std::string("none") : effects);
  rep.SetConfig("repeats", static_cast<int64_t>(o.repeats));
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  rep.SetConfig("ranks", static_cast<int64_t>(dist::Current().size));  // the times are each item's on its rank

  if (o.rig != "true" && o.rig != "calibrated") throw Error("bench hull: --rig '" + o.rig + "' is not true or calibrated");
  rep.SetConfig("rig", o.rig);
  std::optional<capture::Rig> calibrated;
  if (o.rig == "calibrated") {
    CalibrationTrial trial;
    calibrated = CalibratedRigFor(scene, o.calibration_scene, o.threads, o.progress, &trial);
    rep.SetMetric("calibration.rot_err_deg", trial.world.max_rot_err_deg);
    rep.SetMetric("calibration.pos_err_mm", trial.world.max_pos_err_mm);
    rep.SetMetric("calibration.focal_err_pct", trial.world.max_focal_err_pct);
    rep.SetMetric("calibration.principal_err_px", trial.world.max_principal_err_px);
    rep.SetMetric("calibration.rms_px", trial.rms_px);
  }

  // Work items (over the ranks of a job, docs/scale.md): each subject's turntable model and one
  // frame's hulls, then the first subject's two sweeps. Each gives back its figures; rank 0 writes.
  auto subject_capture = [&](size_t n) { return pipeline::SyntheticCapture(scene, subjects[n], {seq}, o.cache, o.threads, o.progress); };
  const bool sweeps = !o.sweep_dir.empty() && !subjects.empty();
  std::vector<dist::WorkItem> items;
  for (const auto& subject : subjects) items.push_back({"hull " + subject, 3});
  if (sweeps) {
    items.push_back({"hull voxel sweep", 2});
    items.push_back({"hull CSP sweep", 1});
  }
  const dist::World& world = dist::Current();
  const std::vector<dist::ItemRun> runs = dist::RunItems(items, [&](int i) -> std::string {
    if (i >= static_cast<int>(subjects.size())) {
      capture::CaptureFolder cap(subject_capture(0));
      if (calibrated) cap.ReplaceRig(*calibrated);  // as the first subject's figures
      return PackSweep(i == static_cast<int>(subjects.size()) ? VoxelSweep(cap, seq, o) : CspSweep(cap, seq, o));
    }
    const std::string& subject = subjects[i];
    capture::CaptureFolder cap(subject_capture(i));
    model::TurntableOptions to;
    to.sequence = seq;
    to.strategy = o.strategy;
    to.refined_miss_fraction = o.refined_miss_fraction;
    to.align.max_points = o.points;
    to.threads = o.threads;
    to.progress = o.progress && world.size == 1;
    std::vector<std::pair<std::string, double>> on_true_rig;
    if (calibrated) {
      const model::TurntableResult r = model::BuildTurntableModel(cap, to);
      const eval::TurntableAccuracy a = eval::EvaluateTurntable(cap, r, to);
      on_true_rig = {{"rot_err_deg_mean", a.rot_err_deg_mean},
                     {"trans_err_mm_mean", a.trans_err_mm_mean},
                     {"hull_iou", a.hull_iou},
                     {"refined_iou", a.refined_iou},
                     {"refined_dist_mm_mean", a.refined_dist_visible.mean * 1e3},
                     {"refined_dist_mm_p95", a.refined_dist_visible.p95 * 1e3},
                     {"loop_drift_deg", a.loop_drift_deg}};
      cap.ReplaceRig(*calibrated);
    }
    Timer t;
    const model::TurntableResult r = model::BuildTurntableModel(cap, to);
    const double ms_model = t.ElapsedMs();
    t.Reset();
    const eval::TurntableAccuracy a = eval::EvaluateTurntable(cap, r, to);
    const double ms_eval = t.ElapsedMs();
    int ambiguous = 0;
    for (const auto& s : r.pair_summaries) ambiguous += s.ambiguous;

    // One frame's hull at the paper's resolution, octree against the dense grid.
    const auto frame = cap.LoadFrame(seq, 0, false);
    hull::HullOptions ho;
    ho.threads = o.threads;
    const HullTimes h = TimeHulls(cap.rig().cameras, Pointers(frame.mask), ho, o.repeats, o.repeats);
    if (!h.identical) throw Error("bench hull: octree and dense hulls differ on " + subject + " (a bug)");
    std::printf("bench hull: %s: rotation error %.4f deg, one hull %.1f ms%s\n", subject.c_str(), a.rot_err_deg_mean, h.octree_ms,
                dist::RankLabel(world.rank).c_str());
    std::fflush(stdout);

    const std::vector<std::pair<std::string, double>> m = {
        {"rot_err_deg_mean", a.rot_err_deg_mean},
        {"rot_err_deg_max", a.rot_err_deg_max},
        {"loop_drift_deg", a.loop_drift_deg},
        {"trans_err_mm_mean", a.trans_err_mm_mean},
        {"hull_iou", a.hull_iou},
        {"refined_iou", a.refined_iou},
        {"refined_dist_mm_mean", a.refined_dist_visible.mean * 1e3},
        {"refined_dist_mm_p95", a.refined_dist_visible.p95 * 1e3},
        {"hull_ms", h.octree_ms},
        {"dense_ms", h.dense_ms},
        {"dense_over_hull", h.dense_ms / h.octree_ms},
        {"rot_err_deg_chain_mean", a.rot_err_deg_chain_mean},
        {"loop_drift_mm", r.loop_drift_mm},
        {"refined_dist_mm_mean_all", a.refined_dist_all.mean * 1e3},
        {"refined_dist_mm_p95_all", a.refined_dist_all.p95 * 1e3},
        {"visible_fraction", a.visible_fraction},
        {"ambiguous_pairs", ambiguous},
        {"frames", r.frames},
    };
    std::vector<std::pair<std::string, double>> timings = r.timings_ms;
    timings.emplace_back("total", ms_model);
    ByteWriter w;
    w.PutString(PackFigures(m));
    w.PutString(PackFigures(on_true_rig));
    w.PutString(PackFigures(timings));
    w.Put(ms_eval);
    return w.bytes();
  });
  if (!dist::WritesOutputs()) return {};  // rank 0 writes the report and the sweeps

  std::vector<std::string> wrote;
  for (size_t n = 0; n < subjects.size(); ++n) {
    const std::string& subject = subjects[n];
    ByteReader in(runs[n].result);
    const auto m = UnpackFigures(in.GetString());
    const auto true_rig = UnpackFigures(in.GetString());
    const auto timings = UnpackFigures(in.GetString());
    const double ms_eval = in.Get<double>();
    for (const auto& [k, v] : m) {
      if (n == 0) rep.SetMetric(k, v);
      if (subjects.size() > 1) rep.SetMetric(subject + "." + k, v);
      for (const auto& [tk, tv] : true_rig) {
        if (tk != k) continue;
        const std::string prefix = subjects.size() > 1 ? subject + "." : "";
        rep.SetMetric(prefix + "true_rig." + k, tv);
        rep.SetMetric(prefix + "moved." + k, v - tv);
      }
    }
    const std::string prefix = subjects.size() > 1 ? subject + "." : "";
    for (const auto& [k, v] : timings) rep.SetTiming(prefix + "model_" + k, v);
    rep.SetTiming(prefix + "evaluation", ms_eval);
  }
  if (sweeps) {
    for (size_t i = subjects.size(); i < runs.size(); ++i) {
      const SweepFiles sweep = UnpackSweep(runs[i].result);
      WriteSweep(o.sweep_dir, sweep.name, sweep.csv, sweep.chart, "bench hull", &wrote);
    }
  }
  for (const auto& w : wrote) std::printf("wrote %s\n", w.c_str());
  AddItemTimes(&rep);  // for mmt bench scale
  return rep;
}

}  // namespace mmt::bench
