// mmt bench <stage>: measured figures, written with --json as {stage, scene, config, metrics, timings_ms}.

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mmt/bench/align.h"
#include "mmt/bench/all.h"
#include "mmt/bench/calibrate.h"
#include "mmt/bench/hull.h"
#include "mmt/bench/mesh.h"
#include "mmt/bench/model.h"
#include "mmt/bench/motion.h"
#include "mmt/bench/novel.h"
#include "mmt/bench/render.h"
#include "mmt/bench/scale.h"
#include "mmt/bench/segment.h"
#include "mmt/bench/synth.h"
#include "mmt/bench/track.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/report.h"
#include "mmt/core/text.h"
#include "mmt/core/units.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
#include "mmt/ibr/settings.h"
#include "mmt/ingest/segment.h"
#include "mmt/pipeline/demo.h"

namespace mmt::cli {
namespace {

void Print(const BenchReport& r) {
  std::printf("%s on %s\n", r.stage.c_str(), r.scene.c_str());
  for (const auto& [k, v] : r.metrics) std::printf("  %-28s %.6g\n", k.c_str(), v);
  for (const auto& [k, v] : r.timings_ms) std::printf("  %-28s %.3f ms\n", (k + " (time)").c_str(), v);
}

// Under several ranks (docs/scale.md) rank 0 alone prints and writes the report; the others
// return from the bench with nothing to write.
void Emit(const BenchReport& r, const std::string& json) {
  if (dist::Current().rank != 0) return;
  Print(r);
  if (!json.empty()) {
    WriteJson(r, json);
    Wrote(json);
  }
}

// A spread bench (docs/scale.md): its finished work items kept under <cache>/.kept_items until its
// report is written, so that a stopped job run again resumes from them (dist::KeepFinishedItems).
template <typename Bench>
void EmitKeepingItems(const std::string& what, const std::filesystem::path& cache, const std::string& json, Bench bench) {
  dist::KeepFinishedItems keep(cache / ".kept_items", what, CommandSettings());
  Emit(bench(), json);
  keep.Done();
}

}  // namespace

void AddBenchCommands(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks of the pipeline's stages (figures for docs/benchmarks.md)");
  bench->require_subcommand(1);

  struct MotionArgs {
    bench::BenchMotionOptions options;
    std::string file, asf, json, scene;
  };
  auto m = std::make_shared<MotionArgs>();
  auto* motion = bench->add_subcommand("motion", "Reading, retargeting and forward kinematics of a motion file");
  motion->add_option("--file", m->file, "BVH or AMC file (default: the built-in exercise motion)");
  motion->add_option("--asf", m->asf, "ASF skeleton for an AMC file");
  motion->add_option("--repeats", m->options.repeats, "repetitions; timings are medians")->check(Bounded(1, 1000))->capture_default_str();
  motion->add_option("--json", m->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  motion->add_option("--scene", m->scene, "scene whose first subject's model receives the motion (default: paper.yaml)");
  motion->callback([m] {
    m->options.file = m->file;
    m->options.asf = m->asf;
    m->options.scene = m->scene;
    const BenchReport r = bench::BenchMotion(m->options);
    Print(r);
    if (!m->json.empty()) {
      WriteJson(r, m->json);
      Wrote(m->json);
    }
  });

  struct SynthArgs {
    bench::BenchSynthOptions options;
    std::string scene, json;
  };
  auto s = std::make_shared<SynthArgs>();
  auto* synth = bench->add_subcommand("synth", "Synthetic world: frames per second, cost of unnamed effects");
  synth->add_option("--scene", s->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  synth->add_option("--frames", s->options.frames, "frames of the first sequence")->check(Bounded(1, 100000))->capture_default_str();
  synth->add_option("--repeats", s->options.repeats, "repetitions; timings are medians")->check(Bounded(1, 1000))->capture_default_str();
  synth->add_option("--threads", s->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  synth->add_option("--sensor-cameras", s->options.sensor_cameras, "views of the sensor sweep (point4, area at supersample 1-8 against 16; 0: none)")
      ->check(Bounded(0, 256))
      ->capture_default_str();
  synth->add_option("--json", s->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  synth->callback([s] {
    s->options.scene = s->scene;
    const BenchReport r = bench::BenchSynth(s->options);
    Print(r);
    if (!s->json.empty()) {
      WriteJson(r, s->json);
      Wrote(s->json);
    }
  });
  struct SegmentArgs {
    bench::BenchSegmentOptions options;
    std::string scene, json, cache = "runs/cache";
  };
  auto sg = std::make_shared<SegmentArgs>();
  auto* seg = bench->add_subcommand("segment",
                                    "Silhouettes from the background (mmt segment's methods) against the exact masks of the synthetic busy studio");
  seg->add_option("--scene", sg->scene, "scene with the background effect (default: datasets_synthetic/scenes/segment.yaml)");
  seg->add_option("--methods", sg->options.methods, "methods to score (default: all: " + ingest::SegmentMethodList() + ")")->delimiter(',');
  seg->add_option("--frames", sg->options.frames, "frames scored (0: all)")->check(Bounded(0, 100000))->capture_default_str();
  seg->add_option("--cache", sg->cache, "where synthesised captures are kept between runs")->capture_default_str();
  seg->add_option("--threads", sg->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  seg->add_option("--json", sg->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  seg->callback([sg] {
    sg->options.scene = sg->scene;
    sg->options.cache = sg->cache;
    const BenchReport r = bench::BenchSegment(sg->options);
    Print(r);
    if (!sg->json.empty()) {
      WriteJson(r, sg->json);
      Wrote(sg->json);
    }
  });
  struct NovelArgs {
    bench::BenchNovelOptions options;
    std::string capture, json, figure, voxel, weighting = "paper";
  };
  auto nv = std::make_shared<NovelArgs>();
  auto* novel = bench->add_subcommand("novel",
                                      "Novel views of a real (or synthetic) capture: every camera rendered from the others (their visual "
                                      "hull, meshed; the paper's weights and the textured mesh) against its image inside its silhouette");
  novel->add_option("--capture", nv->capture, "capture folder")->required();
  novel->add_option("--sequence", nv->options.sequence, "sequence (default: the first)");
  novel->add_option("--frame", nv->options.frame, "frame")->check(Bounded(0, 10000000))->capture_default_str();
  novel->add_option("--voxel", nv->voxel, "the hull's voxel, e.g. 2mm (default: the carving volume's longest side / 200)")
      ->check(BoundedLength(0.0001, 0.5));
  novel->add_option("--min-views", nv->options.view.min_views, "a voxel fewer cameras than this see is empty")
      ->check(Bounded(1, 1000))
      ->capture_default_str();
  novel->add_option("--miss-fraction", nv->options.view.miss_fraction, "a voxel may lie outside this share of the silhouettes and stay")
      ->check(Bounded(0, 0.99))
      ->capture_default_str();
  novel->add_option("--n", nv->options.view.render.n, ibr::RenderSettingHelp("n"))->check(Bounded(1, 256))->capture_default_str();
  novel->add_option("--weighting", nv->weighting, ibr::WeightingHelp())->capture_default_str();
  novel->add_option("--threads", nv->options.view.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  novel->add_option("--figure", nv->figure, "every camera's real image, render and textured baseline in one PNG");
  novel->add_option("--json", nv->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  novel->callback([nv] {
    nv->options.capture = nv->capture;
    nv->options.figure = nv->figure;
    nv->options.view.render.weighting = ibr::ParseWeighting(nv->weighting);
    if (!nv->voxel.empty()) nv->options.view.voxel_m = ParseLength(nv->voxel);
    const BenchReport r = bench::BenchNovel(nv->options);
    Print(r);
    if (!nv->figure.empty()) Wrote(nv->figure);
    if (!nv->json.empty()) {
      WriteJson(r, nv->json);
      Wrote(nv->json);
    }
  });
  struct CalibrateArgs {
    bench::BenchCalibrateOptions options;
    std::string scene, json, sweep_dir = "docs", write_images, distortion = "lens";
    bool no_sweep = false, hold_intrinsics = false;
  };
  auto ca = std::make_shared<CalibrateArgs>();
  auto* cal = bench->add_subcommand("calibrate",
                                    "Camera calibration against the true rig: a board moved through the synthetic studio, intrinsics and rig "
                                    "calibrated from its rendered images; a sweep over board poses and corner noise");
  cal->add_option("--scene", ca->scene, "scene with a board sequence (default: datasets_synthetic/scenes/calibration.yaml)");
  cal->add_option("--corner-noise", ca->options.trial.corner_noise_px, "Gaussian noise added to every corner found, pixels (sigma)")
      ->check(Bounded(0, 100))
      ->capture_default_str();
  cal->add_option("--seed", ca->options.trial.seed, "seed of the corner noise")->check(Bounded(0, 99999999))->capture_default_str();
  cal->add_option("--trials", ca->options.trials,
                  "draws of the corner noise over the same images: their median and worst as <key>_trials_median, <key>_trials_worst")
      ->check(Bounded(1, 1000))
      ->capture_default_str();
  cal->add_option("--views", ca->options.trial.views, "board poses used (0: the whole sequence)")->check(Bounded(0, 100000))->capture_default_str();
  cal->add_option("--distortion", ca->distortion,
                  "distortion model calibrated: k1k2, k1k2p1p2, k1k2p1p2k3, or lens: the smallest of them that holds the scene's lens")
      ->capture_default_str();
  cal->add_option("--intrinsics-views", ca->options.trial.intrinsics_views,
                  "OpenCV's intrinsics, the bundle adjustment's start, from at most this many views a camera (0: all)")
      ->check(Bounded(0, 100000))
      ->capture_default_str();
  cal->add_flag("--hold-intrinsics", ca->hold_intrinsics, "keep each camera's OpenCV intrinsics in the bundle adjustment (default: refined)");
  cal->add_flag("--projected-corners", ca->options.render.projected_corners,
                "the corners' exact projections (plus --corner-noise) instead of rendered images and the detector: the calibration alone");
  cal->add_option("--write-images", ca->write_images, "also write the rendered board images (<camera>/<view>.png), the true rig and cameras here");
  cal->add_option("--sweep-dir", ca->sweep_dir, "where the sweep's CSV (and chart under images/) go")->capture_default_str();
  cal->add_flag("--no-sweep", ca->no_sweep, "skip the sweep over board poses and corner noise");
  cal->add_option("--threads", ca->options.render.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  cal->add_option("--json", ca->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  cal->callback([ca] {
    ca->options.scene = ca->scene;
    ca->options.sweep_dir = ca->no_sweep ? std::string() : ca->sweep_dir;
    ca->options.render.write_images = ca->write_images;
    ca->options.trial.refine_intrinsics = !ca->hold_intrinsics;
    ca->options.model_from_lens = ca->distortion == "lens";
    if (!ca->options.model_from_lens) ca->options.trial.model = calib::ParseDistortionModel(ca->distortion);
    const BenchReport r = bench::BenchCalibrate(ca->options);
    Print(r);
    if (!ca->json.empty()) {
      WriteJson(r, ca->json);
      Wrote(ca->json);
    }
  });

  struct HullArgs {
    bench::BenchHullOptions options;
    std::string scene, json, cache = "runs/cache", sweep_dir = "docs";
    std::vector<std::string> subjects;
    bool no_sweep = false;
  };
  auto h = std::make_shared<HullArgs>();
  auto* hull = bench->add_subcommand("hull", "Visual hulls and SFSAT on the turntable against truth; voxel-size and CSP-count sweeps");
  hull->add_option("--scene", h->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  hull->add_option("--subjects", h->subjects, "subjects, comma-separated, or 'all' (default: the scene's first)")->delimiter(',');
  hull->add_option("--strategy", h->options.strategy, "alignment strategy of the turntable")->capture_default_str();
  hull->add_option("--refined-miss-fraction", h->options.refined_miss_fraction, "see mmt model turntable")
      ->check(Bounded(0, 0.99))
      ->capture_default_str();
  hull->add_option("--points", h->options.points, "points each turntable pair's alignment uses per direction (mmt model turntable --points)")
      ->check(Bounded(10, 1e6))
      ->capture_default_str();
  hull->add_option("--repeats", h->options.repeats, "hull timings: medians of this many runs")->check(Bounded(1, 1000))->capture_default_str();
  hull->add_option("--cache", h->cache, "where synthesised captures are kept between runs")->capture_default_str();
  hull->add_option("--sweep-dir", h->sweep_dir, "where the sweeps' CSV (and charts under images/) go")->capture_default_str();
  hull->add_flag("--no-sweep", h->no_sweep, "skip the voxel-size and CSP-count sweeps");
  hull->add_option("--sweep-pairs", h->options.sweep_pairs, "turntable pairs aligned per CSP setting")
      ->check(Bounded(1, 10000))
      ->capture_default_str();
  hull->add_option("--rig", h->options.rig,
                   "true: the capture's rig; calibrated: also on the rig mmt calibrates from a board sequence, "
                   "with how far each figure moves (moved.<key>)")
      ->capture_default_str();
  hull->add_option("--calibration-scene", h->options.calibration_scene,
                   "the board sequence --rig calibrated calibrates from (default: calibration.yaml)");
  hull->add_option("--threads", h->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  hull->add_option("--json", h->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  hull->callback([h] {
    h->options.scene = h->scene;
    h->options.subjects = h->subjects;
    h->options.cache = h->cache;
    h->options.sweep_dir = h->no_sweep ? std::string() : h->sweep_dir;
    EmitKeepingItems("bench hull", h->options.cache, h->json, [h] { return bench::BenchHull(h->options); });
  });

  struct ModelArgs {
    bench::BenchModelOptions options;
    std::string scene, effects_scene, json, cache = "runs/cache", sweep_dir = "docs";
    std::vector<std::string> subjects = {"all"};
    bool no_sweep = false, quick = false;
  };
  auto mo = std::make_shared<ModelArgs>();
  auto* model = bench->add_subcommand("model", "Kinematic models (turntable and joint exercises) against truth, clean and with effects; a sweep");
  model->add_option("--scene", mo->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  model->add_option("--effects-scene", mo->effects_scene, "the same with effects (default: <scene>_effects.yaml; 'none' to skip)");
  model->add_option("--subjects", mo->subjects, "subjects, comma-separated, or 'all'")->delimiter(',')->capture_default_str();
  model->add_option("--cache", mo->cache, "where synthesised captures are kept between runs")->capture_default_str();
  model->add_option("--model-dir", mo->options.model_dir, "where the models built go")->capture_default_str();
  model->add_option("--sweep-dir", mo->sweep_dir, "where the sweep's CSV (and chart under images/) go")->capture_default_str();
  model->add_flag("--no-sweep", mo->no_sweep, "skip the sweep");
  model->add_flag("--quick", mo->quick, "the quick build's settings (mmt demo --quick's, mmt bench all --quick's): fewer alternations and points");
  model->add_option("--threads", mo->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  model->add_option("--json", mo->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  model->callback([mo] {
    mo->options.scene = mo->scene;
    mo->options.effects_scene = mo->effects_scene;
    mo->options.subjects = mo->subjects;
    mo->options.cache = mo->cache;
    mo->options.sweep_dir = mo->no_sweep ? std::string() : mo->sweep_dir;
    if (mo->quick) mo->options.build = pipeline::QuickModelOptions();
    EmitKeepingItems("bench model", mo->options.cache, mo->json, [mo] { return bench::BenchModel(mo->options); });
  });

  struct TrackArgs {
    bench::BenchTrackOptions options;
    std::string scene, effects_scene, json, sweep_dir = "docs";
    bool no_sweep = false, no_estimated = false;
  };
  auto tr = std::make_shared<TrackArgs>();
  auto* trk = bench->add_subcommand("track",
                                    "Markerless motion capture against truth: true and estimated models, clean and with effects; strategies; sweeps");
  trk->add_option("--scene", tr->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  trk->add_option("--effects-scene", tr->effects_scene, "the same with effects (default: <scene>_effects.yaml; 'none' to skip)");
  trk->add_option("--subjects", tr->options.subjects, "subjects, comma-separated, or 'all'")->delimiter(',')->capture_default_str();
  trk->add_option("--motions", tr->options.motions, "motions (sequences), comma-separated")->delimiter(',')->capture_default_str();
  trk->add_option("--cache", tr->options.cache, "where synthesised captures are kept between runs")->capture_default_str();
  trk->add_option("--model-dir", tr->options.model_dir, "estimated models, <dir>/<scene>/<subject> (built when missing)")->capture_default_str();
  trk->add_flag("--rebuild-models", tr->options.rebuild_models, "build the estimated models even when they are there");
  trk->add_flag("--no-estimated", tr->no_estimated, "only the true model (no model builds, no effects runs)");
  trk->add_option("--strategy", tr->options.track.strategy, "strategy of the main runs (mmt track --list)")->capture_default_str();
  trk->add_option("--iterations", tr->options.track.iterations, "solver iterations a stage, at most (mmt track --iterations)")
      ->check(Bounded(1, 10000))
      ->capture_default_str();
  trk->add_option("--step-tolerance", tr->options.track.step_tolerance, "a stage's solve stops once its step is shorter (mmt track --step-tolerance)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  trk->add_option("--compare", tr->options.compare_strategies, "strategies compared (default: all)")->delimiter(',');
  trk->add_option("--compare-motions", tr->options.compare_motions, "motions the strategies are compared on")->delimiter(',')->capture_default_str();
  trk->add_option("--max-frames", tr->options.max_frames, "frames per motion (-1: all)")->check(Bounded(-1, 10000000))->capture_default_str();
  trk->add_option("--sweep-dir", tr->sweep_dir, "where the sweep's CSV (and chart under images/) go")->capture_default_str();
  trk->add_option("--sweep-frames", tr->options.sweep_frames, "frames of the first motion each sweep point tracks")
      ->check(Bounded(1, 1000000))
      ->capture_default_str();
  trk->add_option("--sweep-strategies", tr->options.sweep_strategies, "strategies swept (one curve each)")->delimiter(',')->capture_default_str();
  trk->add_flag("--no-sweep", tr->no_sweep, "skip the sweep");
  trk->add_option("--threads", tr->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  trk->add_option("--json", tr->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  trk->callback([tr] {
    tr->options.scene = tr->scene;
    tr->options.effects_scene = tr->effects_scene;
    tr->options.estimated = !tr->no_estimated;
    tr->options.sweep_dir = tr->no_sweep ? std::string() : tr->sweep_dir;
    EmitKeepingItems("bench track", tr->options.cache, tr->json, [tr] { return bench::BenchTrack(tr->options); });
  });

  struct RenderArgs {
    bench::BenchRenderOptions options;
    std::string scene, json, figure_dir = "docs";
    bool no_figure = false;
  };
  auto re = std::make_shared<RenderArgs>();
  auto* rnd = bench->add_subcommand("render",
                                    "Image-based rendering against the exact images: n = 1, 5, 9, ULR, figure 5's baselines, the estimated model; "
                                    "per-step times and the reference renderer");
  rnd->add_option("--scene", re->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  rnd->add_option("--subject", re->options.subject, "the subject rendered (default: the scene's first)");
  rnd->add_option("--motion", re->options.motion, "the scene sequence whose motion the subject performs")->capture_default_str();
  rnd->add_option("--frames", re->options.frames, "target frames spread over the motion")->check(Bounded(1, 10000))->capture_default_str();
  rnd->add_option("--source-frames", re->options.source_frames, "source frames J of the turntable (x the rig's cameras)")
      ->check(Bounded(0, 100000))
      ->capture_default_str();
  rnd->add_option("--cache", re->options.cache, "where synthesised captures are kept between runs")->capture_default_str();
  rnd->add_option("--model-dir", re->options.model_dir, "estimated models, <dir>/<scene>/<subject> (skipped when missing)")->capture_default_str();
  rnd->add_option("--figure-dir", re->figure_dir, "where figure 5 (images/render_fig5.png) and its table (render_fig5.csv) go")
      ->capture_default_str();
  rnd->add_flag("--no-figure", re->no_figure, "skip figure 5");
  rnd->add_flag("!--no-superres", re->options.superres, "skip the super-resolved albedo (psnr_superres_db)");
  auto& sro = re->options.superres_options;
  rnd->add_option("--superres-texel-m", sro.texel_m, "super-resolved albedo: texel spacing on the rest surface, metres")
      ->check(Bounded(1e-4, 1.0))
      ->capture_default_str();
  rnd->add_option("--superres-supersample", sro.supersample, "super-resolved albedo: sub-pixels a pixel along each axis")
      ->check(Bounded(1, 8))
      ->capture_default_str();
  rnd->add_option("--superres-smoothness", sro.smoothness, "super-resolved albedo: smoothness weight (relative to the texels' mean support)")
      ->check(Bounded(0.0, 1e6))
      ->capture_default_str();
  rnd->add_option("--superres-iterations", sro.iterations, "super-resolved albedo: conjugate-gradient iterations")
      ->check(Bounded(0, 10000))
      ->capture_default_str();
  rnd->add_option("--threads", re->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  rnd->add_option("--json", re->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  rnd->callback([re] {
    re->options.scene = re->scene;
    re->options.figure_dir = re->no_figure ? std::string() : re->figure_dir;
    EmitKeepingItems("bench render", re->options.cache, re->json, [re] { return bench::BenchRender(re->options); });
  });

  struct MeshArgs {
    bench::BenchMeshOptions options;
    std::string scene, json, sweep_dir = "docs", iso_method = "flying_edges";
    bool no_sweep = false;
  };
  auto me = std::make_shared<MeshArgs>();
  auto* msh =
      bench->add_subcommand("mesh", "Surface meshes against the true surface: from the true occupancy and from the estimated models; a sweep");
  msh->add_option("--scene", me->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  msh->add_option("--subjects", me->options.subjects, "subjects, comma-separated, or 'all'")->delimiter(',')->capture_default_str();
  msh->add_option("--cache", me->options.cache, "where synthesised captures are kept between runs")->capture_default_str();
  msh->add_option("--model-dir", me->options.model_dir, "estimated models, <dir>/<scene>/<subject> (skipped when missing)")->capture_default_str();
  msh->add_option("--voxel", me->options.voxel_m, "the true occupancy's voxel (metres)")->check(Bounded(0.001, 0.1))->capture_default_str();
  msh->add_option("--target-edge", me->options.surface.target_edge_m, "remeshing edge length (metres)")
      ->check(Bounded(0.0005, 1))
      ->capture_default_str();
  msh->add_option("--remesh-iterations", me->options.surface.remesh_iterations, "isotropic remeshing iterations")
      ->check(Bounded(0, 100))
      ->capture_default_str();
  msh->add_option("--relaxation-iterations", me->options.surface.relaxation_iterations, "tangential relaxation iterations")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  msh->add_option("--angle-area-smoothing", me->options.surface.angle_area_smoothing_iterations, "CGAL angle and area smoothing iterations (Ceres)")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  msh->add_option("--pre-collapse", me->options.surface.pre_collapse, "collapse edges shorter than this x target edge before remeshing (0: off)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  msh->add_option("--blur", me->options.surface.blur_voxels, "occupancy blur before the iso-surface (voxels)")
      ->check(Bounded(0, 10))
      ->capture_default_str();
  msh->add_option("--iso-method", me->iso_method, "iso-surface: flying_edges, marching_cubes or tetrahedra")->capture_default_str();
  msh->add_option("--sweep-dir", me->sweep_dir, "where the sweep's CSV (and chart under images/) go")->capture_default_str();
  msh->add_flag("--no-sweep", me->no_sweep, "skip the sweep");
  msh->add_option("--json", me->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  msh->callback([me] {
    me->options.scene = me->scene;
    me->options.surface.iso_method = mesh::ParseIsoMethod(me->iso_method);
    me->options.sweep_dir = me->no_sweep ? std::string() : me->sweep_dir;
    EmitKeepingItems("bench mesh", me->options.cache, me->json, [me] { return bench::BenchMesh(me->options); });
  });

  struct AlignArgs {
    bench::BenchAlignOptions options;
    std::string scene, json, cache = "runs/cache", table = "docs/alignment_table.md";
  };
  auto al = std::make_shared<AlignArgs>();
  auto* align = bench->add_subcommand("align", "The alignment strategies on the same turntable pairs, against truth");
  align->add_option("--scene", al->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  align->add_option("--subject", al->options.subject, "subject (default: the scene's first)");
  align->add_option("--strategies", al->options.strategies, "strategies, comma-separated (default: all)")->delimiter(',');
  align->add_option("--pairs", al->options.pairs, "turntable pairs from frame 0")->check(Bounded(1, 10000))->capture_default_str();
  align->add_option("--cache", al->cache, "where synthesised captures are kept between runs")->capture_default_str();
  align->add_option("--table", al->table, "markdown table to write (a per-pair CSV goes beside it); '' for none")->capture_default_str();
  align->add_option("--threads", al->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  align->add_option("--json", al->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  align->callback([al] {
    al->options.scene = al->scene;
    al->options.cache = al->cache;
    al->options.table = al->table;
    const BenchReport r = bench::BenchAlign(al->options);
    Print(r);
    if (!al->json.empty()) {
      WriteJson(r, al->json);
      Wrote(al->json);
    }
  });

  struct AllArgs {
    bench::BenchAllOptions options;
    std::string out_dir = "docs/bench_all", benchmarks_md = "docs/benchmarks.md", cache = "runs/cache", model_dir = "runs/bench_model", baseline;
  };
  auto ba = std::make_shared<AllArgs>();
  auto* all = bench->add_subcommand("all",
                                    "Every stage's bench and sweep: a CSV per stage, VTK charts of accuracy against time, the alignment "
                                    "strategies side by side, and a summary table in docs/benchmarks.md");
  all->add_flag("--quick", ba->options.quick, "small scenes and sweeps (for tests)");
  all->add_option("--stages", ba->options.stages, "stages, comma-separated (default: motion,synth,hull,align,model,track,mesh,render)")
      ->delimiter(',');
  all->add_option("--out-dir", ba->out_dir, "sweeps (CSV), charts (images/), per-stage JSON")->capture_default_str();
  all->add_option("--benchmarks-md", ba->benchmarks_md, "the Markdown file whose bench-all block receives the summary")->capture_default_str();
  all->add_option("--cache", ba->cache, "where synthesised captures are kept between runs")->capture_default_str();
  all->add_option("--model-dir", ba->model_dir, "estimated models, <dir>/<scene>/<subject> (built when missing)")->capture_default_str();
  all->add_option("--threads", ba->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  all->add_option("--baseline", ba->baseline,
                  "an earlier run's bench_all_summary.csv: both runs' figures side by side at the top of --benchmarks-md");
  all->add_option("--baseline-label", ba->options.baseline_label, "the earlier run's column")->capture_default_str();
  all->add_option("--label", ba->options.label, "this run's column")->capture_default_str();
  all->callback([ba] {
    ba->options.out_dir = ba->out_dir;
    ba->options.benchmarks_md = ba->benchmarks_md;
    ba->options.cache = ba->cache;
    ba->options.model_dir = ba->model_dir;
    ba->options.baseline = ba->baseline;
    const bench::BenchAllResult r = bench::BenchAll(ba->options);
    std::printf("%s%s", r.summary_md.c_str(), r.comparison_md.c_str());
    for (const auto& w : r.written) Wrote(w.string());
  });

  // Two finished runs side by side, without running anything.
  struct CompareArgs {
    std::string before, after, before_label = "before", after_label = "after", benchmarks_md;
  };
  auto cmp = std::make_shared<CompareArgs>();
  auto* compare = bench->add_subcommand("compare", "Two mmt bench all runs' headline figures side by side (their bench_all_summary.csv files)");
  compare->add_option("--before", cmp->before, "the earlier run's bench_all_summary.csv")->required();
  compare->add_option("--after", cmp->after, "the later run's bench_all_summary.csv")->required();
  compare->add_option("--before-label", cmp->before_label, "the earlier run's column")->capture_default_str();
  compare->add_option("--after-label", cmp->after_label, "the later run's column")->capture_default_str();
  compare->add_option("--benchmarks-md", cmp->benchmarks_md, "also write the table into this Markdown file's comparison block (at its top)");
  compare->callback([cmp] {
    const std::string table = bench::CompareBenchAll(cmp->before, cmp->before_label, cmp->after, cmp->after_label);
    std::printf("%s", table.c_str());
    if (!cmp->benchmarks_md.empty()) {
      const std::string old = std::filesystem::exists(cmp->benchmarks_md) ? ReadTextFile(cmp->benchmarks_md) : std::string();
      WriteFileAtomic(cmp->benchmarks_md, bench::ReplaceComparisonBlock(old, table));
      Wrote(cmp->benchmarks_md);
    }
  });

  struct ScaleArgs {
    std::string items, csv, chart;
    std::vector<int> ranks = {1, 2, 4, 8, 16, 32, 64};
    double overhead_ms = 2.0;
    double gather_ms = -1;
    bool whole_builds = false;
  };
  auto sc = std::make_shared<ScaleArgs>();
  auto* scale = bench->add_subcommand(
      "scale", "Simulated makespans on more ranks from a run's measured work items (bench all, or a spread bench's --json; docs/scale.md)");
  scale
      ->add_option("--items", sc->items,
                   "an mmt bench all run's out folder (its bench_<stage>.json), or the --json of a bench that spreads its items")
      ->required();
  scale->add_flag("--whole-builds", sc->whole_builds, "with a report: each model build one item again (its turntable and exercises)");
  scale->add_option("--ranks", sc->ranks, "rank counts to simulate, comma-separated")
      ->delimiter(',')
      ->check(Bounded(1, 100000))
      ->capture_default_str();
  scale
      ->add_option("--overhead-ms", sc->overhead_ms,
                   "each item's cost beyond its own time with more than one rank (the queue's round trip, its result sent)")
      ->check(Bounded(0, 1e9))
      ->capture_default_str();
  scale->add_option("--gather-ms", sc->gather_ms, "rank 0's gathering at the end (default: as the run measured it, bench_all_timing.json)")
      ->check(Bounded(0, 1e12));
  scale->add_option("--csv", sc->csv, "write the table as CSV (ranks,makespan_s,speedup,efficiency,bound)");
  scale->add_option("--chart", sc->chart, "write the speed-up chart (PNG; needs an X display: xvfb-run -a)");
  scale->callback([sc] {
    const bool report = std::filesystem::is_regular_file(sc->items);
    const std::vector<bench::ScaleItem> items = report ? bench::ReportItems(sc->items, sc->whole_builds) : bench::BenchAllItems(sc->items);
    const double gather = sc->gather_ms >= 0 ? sc->gather_ms : report ? bench::ReportGatherMs(sc->items) : bench::BenchAllGatherMs(sc->items);
    const bench::ScaleResult r = bench::SimulateScale(items, sc->ranks, sc->overhead_ms, gather);
    std::printf("%s", bench::ScaleMarkdown(r).c_str());
    if (!sc->csv.empty()) {
      WriteFileAtomic(sc->csv, bench::ScaleCsv(r));
      Wrote(sc->csv);
    }
    if (!sc->chart.empty()) {
      std::vector<std::string> wrote;
      bench::WriteScaleChart(r, sc->chart, &wrote);
      for (const auto& w : wrote) Wrote(w);
    }
  });
}

}  // namespace mmt::cli
