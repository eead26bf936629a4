#include "mmt/bench/all.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>

#include "mmt/bench/align.h"
#include "mmt/bench/hull.h"
#include "mmt/bench/mesh.h"
#include "mmt/bench/model.h"
#include "mmt/bench/motion.h"
#include "mmt/bench/render.h"
#include "mmt/bench/synth.h"
#include "mmt/bench/track.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/resume.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/core/version.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/pipeline/demo.h"
#include "mmt/synth/scene.h"

namespace mmt::bench {
namespace fs = std::filesystem;

namespace {

constexpr const char* kBegin = "<!-- bench all: begin -->";
constexpr const char* kEnd = "<!-- bench all: end -->";
constexpr const char* kCompareBegin = "<!-- bench all compared: begin -->";
constexpr const char* kCompareEnd = "<!-- bench all compared: end -->";

std::string Fmt(double v) {
  if (std::isnan(v)) return "-";
  char b[64];
  std::snprintf(b, sizeof(b), std::abs(v) >= 1000 ? "%.0f" : "%.3g", v);
  return b;
}

// The headline figures of each stage: (key, what it is).
struct Headline {
  const char* stage;
  std::vector<std::pair<const char*, const char*>> accuracy, time;
  const char* sweep;  // its sweep's CSV (none: "")
};

const std::vector<Headline>& Headlines() {
  static const std::vector<Headline> h = {
      {"motion",
       {{"hinge_residual_deg_mean", "hinge residual, deg"}},
       {{"read_mb_per_s", "read MB/s"}, {"retarget_us_per_frame", "retarget us/frame"}},
       ""},
      {"synth", {{"effects_unnamed_overhead", "unnamed effects' cost (ratio)"}}, {{"frames_per_s", "frames/s"}}, ""},
      {"hull",
       {{"hull_iou", "one frame's IoU"}, {"refined_iou", "refined IoU"}, {"rot_err_deg_mean", "turntable rotation error, deg"}},
       {{"hull_ms", "one hull, ms"}},
       "hull_voxel_sweep.csv"},
      {"align",
       {{"csp.rot_err_deg_mean", "CSP rotation error, deg"}, {"icp_plane.rot_err_deg_mean", "ICP point-to-plane, deg"}},
       {{"csp.ms_per_pair", "CSP ms/pair"}, {"icp_plane.ms_per_pair", "ICP ms/pair"}},
       "alignment_table.csv"},
      {"model",
       {{"joint_err_mm_mean", "joint error, mm"}, {"hinge_err_deg_mean", "hinge axis, deg"}, {"label_accuracy", "labels right"}},
       {{"ms_total", "model, ms"}},
       "model_sweep.csv"},
      {"track", {{"mpjpe_mm", "MPJPE, mm"}, {"angle_err_deg", "joint angles, deg"}}, {{"ms_per_frame", "ms/frame"}}, "track_sweep.csv"},
      {"mesh", {{"dist_mm_mean", "distance mean, mm"}, {"dist_mm_max", "distance max, mm"}}, {{"ms_total", "mesh, ms"}}, "mesh_sweep.csv"},
      {"render",
       {{"psnr_db", "PSNR, dB"}, {"ssim", "SSIM"}, {"psnr_voxel_db", "voxel baseline, dB"}},
       {{"ms_per_frame", "ms/frame"}, {"reference_ms_per_frame", "reference ms/frame"}},
       ""},
  };
  return h;
}

// A summary CSV's figures: (stage, key) -> value.
std::map<std::pair<std::string, std::string>, double> ReadSummary(const fs::path& csv) {
  if (!fs::exists(csv)) throw InputError(csv.string(), 0, "", "no such summary (a bench_all_summary.csv of mmt bench all)");
  std::istringstream in(ReadTextFile(csv));
  std::map<std::pair<std::string, std::string>, double> out;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (n == 1) {
      if (line != "stage,key,value") throw InputError(csv.string(), n, "header", "expected 'stage,key,value', found '" + line + "'");
      continue;
    }
    if (line.empty()) continue;
    const size_t a = line.find(','), b = a == std::string::npos ? a : line.find(',', a + 1);
    if (b == std::string::npos) throw InputError(csv.string(), n, "value", "expected stage,key,value, found '" + line + "'");
    const std::string value = line.substr(b + 1);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (end == value.c_str() || *end != '\0') throw InputError(csv.string(), n, "value", "'" + value + "' is not a number");
    out[{line.substr(0, a), line.substr(a + 1, b - a - 1)}] = v;
  }
  return out;
}

}  // namespace

