// Kernels every later stage runs millions of times. Run the Release build:
//   build/release/tests/bench/bench_kernels --benchmark_repetitions=5 --benchmark_report_aggregates_only
// and record medians in docs/benchmarks.md.

#include <benchmark/benchmark.h>
#include <ceres/jet.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string_view>

#include "mmt/body/exercise.h"
#include "mmt/capture/png.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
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

// Writing one view's files as `mmt synth` does (capture/png.h: zlib's fastest level, run-length
// strategy, one row filter per kind), state.range(0): 0 colour, 1 mask, 2 depth (16-bit mm), 3
// labels; and the same through OpenCV's encoder at the same level, which lets libpng try all five
// filters on every row (what synthesis used before issue 27), side by side in one run.
struct WrittenView {
  WrittenView() {
    ViewFixture& f = Fixture();
    synth::Studio studio;
    studio.walls = true;
    studio.textured = true;
    synth::ViewRenderer renderer(capture::GenerateRig()[0], studio);
    renderer.Render(f.subject, f.vertices, nullptr, nullptr, nullptr, &images);
    depth_mm.resize(images.depth.size());
    for (size_t i = 0; i < depth_mm.size(); ++i) depth_mm[i] = images.depth[i] > 0 ? static_cast<uint16_t>(images.depth[i] * 1000.0f) : 0;
  }
  cv::Mat Mat(int kind) const {
    const int w = images.width, h = images.height;
    auto* rgb = const_cast<uint8_t*>(images.color.data());
    switch (kind) {
      case 0: {
        cv::Mat bgr;
        cv::cvtColor(cv::Mat(h, w, CV_8UC3, rgb), bgr, cv::COLOR_RGB2BGR);
        return bgr;
      }
      case 1:
        return cv::Mat(h, w, CV_8UC1, const_cast<uint8_t*>(images.mask.data()));
      case 2:
        return cv::Mat(h, w, CV_16UC1, const_cast<uint16_t*>(depth_mm.data()));
      default:
        return cv::Mat(h, w, CV_8UC1, const_cast<uint8_t*>(images.label.data()));
    }
  }
  synth::ViewImages images;
  std::vector<uint16_t> depth_mm;
  std::filesystem::path path = std::filesystem::temp_directory_path() / "mmt-bench-png.png";
};

WrittenView& View() {
  static WrittenView v;
  return v;
}

void BM_WritePng640x480(benchmark::State& state) {
  WrittenView& v = View();
  const int kind = static_cast<int>(state.range(0)), w = v.images.width, h = v.images.height;
  for (auto _ : state) {
    if (kind == 0) capture::WritePng(v.path, w, h, 3, v.images.color.data());
    if (kind == 1) capture::WritePng(v.path, w, h, 1, v.images.mask.data());
    if (kind == 2) capture::WritePng16(v.path, w, h, v.depth_mm.data());
    if (kind == 3) capture::WritePng(v.path, w, h, 1, v.images.label.data());
  }
  state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(v.path));
}
BENCHMARK(BM_WritePng640x480)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

void BM_WritePngOpenCvAllFilters640x480(benchmark::State& state) {
  WrittenView& v = View();
  const int kind = static_cast<int>(state.range(0));
  const cv::Mat m = v.Mat(kind);
  // Colour had zlib's default strategy then, the rest its run-length one.
  const int strategy = kind == 0 ? cv::IMWRITE_PNG_STRATEGY_DEFAULT : cv::IMWRITE_PNG_STRATEGY_RLE;
  std::vector<uchar> bytes;
  for (auto _ : state) {
    cv::imencode(".png", m, bytes, {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, strategy});
    WriteFileAtomic(v.path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  }
  state.counters["bytes"] = static_cast<double>(bytes.size());
}
BENCHMARK(BM_WritePngOpenCvAllFilters640x480)->DenseRange(0, 3)->Unit(benchmark::kMillisecond);

}  // namespace
