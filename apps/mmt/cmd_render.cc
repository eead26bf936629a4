// mmt render: a subject performing a motion by image-based rendering (the paper's section 5).

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/pipeline/render_job.h"

namespace mmt::cli {

void AddRenderCommand(CLI::App& app) {
  struct Args {
    pipeline::RenderJobOptions options;
    std::string source, weighting = "paper";
    bool no_fill = false, no_shadows = false, no_video = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("render", "Render a subject performing a motion from its source images (item buffer, stretch compensation, "
                                         "z-buffer visibility, viewing-angle weights) -> frames/, video.mp4, provenance/, holes/, render.json");
  c->add_option("--model", a->options.model_dir, "model folder with mesh.ply (mmt mesh) and model.yaml");
  c->add_flag("--truth", a->options.truth, "use the source capture's true mesh, model and source poses (synthetic captures)");
  c->add_option("--source", a->source, "source images: CAPTURE/SEQ (a capture folder and one of its sequences)")->required();
  c->add_option("--source-motion", a->options.source_motion, "BVH of the source sequence (default: the model's turntable motion)");
  c->add_option("--source-frames", a->options.source_frames, "source frames J, spread over the sequence (0: all)")->check(Bounded(0, 100000))->capture_default_str();
  c->add_option("--motion", a->options.motion, "target motion (BVH or ASF/AMC, retargeted onto the model)")->required();
  c->add_option("--camera", a->options.camera, "virtual camera: rig:K, orbit, or a rig YAML file (its first camera)")->capture_default_str();
  c->add_option("--n", a->options.render.n, "source pixels averaged per target pixel")->check(Bounded(1, 256))->capture_default_str();
  c->add_option("--weighting", a->weighting, "paper (1 / (1 - cos theta), n largest) or ulr (unstructured lumigraph)")->capture_default_str();
  c->add_option("--frames", a->options.max_frames, "render at most this many frames of the motion (0: all)")->check(Bounded(0, 1000000))->capture_default_str();
  c->add_flag("--supersample", a->options.render.supersample, "four samples a pixel, averaged, each from its pixel centre's sources (about twice the frame's time)");
  c->add_flag("--no-fill", a->no_fill, "leave holes unfilled");
  c->add_flag("--no-shadows", a->no_shadows, "no planar shadow on the floor");
  c->add_flag("--no-video", a->no_video, "PNG frames only");
  c->add_option("--out", a->options.out, "output folder")->required();
  c->callback([a] {
    const capture::CaptureSequence src = capture::ParseCaptureSequence(a->source, "--source");
    a->options.capture = src.capture;
    a->options.sequence = src.sequence;
    if (!a->options.truth && a->options.model_dir.empty()) throw Error("render: --model MODELDIR or --truth is needed");
    a->options.render.weighting = ibr::ParseWeighting(a->weighting);
    a->options.render.fill_holes = !a->no_fill;
    a->options.render.shadows = !a->no_shadows;
    a->options.video = !a->no_video;
    const pipeline::RenderJobResult r = pipeline::RunRenderJob(a->options);
    std::printf("render: %d frames, holes %.4f of the body pixels, %.1f ms a frame (median; step 1 %.1f, 2 %.1f, 3 %.1f, 4 %.1f), "
                "set-up %.0f ms\n",
                r.frames, r.hole_fraction, r.ms_per_frame, r.median.ms_step1, r.median.ms_step2, r.median.ms_step3, r.median.ms_step4, r.ms_setup);
    for (const auto& w : r.written) Wrote(w.string());
  });
}

}  // namespace mmt::cli