std::string CompareBenchAll(const fs::path& before_csv, const std::string& before_label, const fs::path& after_csv, const std::string& after_label) {
  const auto before = ReadSummary(before_csv), after = ReadSummary(after_csv);
  std::ostringstream md;
  md << "| stage | figure | " << before_label << " | " << after_label << " | " << after_label << " / " << before_label
     << " |\n|---|---|---|---|---|\n";
  auto row = [&](const std::string& stage, const std::string& key, const std::string& what) {
    const auto b = before.find({stage, key}), a = after.find({stage, key});
    if (b == before.end() && a == after.end()) return;
    const double vb = b == before.end() ? std::nan("") : b->second, va = a == after.end() ? std::nan("") : a->second;
    const std::string ratio = std::isnan(vb) || std::isnan(va) || vb == 0 ? "-" : Fmt(va / vb);
    md << "| " << stage << " | " << what << " | " << Fmt(vb) << " | " << Fmt(va) << " | " << ratio << " |\n";
  };
  for (const Headline& h : Headlines()) {
    for (const auto& [k, what] : h.accuracy) row(h.stage, k, what);
    for (const auto& [k, what] : h.time) row(h.stage, k, what);
  }
  return md.str();
}

std::string ReplaceComparisonBlock(const std::string& md, const std::string& block) {
  const std::string full = std::string(kCompareBegin) + "\n" + block + kCompareEnd;
  const size_t a = md.find(kCompareBegin), b = md.find(kCompareEnd);
  if (a != std::string::npos && b != std::string::npos && b > a) return md.substr(0, a) + full + md.substr(b + std::string(kCompareEnd).size());
  // At the top: after the title line and the paragraph below it (the first blank line after text).
  size_t at = 0;
  if (md.rfind("# ", 0) == 0) {
    const size_t text = md.find_first_not_of('\n', md.find('\n'));
    const size_t blank = text == std::string::npos ? std::string::npos : md.find("\n\n", text);
    at = blank == std::string::npos ? md.size() : blank + 2;
  }
  return md.substr(0, at) + full + "\n\n" + md.substr(at);
}

std::string ReplaceBenchAllBlock(const std::string& md, const std::string& block) {
  const std::string full = std::string(kBegin) + "\n" + block + kEnd;
  const size_t a = md.find(kBegin), b = md.find(kEnd);
  if (a == std::string::npos || b == std::string::npos || b < a) return md + (md.empty() || md.back() == '\n' ? "" : "\n") + "\n" + full + "\n";
  return md.substr(0, a) + full + md.substr(b + std::string(kEnd).size());
}

