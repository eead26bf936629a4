// mmt bench <stage>: measured figures, written with --json as {stage, scene, config, metrics, timings_ms}.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/core/report.h"
#include "mmt/pipeline/bench_motion.h"
#include "mmt/pipeline/bench_synth.h"

namespace mmt::cli {
namespace {

void Print(const BenchReport& r) {
  std::printf("%s on %s\n", r.stage.c_str(), r.scene.c_str());
  for (const auto& [k, v] : r.metrics) std::printf("  %-28s %.6g\n", k.c_str(), v);
  for (const auto& [k, v] : r.timings_ms) std::printf("  %-28s %.3f ms\n", (k + " (time)").c_str(), v);
}

}  // namespace

void AddBenchCommands(CLI::App& app) {
  auto* bench = app.add_subcommand("bench", "Benchmarks of the pipeline's stages (figures for docs/benchmarks.md)");
  bench->require_subcommand(1);

  struct MotionArgs {
    pipeline::BenchMotionOptions options;
    std::string file, asf, json, scene;
  };
  auto m = std::make_shared<MotionArgs>();
  auto* motion = bench->add_subcommand("motion", "Reading, retargeting and forward kinematics of a motion file");
  motion->add_option("--file", m->file, "BVH or AMC file (default: the built-in exercise motion)");
  motion->add_option("--asf", m->asf, "ASF skeleton for an AMC file");
  motion->add_option("--repeats", m->options.repeats, "repetitions; timings are medians")->capture_default_str();
  motion->add_option("--json", m->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  motion->add_option("--scene", m->scene, "scene whose first subject's model receives the motion (default: paper.yaml)");
  motion->callback([m] {
    m->options.file = m->file;
    m->options.asf = m->asf;
    m->options.scene = m->scene;
    const BenchReport r = pipeline::BenchMotion(m->options);
    Print(r);
    if (!m->json.empty()) {
      WriteJson(r, m->json);
      Wrote(m->json);
    }
  });

  struct SynthArgs {
    pipeline::BenchSynthOptions options;
    std::string scene, json;
  };
  auto s = std::make_shared<SynthArgs>();
  auto* synth = bench->add_subcommand("synth", "Synthetic world: frames per second, cost of unnamed effects");
  synth->add_option("--scene", s->scene, "scene file (default: datasets_synthetic/scenes/paper.yaml)");
  synth->add_option("--frames", s->options.frames, "frames of the first sequence")->capture_default_str();
  synth->add_option("--repeats", s->options.repeats, "repetitions; timings are medians")->capture_default_str();
  synth->add_option("--threads", s->options.threads, "worker threads (0: all)")->capture_default_str();
  synth->add_option("--json", s->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  synth->callback([s] {
    s->options.scene = s->scene;
    const BenchReport r = pipeline::BenchSynth(s->options);
    Print(r);
    if (!s->json.empty()) {
      WriteJson(r, s->json);
      Wrote(s->json);
    }
  });
}

}  // namespace mmt::cli
