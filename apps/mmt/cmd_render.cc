// mmt render: a subject performing a motion by image-based rendering (the paper's section 5), or
// with --capture a novel view of one frame of a capture (its visual hull, meshed and rendered).

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/core/units.h"
#include "mmt/dist/cluster.h"
#include "mmt/ibr/settings.h"
#include "mmt/pipeline/novel_view.h"
#include "mmt/pipeline/render_job.h"

namespace mmt::cli {
namespace {

struct RenderArgs {
  pipeline::RenderJobOptions options;
  pipeline::NovelRenderOptions novel;
  std::string source, weighting = "paper", voxel;
  bool no_fill = false, no_shadows = false, no_video = false, hard_silhouette = false, edge_sources = false, list = false;
};

// mmt render --capture: the shared options into the novel view's, then pipeline::RunNovelRender.
void RunNovel(RenderArgs& a, bool camera_given) {
  pipeline::NovelRenderOptions& o = a.novel;
  if (!a.options.model_dir.empty() || a.options.truth)
    throw Error("render: --capture renders the capture's own frame; --model and --truth are for a motion");
  o.camera = camera_given ? a.options.camera : "";
  o.out = a.options.out;
  o.view.render = a.options.render;
  o.view.render.weighting = ibr::ParseWeighting(a.weighting);
  o.view.render.fill_holes = !a.no_fill;
  o.view.render.antialias_edges = !a.hard_silhouette;
  o.view.render.avoid_source_edges = !a.edge_sources;
  if (!a.voxel.empty()) o.view.voxel_m = ParseLength(a.voxel);
  const pipeline::NovelRenderResult r = pipeline::RunNovelRender(o);
  for (const auto& n : r.view.notes) std::printf("note: %s\n", n.c_str());
  std::printf(
      "render: %s from %d cameras: hull %lld voxels of %.2f mm, mesh %zu faces; holes %.4f of %d body pixels; "
      "%.0f ms hull, %.0f ms mesh, %.0f ms render, %.0f ms textured\n",
      r.camera.c_str(), r.sources, static_cast<long long>(r.view.voxels), 1000 * r.view.voxel_m, r.view.mesh.faces.size(), r.view.HoleFraction(),
      r.view.blended.body_pixels, r.view.ms_hull, r.view.ms_mesh, r.view.ms_setup + r.view.ms_render, r.view.ms_textured);
  if (r.scored) {
    std::printf("  against its image inside its silhouette: paper %.2f dB (SSIM %.3f), textured %.2f dB (SSIM %.3f); the hull covers %.1f %%\n",
                r.score.psnr_db, r.score.ssim, r.score.psnr_mesh_db, r.score.ssim_mesh, 100 * r.score.coverage);
  } else if (!o.leave_out.empty()) {
    std::printf("  %s's silhouette is empty: nothing to compare\n", r.camera.c_str());
  }
  for (const auto& w : r.written) Wrote(w.string());
}

// mmt render --list: the registry of ibr/settings.h.
void PrintRenderSettings() {
  std::printf("settings (the render JSON's \"config\" keys; \"requested\" holds those away from their defaults):\n");
  for (const ibr::RenderSettingInfo& s : ibr::ListRenderSettings()) {
    std::printf("  %-20s %-12s %-24s %s\n", s.name.c_str(), s.values.c_str(), s.option.empty() ? "(no option)" : s.option.c_str(),
                s.description.c_str());
  }
  std::printf("\nweightings (--weighting):\n");
  for (const ibr::WeightingInfo& w : ibr::ListWeightings()) std::printf("  %-20s %s\n", w.name.c_str(), w.description.c_str());
  std::printf("\nmethods mmt bench render compares:\n");
  for (const ibr::RenderMethodInfo& m : ibr::ListRenderMethods()) std::printf("  %-20s %s\n", m.name.c_str(), m.description.c_str());
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  auto* c =
      app.add_subcommand("render",
                         "Render a subject performing a motion from its source images (item buffer, stretch compensation, "
                         "z-buffer visibility, viewing-angle weights) -> frames/, video.mp4, provenance/, holes/, render.json; or, with --capture, "
                         "one frame of a capture from a novel or left-out camera -> render.png, textured.png, compare.png, "
                         "mesh.ply, novel.json");
  c->add_option("--model", a->options.model_dir, "model folder with mesh.ply (mmt mesh) and model.yaml");
  c->add_flag("--truth", a->options.truth, "use the source capture's true mesh, model and source poses (synthetic captures)");
  auto* source = c->add_option("--source", a->source, "source images: CAPTURE/SEQ (a capture folder and one of its sequences)");
  c->add_option("--source-motion", a->options.source_motion, "BVH of the source sequence (default: the model's turntable motion)");
  c->add_option("--source-frames", a->options.source_frames, "source frames J, spread over the sequence (0: all)")
      ->check(Bounded(0, 100000))
      ->capture_default_str();
  auto* motion = c->add_option("--motion", a->options.motion, "target motion (BVH or ASF/AMC, retargeted onto the model)");
  auto* camera =
      c->add_option("--camera", a->options.camera, "virtual camera: rig:K, orbit, or a rig YAML file (its first camera)")->capture_default_str();
  c->add_option("--n", a->options.render.n, ibr::RenderSettingHelp("n"))->check(Bounded(1, 256))->capture_default_str();
  c->add_option("--weighting", a->weighting, ibr::WeightingHelp())->capture_default_str();
  c->add_option("--frames", a->options.max_frames, "render at most this many frames of the motion (0: all)")
      ->check(Bounded(0, 1000000))
      ->capture_default_str();
  c->add_flag("--supersample", a->options.render.supersample, ibr::RenderSettingHelp("supersample"));
  c->add_option("--psf-sigma-px", a->options.render.psf_sigma_px, ibr::RenderSettingHelp("psf_sigma_px"))
      ->check(Bounded(0, 4))
      ->capture_default_str();
  c->add_option("--depth-tolerance-m", a->options.render.depth_tolerance_m, ibr::RenderSettingHelp("depth_tolerance_m"))
      ->check(Bounded(1e-6, 1))
      ->capture_default_str();
  c->add_flag("--hard-silhouette", a->hard_silhouette,
              "turns off: " + ibr::RenderSettingHelp("antialias_edges") + " (the paper's: every pixel wholly body or background)");
  c->add_flag("--edge-sources", a->edge_sources,
              "turns off: " + ibr::RenderSettingHelp("avoid_source_edges") + " (the paper's: edge sources like any other)");
  c->add_flag("--no-fill", a->no_fill, "turns off: " + ibr::RenderSettingHelp("fill_holes"));
  c->add_flag("--no-shadows", a->no_shadows, "turns off: " + ibr::RenderSettingHelp("shadows"));
  c->add_flag("--list", a->list,
              "list the renderer's settings (name, values, option, line), the weightings and the methods mmt bench render compares");
  c->add_flag("--no-video", a->no_video, "PNG frames only");
  c->add_option("--truth-supersample", a->options.truth_supersample,
                "synthetic captures: the true images' area sensor, sub-pixels a pixel along each axis (0: the scene's own)")
      ->check(Bounded(0, 32))
      ->capture_default_str();
  auto* out = c->add_option("--out", a->options.out, "output folder");
  // A novel view of one frame of a capture (pipeline/novel_view.h).
  auto* capture = c->add_option("--capture", a->novel.capture,
                                "novel view of one frame of this capture folder (its visual hull, meshed, rendered "
                                "from the cameras that see each point); with --camera FILE or --leave-out CAMERA");
  capture->excludes(source)->excludes(motion);
  c->add_option("--sequence", a->novel.sequence, "with --capture: the sequence (default: the first)")->needs(capture);
  c->add_option("--frame", a->novel.frame, "with --capture: the frame")->check(Bounded(0, 10000000))->needs(capture)->capture_default_str();
  c->add_option("--leave-out", a->novel.leave_out, "with --capture: render this camera from the others and compare with its image")
      ->needs(capture)
      ->excludes(camera);
  c->add_option("--voxel", a->voxel, "with --capture: the hull's voxel, e.g. 2mm (default: the carving volume's longest side / 200)")
      ->check(BoundedLength(0.0001, 0.5))
      ->needs(capture);
  c->add_option("--min-views", a->novel.view.min_views, "with --capture: a voxel fewer cameras than this see is empty")
      ->check(Bounded(1, 1000))
      ->needs(capture)
      ->capture_default_str();
  c->add_option("--miss-fraction", a->novel.view.miss_fraction, "with --capture: a voxel may lie outside this share of the silhouettes and stay")
      ->check(Bounded(0, 0.99))
      ->needs(capture)
      ->capture_default_str();
  c->add_option("--target-edge", a->novel.view.target_edge_voxels, "with --capture: the mesh's edge length, in voxels")
      ->check(Bounded(0.25, 20))
      ->needs(capture)
      ->capture_default_str();
  c->add_option("--threads", a->novel.view.threads, "with --capture: worker threads (0: all)")
      ->check(Bounded(0, 256))
      ->needs(capture)
      ->capture_default_str();
  c->callback([a, capture, camera, out] {
    if (a->list) {
      PrintRenderSettings();
      return;
    }
    if (out->count() == 0) throw Error("render: --out DIR is needed");
    if (capture->count() > 0) {
      if (dist::Current().size > 1) throw Error("render --capture: a novel view is one frame; run it as one process, without mpirun");
      RunNovel(*a, camera->count() > 0);
      return;
    }
    if (a->source.empty() || a->options.motion.empty())
      throw Error("render: --source CAPTURE/SEQ and --motion FILE are needed (or --capture DIR for a novel view)");
    const capture::CaptureSequence src = capture::ParseCaptureSequence(a->source, "--source");
    a->options.capture = src.capture;
    a->options.sequence = src.sequence;
    if (!a->options.truth && a->options.model_dir.empty()) throw Error("render: --model MODELDIR or --truth is needed");
    a->options.render.weighting = ibr::ParseWeighting(a->weighting);
    a->options.render.fill_holes = !a->no_fill;
    a->options.render.shadows = !a->no_shadows;
    a->options.render.antialias_edges = !a->hard_silhouette;
    a->options.render.avoid_source_edges = !a->edge_sources;
    a->options.video = !a->no_video;
    const pipeline::RenderJobResult r = pipeline::RunRenderJob(a->options);
    if (dist::Current().rank != 0) return;  // rank 0 wrote the video and render.json
    std::printf(
        "render: %d frames, holes %.4f of the body pixels, %.1f ms a frame (median; step 1 %.1f, 2 %.1f, 3 %.1f, 4 %.1f), "
        "set-up %.0f ms\n",
        r.frames, r.hole_fraction, r.ms_per_frame, r.median.ms_step1, r.median.ms_step2, r.median.ms_step3, r.median.ms_step4, r.ms_setup);
    for (const auto& w : r.written) Wrote(w.string());
  });
}

}  // namespace mmt::cli