namespace {

// One stage of the bench, its sweeps, tables and figures written under `out`.
BenchReport RunStage(const std::string& s, const BenchAllOptions& o, const fs::path& scene, const fs::path& model_scene, const fs::path& out) {
  // What the stages' options share, each set where a stage has it: the scene, the caches, the
  // sweeps' folder, the threads, no progress bars, the clean scene only.
  auto common = [&](auto& b) {
    b.scene = scene;
    if constexpr (requires { b.cache; }) b.cache = o.cache;
    if constexpr (requires { b.model_dir; }) b.model_dir = o.model_dir;
    if constexpr (requires { b.sweep_dir; }) b.sweep_dir = out;
    if constexpr (requires { b.threads; }) b.threads = o.threads;
    if constexpr (requires { b.progress; }) b.progress = false;
    if constexpr (requires { b.effects_scene; }) b.effects_scene = "none";
  };
  BenchReport r;
  if (s == "motion") {
    BenchMotionOptions b;
    common(b);
    b.repeats = o.quick ? 1 : 5;
    r = BenchMotion(b);
  } else if (s == "synth") {
    BenchSynthOptions b;
    common(b);
    b.frames = o.quick ? 2 : 10;
    b.repeats = o.quick ? 1 : 5;
    b.sensor_cameras = o.quick ? 1 : 2;
    r = BenchSynth(b);
  } else if (s == "hull") {
    BenchHullOptions b;
    common(b);
    if (o.quick) {
      b.sweep_voxels_m = {0.04, 0.02};
      b.sweep_pairs = 2;
      b.repeats = 1;
    }
    r = BenchHull(b);
  } else if (s == "align") {
    BenchAlignOptions b;
    common(b);
    b.pairs = o.quick ? 2 : 10;
    b.table = out / "alignment_table.md";
    r = BenchAlign(b);
  } else if (s == "model") {
    BenchModelOptions b;
    common(b);
    b.scene = model_scene;
    if (o.quick) {
      b.subjects = {"subject1"};
      b.build = pipeline::QuickModelOptions();
      // The sweep's default point alone, taken from the model just built: the sweep's table and
      // chart are written, and no second model is built (under the sanitizers, CI's run, that
      // second model took longer than the rest of the quick bench's model stage).
      b.sweep_voxels_m = {};
      b.sweep_points = {};
      b.sweep_iterations = {};
    }
    r = BenchModel(b);
  } else if (s == "track") {
    BenchTrackOptions b;
    common(b);
    if (o.quick) {
      b.estimated = false;
      b.subjects = {"subject1"};
      b.motions = {"throw"};
      b.sweep_strategies = {"hierarchical", "all_at_once"};
      b.sweep_iterations = {2};
      b.sweep_step_tolerances = {0};
      b.sweep_points = {300};
      b.sweep_scales = {0.5};
      b.sweep_frames = 4;
    }
    r = BenchTrack(b);
  } else if (s == "mesh") {
    BenchMeshOptions b;
    common(b);
    if (o.quick) {
      b.voxel_m = 0.01;
      b.surface.target_edge_m = 0.02;
      b.sweep_edges_m = {0.03};
      b.sweep_smoothing = {};
      b.sweep_angle_area = {};
      b.sweep_remesh = {};
      b.sweep_pre_collapse = {};
      b.sweep_blur = {};
    }
    r = BenchMesh(b);
  } else if (s == "render") {
    BenchRenderOptions b;
    common(b);
    b.frames = o.quick ? 2 : 4;
    b.source_frames = o.quick ? 6 : 30;
    b.figure_dir = out;
    r = BenchRender(b);
  }
  if (r.stage.empty()) r.stage = s;
  return r;
}

// A stage's time in a full run (docs/benchmarks.md's "bench time", 2026-12-24; the quick run's
// are in proportion): only the order the ranks take the stages in uses it, longest first.
double EstimatedSeconds(const std::string& stage) {
  static const std::map<std::string, double> full = {{"motion", 0.1}, {"synth", 80},  {"hull", 100}, {"align", 15},
                                                     {"model", 990},  {"track", 290}, {"mesh", 500}, {"render", 160}};
  const auto it = full.find(stage);
  return it == full.end() ? 1.0 : it->second;
}

// Moves every file under `from` (but `except`) to the same place under `to`, folders made.
void MoveTree(const fs::path& from, const fs::path& to, const fs::path& except) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(from)) {
    if (e.is_regular_file() && e.path() != except) files.push_back(e.path());
  }
  for (const auto& f : files) {
    const fs::path target = to / fs::relative(f, from);
    fs::create_directories(target.parent_path());
    fs::rename(f, target);
  }
}

}  // namespace

