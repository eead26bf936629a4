// The visual hull's kernels (issue 27): one frame's octree carve and the dense grid it must equal,
// on the rigs of paper.yaml (8 views 640x480, a 2 m box at 7.8 mm: 256^3) and studio20.yaml (20
// views 1024x768, the same box at 5 mm), from exact silhouettes of subject1 in a pose. Run the Release
// build:
//   build/release/tests/bench/bench_hull --benchmark_repetitions=5 --benchmark_report_aggregates_only
// and record medians in docs/performance.md.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "mmt/body/body_model.h"
#include "mmt/capture/rig.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/studio.h"
#include "mmt/synth/subject.h"

namespace {

using namespace mmt;

// Exact silhouettes of subject1, arms out a little, from every camera of a scene's rig
// (datasets_synthetic/scenes/<name>.yaml); `lens` when given is every camera's distortion (the
// images rendered through it).
struct Silhouettes {
  explicit Silhouettes(const std::string& scene, const capture::Distortion* lens = nullptr)
      : rig(synth::TrueRig(synth::LoadScene(std::filesystem::path(MMT_SOURCE_DIR) / "datasets_synthetic/scenes" / (scene + ".yaml")))) {
    if (lens)
      for (capture::Camera& cam : rig.cameras) cam.distortion = *lens;
    const synth::Subject subject = synth::MakeSubject(synth::BuiltinSubject("subject1"));
    body::Pose pose = body::RestPose(subject.model);
    pose[body::JointTable(body::kShoulderL).pose_offset] = 0.4;
    pose[body::JointTable(body::kShoulderR).pose_offset] = -0.4;
    std::vector<Eigen::Vector3f> vertices;
    synth::PoseSurface(subject, pose, &vertices);
    for (const capture::Camera& cam : rig.cameras) {
      synth::ViewRenderer renderer(cam, synth::Studio{});
      synth::ViewImages img;
      renderer.Render(subject, vertices, nullptr, nullptr, nullptr, &img);
      masks.emplace_back(img.width, img.height, 1, 0);
      masks.back().data = img.mask;
    }
    for (const Image8& m : masks) pointers.push_back(&m);
  }
  capture::Rig rig;
  std::vector<Image8> masks;
  std::vector<const Image8*> pointers;
};

const Silhouettes& Paper() {
  static const Silhouettes s("paper");
  return s;
}

const Silhouettes& Studio20() {
  static const Silhouettes s("studio20");
  return s;
}

// The same rig through the calibration scenes' lenses (k1 -0.12, k2 0.02), as a real studio's
// calibrated cameras are: the carve's distorted path (each corner through the lens, the edges'
// midpoints for their bend).
const Silhouettes& Studio20Distorted() {
  static const capture::Distortion lens{-0.12, 0.02, 0, 0, 0, 0, 0, 0};
  static const Silhouettes s("studio20", &lens);
  return s;
}

void Carve(benchmark::State& state, const Silhouettes& s, double voxel_m, bool dense) {
  hull::HullOptions o;
  o.voxel_m = voxel_m;
  o.threads = static_cast<int>(state.range(0));
  hull::HullStats st;
  for (auto _ : state) {
    const hull::OccupancyGrid g =
        dense ? hull::CarveHullDense(s.rig.cameras, s.pointers, o, &st) : hull::CarveHull(s.rig.cameras, s.pointers, o, &st);
    benchmark::DoNotOptimize(g.bits.data());
  }
  state.counters["projections"] = static_cast<double>(st.projections);
  state.counters["cells"] = static_cast<double>(st.cells_visited);
}

void BM_CarveHullPaper256(benchmark::State& state) { Carve(state, Paper(), 2.0 / 256, false); }
BENCHMARK(BM_CarveHullPaper256)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CarveHullDensePaper256(benchmark::State& state) { Carve(state, Paper(), 2.0 / 256, true); }
BENCHMARK(BM_CarveHullDensePaper256)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CarveHullStudio20At5mm(benchmark::State& state) { Carve(state, Studio20(), 0.005, false); }
BENCHMARK(BM_CarveHullStudio20At5mm)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_CarveHullStudio20At5mmDistorted(benchmark::State& state) { Carve(state, Studio20Distorted(), 0.005, false); }
BENCHMARK(BM_CarveHullStudio20At5mmDistorted)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
