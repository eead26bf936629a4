// Linear blend skinning of a subject's mesh (the mesh stage's per-pose kernel).

#include <benchmark/benchmark.h>

#include "mmt/mesh/skinning.h"
#include "mmt/synth/subject.h"

namespace {

void BM_SkinOnePose(benchmark::State& state) {
  static const mmt::synth::Subject s = mmt::synth::MakeSubject(mmt::synth::BuiltinSubject("subject1"));
  const std::vector<mmt::raster::SkinInfluence> w = mmt::mesh::ComputeSkinWeights(s.rest, s.vertex_part, s.model);
  mmt::body::Pose q = mmt::body::RestPose(s.model);
  q[mmt::body::JointTable(mmt::body::kElbowL).pose_offset] = 1.2;
  std::vector<Eigen::Vector3f> out;
  for (auto _ : state) {
    mmt::raster::Skin(s.rest.vertices, w, mmt::body::WorldFromParts(s.model, q), &out);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["vertices"] = static_cast<double>(s.rest.vertices.size());
}
BENCHMARK(BM_SkinOnePose)->Unit(benchmark::kMicrosecond);

}  // namespace
