// mmt demo: the main job on the built-in synthetic default.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "mmt/core/report.h"
#include "mmt/dist/cluster.h"
#include "mmt/dist/work_queue.h"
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
  auto* demo = app.add_subcommand(
      "demo", "The main job on the built-in synthetic default: capture, models, meshes, tracking and motion transfer, with a report");
  demo->add_option("--out", a->out, "run folder")->capture_default_str();
  demo->add_flag("--quick", a->options.quick, "small preset (for tests)");
  demo->add_flag("--no-render", a->no_render, "skip the VTK snapshot (no X display needed)");
  demo->add_option("--scene", a->scene, "scene file (default: datasets_synthetic/scenes/demo.yaml, demo_quick.yaml with --quick)");
  demo->add_option("--threads", a->options.threads, "worker threads (0: all)")->check(Bounded(0, 256));
  demo->add_option("--json", a->json, "also write the demo's {stage, scene, config, metrics, timings_ms} here");
  demo->callback([a] {
    a->options.out_dir = a->out;
    a->options.render = !a->no_render;
    a->options.scene = a->scene;
    // Its finished work items kept until the report is written (docs/scale.md): a stopped demo
    // run again resumes from them (its captures and transfers' frames resume by themselves).
    dist::KeepFinishedItems keep(std::filesystem::path(a->out) / ".kept_items", "demo", CommandSettings());
    const pipeline::DemoResult r = pipeline::RunDemo(a->options);
    if (dist::Current().rank != 0) return;  // rank 0 wrote the report
    const BenchReport& m = r.report;
    std::printf("demo: MPJPE %.1f mm, PSNR %.2f dB, foot skate %.1f mm/s as captured and %.1f mm/s retargeted; %.2f min in all\n",
                m.Metric("mpjpe_mm"), m.Metric("psnr_db"), m.Metric("foot_skate_mm_s"), m.Metric("foot_skate_mm_s_retargeted"),
                m.Metric("minutes_total"));
    Wrote(r.report_md.string());
    if (!a->json.empty()) {
      WriteJson(r.report, a->json);
      Wrote(a->json);
    }
    keep.Done();
  });
}

}  // namespace mmt::cli