BenchAllResult BenchAll(const BenchAllOptions& o) {
  if (!o.baseline.empty()) ReadSummary(o.baseline);  // a bad baseline is refused before the hour's run, not after
  std::vector<std::string> stages = o.stages;
  if (stages.empty()) stages = {"motion", "synth", "hull", "align", "model", "track", "mesh", "render"};
  for (const auto& s : stages) {
    bool known = false;
    for (const auto& h : Headlines()) known = known || s == h.stage;
    if (!known) throw Error("bench all: --stages: unknown stage '" + s + "' (motion, synth, hull, align, model, track, mesh, render)");
  }
  const fs::path scene = synth::DefaultScenePath(o.quick ? "quick" : "paper");
  // The quick model scene has exercises the joint search can follow (12 frames, 80 degrees).
  const fs::path model_scene = synth::DefaultScenePath(o.quick ? "demo_quick" : "paper");
  const dist::World& world = dist::Current();
  // Each stage is a work item (dist/work_queue.h): it writes its sweeps and figures under
  // <out>/.bench_all_items/<stage>/ and, last, its report there; rank 0 moves them into <out>
  // once every stage is done. A rerun with the same settings keeps the stages whose report is
  // there (a job that was stopped resumes), other settings start over.
  const fs::path items_dir = o.out_dir / ".bench_all_items";
  if (world.rank == 0) {
    fs::create_directories(o.out_dir);
    ResumeStamp stamp;
    stamp.Add("version", VersionString());
    stamp.Add("quick", o.quick ? "yes" : "no");
    stamp.Add("cache", fs::absolute(o.cache).string());
    stamp.Add("model_dir", fs::absolute(o.model_dir).string());
    std::vector<fs::path> clear;
    for (const auto& s : stages) clear.push_back(items_dir / s);
    fs::create_directories(items_dir);
    ResumeOrStartOver(items_dir / "settings.txt", stamp, clear);
  }
  // The stages every rank runs together (the model, mesh and track stages, below).
  std::vector<bool> together(stages.size(), false);
  // One stage, staged under its folder: its report last (kept by a rerun), or the one kept.
  auto run_stage = [&](int i) {
    const std::string& s = stages[i];
    const fs::path dir = items_dir / s, done = dir / "report.json";
    if (fs::exists(done)) {
      if (world.rank == 0) std::printf("bench all: %s (kept from the run before)\n", s.c_str());
      std::fflush(stdout);
      return ReadTextFile(done);
    }
    if (world.rank == 0 || !together[i]) {
      fs::remove_all(dir);
      fs::create_directories(dir);
    }
    if (world.rank == 0 || !together[i]) std::printf("bench all: %s%s\n", s.c_str(), together[i] ? "" : dist::RankLabel(world.rank).c_str());
    std::fflush(stdout);
    Timer t;
    BenchReport r = RunStage(s, o, scene, model_scene, dir);
    if (world.rank != 0 && together[i]) return std::string();  // rank 0 has the stage's report
    // The stage's time, on the rank that ran it (all of them for a stage they ran together), goes
    // with its report.
    r.SetConfig("bench_all_stage_ms", t.ElapsedMs());
    r.SetConfig("bench_all_rank", static_cast<int64_t>(together[i] ? -1 : world.rank));
    r.SetConfig("bench_all_ranks", static_cast<int64_t>(world.size));
    const std::string json = ToJson(r);
    WriteFileAtomic(done, json);
    return json;
  };
  // The model stage first, every rank on its items together (its builds' turntables and
  // exercises spread over the ranks: alone it bounds the job), so that the mesh and track stages
  // find its models as they do alone; then the mesh stage so (its meshes and sweep points; one
  // item, it became the bound), and the track stage (its runs and sweep points; one item, it was
  // the next bound, docs/scale.md); then the other stages, each a work item whose own items run
  // in turn on its rank.
  std::vector<dist::ItemRun> runs(stages.size());
  for (const char* first : {"model", "mesh", "track"}) {
    const size_t i = std::find(stages.begin(), stages.end(), std::string(first)) - stages.begin();
    if (i == stages.size()) continue;
    together[i] = true;
    dist::SyncRanks();  // rank 0 has prepared the staging folder
    Timer t;
    runs[i].result = run_stage(static_cast<int>(i));
    runs[i].ms = t.ElapsedMs();
  }
  std::vector<int> rest;
  std::vector<dist::WorkItem> items;
  for (size_t i = 0; i < stages.size(); ++i) {
    if (together[i]) continue;
    rest.push_back(static_cast<int>(i));
    items.push_back({"bench all: " + stages[i], EstimatedSeconds(stages[i])});
  }
  const std::vector<dist::ItemRun> rest_runs = dist::RunItems(items, [&](int k) { return run_stage(rest[k]); });
  for (size_t k = 0; k < rest_runs.size(); ++k) runs[rest[k]] = rest_runs[k];
  if (world.rank != 0) return {};  // rank 0 writes every report, table and chart

  Timer gather;
  BenchAllResult res;
  std::vector<double> stage_ms;
  std::vector<std::string> stage_where;  // with several ranks, the one that ran the stage
  for (size_t i = 0; i < stages.size(); ++i) {
    const fs::path dir = items_dir / stages[i];
    BenchReport r = ParseReport(runs[i].result, (dir / "report.json").string());
    const ConfigValue* ms = r.Config("bench_all_stage_ms");
    stage_ms.push_back(ms && std::holds_alternative<double>(*ms) ? std::get<double>(*ms) : runs[i].ms);
    const ConfigValue* rank = r.Config("bench_all_rank");
    const ConfigValue* ranks = r.Config("bench_all_ranks");
    const bool several = ranks && std::holds_alternative<int64_t>(*ranks) && std::get<int64_t>(*ranks) > 1;
    const int64_t on = rank && std::holds_alternative<int64_t>(*rank) ? std::get<int64_t>(*rank) : 0;
    stage_where.push_back(!several ? "" : on < 0 ? " (every rank)" : " (rank " + std::to_string(on) + ")");
    MoveTree(dir, o.out_dir, dir / "report.json");
    const fs::path json = o.out_dir / ("bench_" + stages[i] + ".json");
    WriteJson(r, json);
    res.written.push_back(json);
    res.reports.push_back(std::move(r));
  }

  // The summary: a row per stage, its headline accuracy and time, its sweep.
  std::ostringstream md, csv;
  md << "Summary of `mmt bench all" << (o.quick ? " --quick" : "") << "` (scenes " << scene.filename().string()
     << (model_scene != scene ? " and " + model_scene.filename().string() + " for the models" : std::string())
     << "; one run, figures as measured):\n\n";
  md << "| stage | accuracy | time | sweep | bench time |\n|---|---|---|---|---|\n";
  csv << "stage,key,value\n";
  for (size_t i = 0; i < stages.size(); ++i) {
    const BenchReport& r = res.reports[i];
    const Headline* h = nullptr;
    for (const auto& x : Headlines())
      if (stages[i] == x.stage) h = &x;
    std::string acc, tim;
    for (const auto& [k, what] : h->accuracy) {
      acc += (acc.empty() ? "" : "; ") + std::string(what) + " " + Fmt(r.Metric(k));
      csv << stages[i] << "," << k << "," << r.Metric(k) << "\n";
    }
    for (const auto& [k, what] : h->time) {
      tim += (tim.empty() ? "" : "; ") + std::string(what) + " " + Fmt(r.Metric(k));
      csv << stages[i] << "," << k << "," << r.Metric(k) << "\n";
    }
    std::string sweep = "-";
    if (*h->sweep && fs::exists(o.out_dir / h->sweep)) {
      // Paths as the Markdown file sees them.
      std::error_code ec;
      fs::path rel = fs::relative(o.out_dir, o.benchmarks_md.parent_path().empty() ? fs::path(".") : o.benchmarks_md.parent_path(), ec);
      if (ec || rel.empty()) rel = o.out_dir;
      sweep = "`" + (rel / h->sweep).string() + "`";
      const std::string png = fs::path(h->sweep).stem().string() + ".png";
      if (fs::exists(o.out_dir / "images" / png)) sweep += ", ![" + std::string(h->stage) + " sweep](" + (rel / "images" / png).string() + ")";
    }
    md << "| " << stages[i] << " | " << acc << " | " << tim << " | " << sweep << " | " << Fmt(stage_ms[i] / 1000) << " s" << stage_where[i] << " |\n";
  }
  res.summary_md = md.str();
  WriteFileAtomic(o.out_dir / "bench_all_summary.csv", csv.str());
  res.written.push_back(o.out_dir / "bench_all_summary.csv");
  const std::string old = fs::exists(o.benchmarks_md) ? ReadTextFile(o.benchmarks_md) : std::string();
  std::string updated = ReplaceBenchAllBlock(old, res.summary_md);
  if (!o.baseline.empty()) {
    res.comparison_md = CompareBenchAll(o.baseline, o.baseline_label, o.out_dir / "bench_all_summary.csv", o.label);
    updated = ReplaceComparisonBlock(updated, res.comparison_md);
  }
  WriteFileAtomic(o.benchmarks_md, updated);
  res.written.push_back(o.benchmarks_md);
  fs::remove_all(items_dir);  // every stage's files are in place
  // What gathering cost rank 0, for mmt bench scale's simulation (docs/scale.md).
  BenchReport timing;
  timing.stage = "all";
  timing.SetConfig("ranks", static_cast<int64_t>(world.size));
  timing.SetTiming("gather", gather.ElapsedMs());
  WriteJson(timing, o.out_dir / "bench_all_timing.json");
  res.written.push_back(o.out_dir / "bench_all_timing.json");
  return res;
}

}  // namespace mmt::bench
