// mmt demo: the main job on the built-in synthetic default.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/core/report.h"
#include "mmt/pipeline/demo.h"

namespace mmt::cli {

void AddDemoCommand(CLI::App& app) {
  struct Args {
    pipeline::DemoOptions options;
    std::string out = "runs/demo";
    std::string json, scene;
    bool no_render = false;
  };
  auto a = std::make_shared<Args>();
  auto* demo = app.add_subcommand("demo", "Run the main job on the built-in synthetic default and write a report");
  demo->add_option("--out", a->out, "run folder")->capture_default_str();
  demo->add_flag("--quick", a->options.quick, "small preset (for tests)");
  demo->add_flag("--no-render", a->no_render, "skip the VTK snapshot (no X display needed)");
  demo->add_option("--scene", a->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml, quick.yaml with --quick)");
  demo->add_option("--threads", a->options.threads, "worker threads (0: all)");
  demo->add_option("--json", a->json, "also write the demo's {stage, scene, config, metrics, timings_ms} here");
  demo->callback([a] {
    a->options.out_dir = a->out;
    a->options.render = !a->no_render;
    a->options.scene = a->scene;
    const pipeline::DemoResult r = pipeline::RunDemo(a->options);
    std::printf("demo: %d views of %d frames, synthetic world at %.1f frames/s, %.1f s in all\n",
                static_cast<int>(r.report.Metric("views")), static_cast<int>(r.report.Metric("frames")),
                r.report.Metric("synth_frames_per_s"), r.report.timings_ms.back().second / 1000.0);
    Wrote(r.report_md.string());
    if (!a->json.empty()) {
      WriteJson(r.report, a->json);
      Wrote(a->json);
    }
  });
}

}  // namespace mmt::cli
