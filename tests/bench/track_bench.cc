// Kernels of the tracker: its per-frame cues and the evaluation of its objective (mmt bench track
// measures the stage as a whole). The objective is the track module's private interface
// (modules/track/src/objective.h), which this benchmark alone includes. Run the Release build:
//   build/release/tests/bench/bench_track --benchmark_repetitions=5 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <memory>
#include <numeric>

#include "mmt/align/observation.h"
#include "mmt/capture/rig.h"
#include "mmt/core/image.h"
#include "mmt/core/parallel.h"
#include "mmt/synth/studio.h"
#include "mmt/synth/subject.h"
#include "mmt/track/track.h"
#include "objective.h"

namespace {

using namespace mmt;

// A person-sized silhouette in a 640x480 image: a body, a head and two arms.
mmt::Image8 SilhouetteMask() {
  cv::Mat m(480, 640, CV_8UC1, cv::Scalar(0));
  cv::ellipse(m, cv::Point(320, 260), cv::Size(55, 150), 0, 0, 360, cv::Scalar(255), -1);
  cv::circle(m, cv::Point(320, 90), 28, cv::Scalar(255), -1);
  cv::line(m, cv::Point(280, 170), cv::Point(190, 300), cv::Scalar(255), 18);
  cv::line(m, cv::Point(360, 170), cv::Point(450, 120), cv::Scalar(255), 18);
  mmt::Image8 out(640, 480, 1);
  std::memcpy(out.data.data(), m.data, out.data.size());
  return out;
}

void BM_DistanceTransformPrecise(benchmark::State& state) {
  const mmt::Image8 mask = SilhouetteMask();
  for (auto _ : state) benchmark::DoNotOptimize(mmt::align::SilhouetteDistance(mask));
}
BENCHMARK(BM_DistanceTransformPrecise)->Unit(benchmark::kMillisecond);

// The same exact transform by OpenCV (DIST_MASK_PRECISE, which SilhouetteDistance replaced and
// equals to the bit), with its threads; the eight cameras of a frame are made side by side, so
// UseRealTime shows what one image costs when the other core is busy too.
void BM_DistanceTransformOpenCvPrecise(benchmark::State& state) {
  const Image8 mask = SilhouetteMask();
  const cv::Mat m(480, 640, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  for (auto _ : state) {
    cv::Mat bg, d;
    cv::compare(m, 0, bg, cv::CMP_EQ);
    cv::distanceTransform(bg, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
    benchmark::DoNotOptimize(d.data);
  }
}
BENCHMARK(BM_DistanceTransformOpenCvPrecise)->Unit(benchmark::kMillisecond)->UseRealTime();

// A frame's eight transforms as the cues make them, one camera a task over the cores:
// state.range(0) 0 SilhouetteDistance, 1 OpenCV's (its own threads inside each task).
void BM_DistanceTransformEightCameras(benchmark::State& state) {
  const Image8 mask = SilhouetteMask();
  const cv::Mat m(480, 640, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  const bool opencv = state.range(0) == 1;
  std::vector<ImageF> out(8);
  for (auto _ : state) {
    ParallelFor(
        8,
        [&](int k) {
          if (!opencv) {
            out[k] = align::SilhouetteDistance(mask);
            return;
          }
          cv::Mat bg, d;
          cv::compare(m, 0, bg, cv::CMP_EQ);
          cv::distanceTransform(bg, d, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
          out[k] = ImageF(640, 480, 1);
          std::memcpy(out[k].data.data(), d.ptr<float>(), out[k].data.size() * sizeof(float));
        },
        0);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_DistanceTransformEightCameras)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_DistanceTransformMask5(benchmark::State& state) {
  const mmt::Image8 mask = SilhouetteMask();
  const cv::Mat m(480, 640, CV_8UC1, const_cast<uint8_t*>(mask.data.data()));
  cv::Mat bg, d;
  for (auto _ : state) {
    cv::compare(m, 0, bg, cv::CMP_EQ);
    cv::distanceTransform(bg, d, cv::DIST_L2, cv::DIST_MASK_5, CV_32F);
    benchmark::DoNotOptimize(d.data);
  }
}
BENCHMARK(BM_DistanceTransformMask5)->Unit(benchmark::kMillisecond);

void BM_ColorBlurToFloat(benchmark::State& state) {
  cv::Mat c(480, 640, CV_8UC3);
  cv::randu(c, 0, 255);
  cv::Mat b, f;
  for (auto _ : state) {
    cv::GaussianBlur(c, b, cv::Size(5, 5), 1.2);
    b.convertTo(f, CV_32FC3);
    benchmark::DoNotOptimize(f.data);
  }
}
BENCHMARK(BM_ColorBlurToFloat)->Unit(benchmark::kMillisecond);

// One frame of subject1 from the paper's eight 640x480 views (exact images, the default studio), the
// true model with its surface's colours, and the objective of the default strategy at a pose a
// little off the truth (as a frame's start is), every DOF and part moving.
struct TrackerFrame {
  TrackerFrame() {
    const synth::Subject subject = synth::MakeSubject(synth::BuiltinSubject("subject1"));
    truth = body::RestPose(subject.model);
    truth[body::JointTable(body::kShoulderL).pose_offset] = 0.5;
    truth[body::JointTable(body::kElbowR).pose_offset] = 0.7;
    truth[body::JointTable(body::kHipL).pose_offset] = -0.3;
    std::vector<Eigen::Vector3f> vertices;
    synth::PoseSurface(subject, truth, &vertices);
    rig = capture::GenerateRig();
    for (const capture::Camera& cam : rig.cameras) {
      synth::ViewRenderer renderer(cam, synth::Studio{});
      synth::ViewImages im;
      renderer.Render(subject, vertices, nullptr, nullptr, nullptr, &im);
      images.color.emplace_back(im.width, im.height, 3, 0);
      images.color.back().data = im.color;
      images.mask.emplace_back(im.width, im.height, 1, 0);
      images.mask.back().data = im.mask;
    }
    track::TrackModel model;
    model.body = subject.model;
    model.points = subject.rest.vertices;
    model.normals = subject.rest_normals;
    model.parts = subject.vertex_part;
    for (size_t i = 0; i < model.points.size(); ++i) {
      const Eigen::Vector3f a = subject.Albedo(model.points[i], model.parts[i]);
      model.colors.push_back((a.cwiseMin(1.0f).cwiseMax(0.0f) * 255.0f).eval());
    }
    options = track::TrackOptions{};
    cues = track::PrepareCues(rig.cameras, images, options);
    objective = std::make_unique<track::Objective>(model, options);
    objective->SetCues(cues.get());
    start = truth;
    for (int d = 0; d < body::kNumDof; ++d) start[d] += d < 3 ? 0.02 : 0.05 * ((d % 3) - 1);
    objective->SetPrediction(start);
    stage.dofs.resize(body::kNumDof);
    std::iota(stage.dofs.begin(), stage.dofs.end(), 0);
    stage.parts.fill(true);
    track::PoseModel(model.body, start, &posed);
    correspondences = objective->Correspond(posed, stage, objective->Visibility(posed));
  }
  capture::Rig rig;
  capture::FrameImages images;
  body::Pose truth, start;
  track::TrackOptions options;
  std::shared_ptr<const track::FrameCues> cues;
  std::unique_ptr<track::Objective> objective;
  track::Stage stage;
  track::Posed posed;
  track::Correspondences correspondences;
};

TrackerFrame& Frame() {
  static TrackerFrame f;
  return f;
}

// The frame's cues: eight distance transforms, the blurred colour, the frame's visual hull.
void BM_TrackerPrepareCues(benchmark::State& state) {
  TrackerFrame& f = Frame();
  for (auto _ : state) benchmark::DoNotOptimize(track::PrepareCues(f.rig.cameras, f.images, f.options));
}
BENCHMARK(BM_TrackerPrepareCues)->Unit(benchmark::kMillisecond)->UseRealTime();

// The objective at a pose: state.range(0) 0 the cost alone (a line search's trial), 1 with the
// normal equations of all 22 DOFs (each solver iteration's Jacobian).
void BM_TrackerEvaluate(benchmark::State& state) {
  TrackerFrame& f = Frame();
  track::Evaluation ev;
  const bool jac = state.range(0) == 1;
  for (auto _ : state) benchmark::DoNotOptimize(f.objective->Evaluate(f.start, f.stage, f.correspondences, jac, &ev));
  state.counters["sample_points"] = static_cast<double>(f.objective->sample().size());
  state.counters["hull_pairs"] = static_cast<double>(f.correspondences.hull.size());
}
BENCHMARK(BM_TrackerEvaluate)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// Visibility (a z-buffer of the posed model per camera) and the hull correspondences (FLANN) at a
// pose: renewed a few times a stage.
void BM_TrackerCorrespond(benchmark::State& state) {
  TrackerFrame& f = Frame();
  for (auto _ : state) benchmark::DoNotOptimize(f.objective->Correspond(f.posed, f.stage, f.objective->Visibility(f.posed)));
}
BENCHMARK(BM_TrackerCorrespond)->Unit(benchmark::kMicrosecond);

}  // namespace
