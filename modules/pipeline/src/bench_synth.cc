#include "mmt/pipeline/bench_synth.h"

#include <algorithm>
#include <memory>
#include <unistd.h>

#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/synth/synthesize.h"

namespace mmt::pipeline {
BenchReport BenchSynth(const BenchSynthOptions& o) {
  if (o.frames < 1 || o.repeats < 1) throw Error("bench synth: frames and repeats must be at least 1");
  const std::filesystem::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  synth::Scene clean = scene;
  clean.effects = synth::Effects{};
  const synth::SubjectSpec& spec = scene.subjects.front();
  const synth::SequenceSpec& seq = scene.sequences.front();
  const int frames = std::min(o.frames, seq.frames);

  Timer t;
  // With no effect named, one world serves both measurements.
  std::unique_ptr<synth::SubjectWorld> effects_world;
  if (scene.effects.any()) effects_world = std::make_unique<synth::SubjectWorld>(scene, spec, o.threads);
  synth::SubjectWorld clean_world(clean, spec, o.threads);
  synth::SubjectWorld& world = effects_world ? *effects_world : clean_world;
  const double ms_setup = t.ElapsedMs();
  const auto motion = world.Motion(seq);
  // Warm up caches and the camera states of this sequence's studio.
  world.RenderFrame(seq, *motion, 0);
  clean_world.RenderFrame(seq, *motion, 0);
  clean_world.RenderFrameBare(seq, *motion, 0);

  // Pipeline and bare renderer timed frame by frame in alternating order; on a noisy machine the
  // median of many paired ratios is a steadier figure than a ratio of totals.
  std::vector<double> with_effects, pipeline, bare, ratio;
  for (int r = 0; r < o.repeats; ++r) {
    for (int f = 0; f < frames; ++f) {
      if (effects_world) {
        t.Reset();
        world.RenderFrame(seq, *motion, f);
        with_effects.push_back(t.ElapsedMs());
      }
      double p = 0, b = 0;
      for (int order = 0; order < 2; ++order) {
        t.Reset();
        if ((order + r + f) % 2 == 0) {
          clean_world.RenderFrame(seq, *motion, f);
          p = t.ElapsedMs();
        } else {
          clean_world.RenderFrameBare(seq, *motion, f);
          b = t.ElapsedMs();
        }
      }
      pipeline.push_back(p);
      bare.push_back(b);
      ratio.push_back(p / b);
    }
  }
  if (!effects_world) with_effects = pipeline;

  // Writing one frame's files, as `mmt synth` does, into a scratch folder.
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / ("mmt-bench-synth-" + std::to_string(::getpid()));
  synth::Scene one = scene;
  for (auto& q : one.sequences) q.frames = std::min(q.frames, 2);
  one.sequences.resize(1);
  one.subjects.resize(1);
  synth::SynthOptions so;
  so.out = tmp;
  so.progress = false;
  so.threads = o.threads;
  const synth::SynthStats st = synth::Synthesize(one, so);
  std::filesystem::remove_all(tmp);

  BenchReport rep;
  rep.stage = "synth";
  rep.scene = scene_path.string();
  rep.SetConfig("subject", spec.name);
  rep.SetConfig("sequence", seq.name);
  rep.SetConfig("frames", static_cast<int64_t>(frames));
  rep.SetConfig("repeats", static_cast<int64_t>(o.repeats));
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  std::string effects;
  for (const auto& n : scene.effects.Names()) effects += (effects.empty() ? "" : ",") + n;
  rep.SetConfig("effects", effects.empty() ? std::string("none") : effects);
  rep.SetMetric("frames_per_s", 1e3 / Median(with_effects));
  rep.SetMetric("frames_per_s_bare", 1e3 / Median(bare));
  rep.SetMetric("effects_unnamed_overhead", Median(ratio));
  rep.SetMetric("cameras", scene.rig.num_cameras);
  rep.SetMetric("width", scene.rig.width);
  rep.SetMetric("height", scene.rig.height);
  rep.SetMetric("faces", world.subject().rest.num_faces());
  rep.SetMetric("write_ms_per_frame", st.frames > 0 ? st.ms_write / st.frames : 0.0);
  rep.SetTiming("setup", ms_setup);
  rep.SetTiming("frame_with_effects", Median(with_effects));
  rep.SetTiming("frame_clean_pipeline", Median(pipeline));
  rep.SetTiming("frame_bare", Median(bare));
  return rep;
}

}  // namespace mmt::pipeline
