// Kernels every later stage runs millions of times. Run the Release build:
//   build/release/tests/bench/bench_kernels --benchmark_repetitions=5 --benchmark_report_aggregates_only
// and record medians in docs/benchmarks.md.

#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <random>

#include "mmt/body/exercise.h"
#include "mmt/capture/rig.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/retarget.h"
#include "mmt/synth/studio.h"

namespace {

using namespace mmt;

body::Pose SomePose(const body::BodyModel& m) {
  body::Pose p = body::RestPose(m);
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  for (int d = 3; d < body::kNumDof; ++d) p[d] = u(rng);
  return p;
}

void BM_ForwardKinematicsDouble(benchmark::State& state) {
  const body::BodyModel m = body::DefaultBodyModel();
  const body::Pose p = SomePose(m);
  std::array<Rigid3d, body::kNumParts> parts;
  for (auto _ : state) {
    body::WorldFromParts<double>(m, p.data(), &parts);
    benchmark::DoNotOptimize(parts);
  }
}
BENCHMARK(BM_ForwardKinematicsDouble);

void BM_ForwardKinematicsJet22(benchmark::State& state) {
  const body::BodyModel m = body::DefaultBodyModel();
  const body::Pose p = SomePose(m);
  using Jet = ceres::Jet<double, body::kNumDof>;
  std::array<Jet, body::kNumDof> x;
  for (int d = 0; d < body::kNumDof; ++d) x[d] = Jet(p[d], d);
  std::array<Rigid3<Jet>, body::kNumParts> parts;
  for (auto _ : state) {
    body::WorldFromParts<Jet>(m, x.data(), &parts);
    benchmark::DoNotOptimize(parts);
  }
}
BENCHMARK(BM_ForwardKinematicsJet22);

void BM_ProjectDistorted(benchmark::State& state) {
  capture::Camera cam = capture::GenerateRig()[0];
  cam.distortion = {-0.2, 0.05, 0.001, -0.001, 0.01, 0, 0, 0};
  const Eigen::Vector3d x(0.1, 0.2, 1.0);
  Eigen::Vector2d px;
  for (auto _ : state) {
    benchmark::DoNotOptimize(cam.Project(x, &px));
    benchmark::DoNotOptimize(px);
  }
}
BENCHMARK(BM_ProjectDistorted);

void BM_UndistortedRay(benchmark::State& state) {
  capture::Camera cam = capture::GenerateRig()[0];
  cam.distortion = {-0.2, 0.05, 0.001, -0.001, 0.01, 0, 0, 0};
  for (auto _ : state) benchmark::DoNotOptimize(cam.RayThrough(Eigen::Vector2d(100.5, 50.25)));
}
BENCHMARK(BM_UndistortedRay);

void BM_BvhParse480Frames(benchmark::State& state) {
  const body::BodyModel m = body::DefaultBodyModel();
  std::vector<body::Pose> poses;
  for (int j = 0; j < body::kNumJoints; ++j) {
    for (const auto& p : body::ExerciseMotion(m, j, 60)) poses.push_back(p);
  }
  const std::string text = motion::FormatBvh(motion::ModelMotionToClip(m, poses, 1.0 / 30));
  for (auto _ : state) benchmark::DoNotOptimize(motion::ParseBvh(text, "bench.bvh"));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(text.size()));
}
BENCHMARK(BM_BvhParse480Frames);

// One subject of the paper scene, one 640x480 view.
struct ViewFixture {
  ViewFixture() : subject(synth::MakeSubject(synth::BuiltinSubject("subject1"))), renderer(capture::GenerateRig()[0], synth::Studio{}) {
    synth::PoseSurface(subject, body::RestPose(subject.model), &vertices);
  }
  synth::Subject subject;
  synth::ViewRenderer renderer;
  std::vector<Eigen::Vector3f> vertices;
};

ViewFixture& Fixture() {
  static ViewFixture f;
  return f;
}

void BM_RasterizeSubject640x480(benchmark::State& state) {
  ViewFixture& f = Fixture();
  raster::Rasterizer r;
  r.Reset(640, 480);
  const capture::Camera cam = capture::GenerateRig()[0];
  for (auto _ : state) {
    r.Clear();
    benchmark::DoNotOptimize(r.Draw(cam, f.vertices, f.subject.rest.faces));
  }
  state.counters["faces"] = f.subject.rest.num_faces();
}
BENCHMARK(BM_RasterizeSubject640x480)->Unit(benchmark::kMillisecond);

void BM_RenderView640x480(benchmark::State& state) {
  ViewFixture& f = Fixture();
  synth::ViewImages img;
  for (auto _ : state) f.renderer.Render(f.subject, f.vertices, nullptr, nullptr, nullptr, &img);
}
BENCHMARK(BM_RenderView640x480)->Unit(benchmark::kMillisecond);

// The same view through the area sensor (point spread 0.5 px) at supersample state.range(0).
void BM_RenderViewArea640x480(benchmark::State& state) {
  ViewFixture& f = Fixture();
  synth::Sensor sensor;
  sensor.model = synth::Sensor::Model::kArea;
  sensor.supersample = static_cast<int>(state.range(0));
  synth::ViewRenderer renderer(capture::GenerateRig()[0], synth::Studio{}, sensor);
  synth::ViewImages img;
  for (auto _ : state) renderer.Render(f.subject, f.vertices, nullptr, nullptr, nullptr, &img);
  state.counters["samples_per_pixel"] = 4.0 * sensor.supersample * sensor.supersample;
}
BENCHMARK(BM_RenderViewArea640x480)->Arg(1)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_SkinSubject(benchmark::State& state) {
  ViewFixture& f = Fixture();
  body::Pose p = body::RestPose(f.subject.model);
  p[body::JointTable(body::kElbowL).pose_offset] = 1.0;
  std::vector<Eigen::Vector3f> v;
  for (auto _ : state) synth::PoseSurface(f.subject, p, &v);
}
BENCHMARK(BM_SkinSubject)->Unit(benchmark::kMicrosecond);

}  // namespace
