// The image-based renderer's frame (docs/rendering.md, "Speed"): paper.yaml's subject1 from
// its 240 turntable source images (30 frames x 8 cameras), rendered into rig camera 0 in a pose of
// the kungfu motion, the way bench render does. Run the Release build from the checkout's root
// (the capture is synthesised into runs/cache on the first run):
//   build/release/tests/bench/bench_ibr --benchmark_repetitions=5 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/ibr/render.h"
#include "mmt/pipeline/render_job.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"

namespace {

using namespace mmt;

struct IbrFixture {
  IbrFixture() {
    const synth::Scene scene = synth::LoadScene(synth::DefaultScenePath("paper"));
    const std::string subject = scene.subjects.front().name;
    const std::string turntable = pipeline::TurntableSequences(scene).front();
    const auto cap = pipeline::SyntheticCapture(scene, subject, {turntable}, "runs/cache", 0, true);
    const auto truth = capture::TruthDir(cap);
    model = body::ReadBodyModel(truth / "model.yaml");
    mesh = raster::ReadSkinnedMesh(truth / "subject.ply");
    sources = pipeline::LoadSources(cap, turntable, model, true, {}, {}, 30);
    synth::SubjectWorld world(scene, scene.subjects.front(), 0);
    for (const auto& seq : scene.sequences)
      if (seq.name == "kungfu") target = pipeline::PartsFromPose(model, world.Motion(seq)->At(world.FrameTime(seq.frames / 2)));
  }
  body::BodyModel model;
  raster::SkinnedMesh mesh;
  ibr::SourceSet sources;
  ibr::PartTransforms target;
};

IbrFixture& Fixture() {
  static IbrFixture f;
  return f;
}

// n = 5; range(0): avoid_source_edges, range(1): antialias_edges.
void BM_IbrRender640x480(benchmark::State& state) {
  IbrFixture& f = Fixture();
  ibr::RenderOptions o;
  o.shadows = false;
  o.avoid_source_edges = state.range(0) != 0;
  o.antialias_edges = state.range(1) != 0;
  const ibr::Renderer r(f.mesh, f.sources, o);
  int body = 0;
  ibr::StepTimes sum;
  for (auto _ : state) {
    ibr::StepTimes t;
    body = r.Render(f.sources.rig.cameras[0], f.target, &t).body_pixels;
    sum.ms_step1 += t.ms_step1, sum.ms_step2 += t.ms_step2, sum.ms_step3 += t.ms_step3, sum.ms_step4 += t.ms_step4;
    sum.ms_holes += t.ms_holes, sum.ms_shadow += t.ms_shadow;
  }
  state.counters["body_pixels"] = body;
  // Each step's mean milliseconds a frame (steps 2-4 apportioned, as Render measures them).
  const double frames = static_cast<double>(state.iterations());
  state.counters["ms_step1"] = sum.ms_step1 / frames;
  state.counters["ms_step2"] = sum.ms_step2 / frames;
  state.counters["ms_step3"] = sum.ms_step3 / frames;
  state.counters["ms_step4"] = sum.ms_step4 / frames;
  state.counters["ms_finish"] = (sum.ms_holes + sum.ms_shadow) / frames;
}
BENCHMARK(BM_IbrRender640x480)->Args({0, 0})->Args({0, 1})->Args({1, 1})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
