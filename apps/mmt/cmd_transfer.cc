// mmt transfer: a subject performing another's captured motion, feet kept planted, side by side
// with the performer (the paper's figure 6).

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/dist/cluster.h"
#include "mmt/ibr/settings.h"
#include "mmt/pipeline/transfer.h"

namespace mmt::cli {

void AddTransferCommand(CLI::App& app) {
  struct Args {
    pipeline::TransferOptions options;
    std::string source, performance, weighting = "paper";
    std::vector<std::string> cameras;
    bool direct = false, no_charts = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("transfer",
                               "A subject performing another's motion: foot skate measured and removed by retargeting, "
                               "rendered from its source images beside the performer -> transfer_<camera>.mp4, figure6.png, transfer.json");
  c->add_option("--model", a->options.model_dir, "the target subject's model folder (model.yaml, mesh.ply of mmt mesh, turntable/)");
  c->add_flag("--truth", a->options.truth, "the source capture's true model, mesh and source poses instead of --model (synthetic captures)");
  c->add_option("--source", a->source, "the target subject's source images: CAPTURE/SEQ")->required();
  c->add_option("--motion", a->options.motion, "the performer's motion (BVH or ASF/AMC, e.g. of mmt track)")->required();
  c->add_option("--performer-model", a->options.performer_model, "the model folder the motion was tracked with (foot contacts on its bones)");
  c->add_option("--performance", a->performance, "the performer's images beside the rendering: CAPTURE/SEQ");
  c->add_option("--performance-camera", a->options.performance_camera, "which of its cameras")->capture_default_str();
  c->add_option("--camera", a->cameras, "virtual cameras (rig:K, orbit, a rig YAML), repeatable (default: rig:0 and orbit)");
  c->add_flag("--direct", a->direct, "render the motion as captured (feet sliding) instead of the retargeted one");
  c->add_option("--n", a->options.render.n, ibr::RenderSettingHelp("n"))->check(Bounded(1, 256))->capture_default_str();
  c->add_option("--weighting", a->weighting, ibr::WeightingHelp())->capture_default_str();
  c->add_option("--source-frames", a->options.source_frames, "source frames J, spread over the sequence")
      ->check(Bounded(0, 100000))
      ->capture_default_str();
  c->add_option("--frames", a->options.max_frames, "at most this many frames of the motion (0: all)")
      ->check(Bounded(0, 1000000))
      ->capture_default_str();
  c->add_flag("--no-charts", a->no_charts, "skip skate.png (no X display needed)");
  c->add_option("--out", a->options.out, "output folder")->required();
  c->callback([a] {
    const capture::CaptureSequence source = capture::ParseCaptureSequence(a->source, "--source");
    a->options.capture = source.capture;
    a->options.sequence = source.sequence;
    if (!a->performance.empty()) {
      const capture::CaptureSequence perf = capture::ParseCaptureSequence(a->performance, "--performance");
      a->options.performance = perf.capture;
      a->options.performance_sequence = perf.sequence;
    }
    if (!a->cameras.empty()) a->options.cameras = a->cameras;
    a->options.retarget = !a->direct;
    a->options.charts = !a->no_charts;
    a->options.render.weighting = ibr::ParseWeighting(a->weighting);
    const pipeline::TransferResult r = pipeline::RunTransfer(a->options);
    if (dist::Current().rank != 0) return;  // rank 0 wrote the videos, figure 6 and transfer.json
    std::printf("transfer: foot skate %.1f mm/s as captured, %.1f mm/s retargeted", r.report.Metric("foot_skate_mm_s"),
                r.report.Metric("foot_skate_mm_s_retargeted"));
    if (!std::isnan(r.report.Metric("psnr_db"))) std::printf("; PSNR %.2f dB against the exact images", r.report.Metric("psnr_db"));
    std::printf("\n");
    for (const auto& w : r.written) Wrote(w.string());
  });
}

}  // namespace mmt::cli
