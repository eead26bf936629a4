// Kernels of the model builder's joint exercises: the moving part's candidate search (every
// candidate motion scored on the coarse sets) and a frame's whole alignment of the moving part
// (the search, the best two refined in Ceres, the slides and twists); mmt bench model measures the
// stage as a whole. The estimator is the model module's private interface
// (modules/model/src/exercise_estimator.h), which this benchmark alone includes. Run the Release
// build:
//   build/release/tests/bench/bench_model --benchmark_repetitions=5 --benchmark_report_aggregates_only

#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "exercise_estimator.h"
#include "mmt/capture/rig.h"
#include "mmt/synth/motions.h"
#include "mmt/synth/studio.h"
#include "mmt/synth/subject.h"

namespace mmt::model {

// Runs the estimator's steps one at a time (a friend of ExerciseEstimator).
struct ExerciseEstimatorKernels {
  using Sets = ExerciseEstimator::MovingSets;
  static void PrepareFirstRound(ExerciseEstimator& e, const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
    e.Prepare(images, volume);
    e.AlignBaseMotions();
  }
  static std::vector<Rigid3d> Candidates(const ExerciseEstimator& e, int f) { return e.Candidates(f); }
  static Sets SetsFor(const ExerciseEstimator& e, int f) { return e.SetsFor(f); }
  static std::vector<double> ScoreCandidates(const ExerciseEstimator& e, int f, const Sets& sets, const std::vector<Rigid3d>& candidates) {
    return e.ScoreCandidates(f, sets, candidates, e.relative_[f - 1]);
  }
  static Rigid3d AlignMoving(const ExerciseEstimator& e, int f, const std::vector<Rigid3d>& candidates) {
    return e.AlignMoving(f, candidates, e.relative_[f - 1], e.options_.limb_moves, false);
  }
};

}  // namespace mmt::model

namespace {

using namespace mmt;

// subject1's exercise of one joint as the paper's scene films it (eight 640x480 views, exact
// images in the default studio, 24 frames at 30 per second), the true rest surface with its colours
// as the model, and the estimator after its first round's placement, segmentation and motions of
// the rest: the state frame 1's search starts from.
struct ExerciseScene {
  explicit ExerciseScene(int joint) {
    const synth::Subject subject = synth::MakeSubject(synth::BuiltinSubject("subject1"));
    rig = capture::GenerateRig();
    constexpr int kFrames = 24;
    constexpr double kFps = 30;
    const auto motion = synth::MakeExercise(subject.model, joint, (kFrames - 1) / kFps);
    images.resize(kFrames);
    for (int f = 0; f < kFrames; ++f) {
      std::vector<Eigen::Vector3f> vertices;
      synth::PoseSurface(subject, motion->At(f / kFps), &vertices);
      for (const capture::Camera& cam : rig.cameras) {
        synth::ViewRenderer renderer(cam, synth::Studio{});
        synth::ViewImages im;
        renderer.Render(subject, vertices, nullptr, nullptr, nullptr, &im);
        images[f].color.emplace_back(im.width, im.height, 3, 0);
        images[f].color.back().data = im.color;
        images[f].mask.emplace_back(im.width, im.height, 1, 0);
        images[f].mask.back().data = im.mask;
      }
    }
    surface.points = subject.rest.vertices;
    surface.normals = subject.rest_normals;
    for (size_t i = 0; i < surface.points.size(); ++i) {
      const Eigen::Vector3f a = subject.Albedo(surface.points[i], subject.vertex_part[i]);
      surface.colors.push_back((a.cwiseMin(1.0f).cwiseMax(0.0f) * 255.0f).cast<uint8_t>());
    }
    surface.seen.assign(surface.points.size(), 1);
    estimator = std::make_unique<model::ExerciseEstimator>(rig.cameras, surface, body::JointTable(joint).dof == 1, options);
    model::ExerciseEstimatorKernels::PrepareFirstRound(*estimator, images, hull::HullVolume{});
    candidates = model::ExerciseEstimatorKernels::Candidates(*estimator, 1);
    sets = model::ExerciseEstimatorKernels::SetsFor(*estimator, 1);
  }
  capture::Rig rig;
  std::vector<capture::FrameImages> images;
  model::ModelSurface surface;
  model::ExerciseOptions options;
  std::unique_ptr<model::ExerciseEstimator> estimator;
  std::vector<Rigid3d> candidates;
  model::ExerciseEstimatorKernels::Sets sets;
};

ExerciseScene& Scene(int joint) {
  static std::map<int, std::unique_ptr<ExerciseScene>> scenes;
  auto& s = scenes[joint];
  if (!s) s = std::make_unique<ExerciseScene>(joint);
  return *s;
}

// state.range(0): the joint (0 the left shoulder, a ball joint; 1 the left elbow, a hinge).
void BM_ExerciseCandidateScores(benchmark::State& state) {
  ExerciseScene& s = Scene(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(model::ExerciseEstimatorKernels::ScoreCandidates(*s.estimator, 1, s.sets, s.candidates));
  state.counters["candidates"] = static_cast<double>(s.candidates.size());
}
BENCHMARK(BM_ExerciseCandidateScores)->Arg(body::kShoulderL)->Arg(body::kElbowL)->Unit(benchmark::kMillisecond)->UseRealTime();

// Frame 1's whole alignment of the moving part: its sets, the search, the refinement.
void BM_ExerciseAlignMoving(benchmark::State& state) {
  ExerciseScene& s = Scene(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(model::ExerciseEstimatorKernels::AlignMoving(*s.estimator, 1, s.candidates));
}
BENCHMARK(BM_ExerciseAlignMoving)->Arg(body::kShoulderL)->Arg(body::kElbowL)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
