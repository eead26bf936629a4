#include "mmt/synth/throughput.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"

namespace mmt::synth {

Throughput MeasureThroughput(const Scene& scene, SubjectWorld& clean_world, SubjectWorld* effects_world, const SequenceSpec& seq,
                             const ThroughputOptions& o) {
  if (o.frames < 1 || o.repeats < 1) throw Error("synth throughput: frames and repeats must be at least 1");
  SubjectWorld& world = effects_world ? *effects_world : clean_world;
  Throughput r;
  r.frames = std::min(o.frames, seq.frames);
  const auto motion = world.Motion(seq);
  // Warm up caches and the camera states of this sequence's studio.
  world.RenderFrame(seq, *motion, 0);
  clean_world.RenderFrame(seq, *motion, 0);
  clean_world.RenderFrameBare(seq, *motion, 0);

  std::vector<double> with_effects, pipeline, bare, ratio;
  Timer t;
  for (int rep = 0; rep < o.repeats; ++rep) {
    for (int f = 0; f < r.frames; ++f) {
      if (effects_world) {
        t.Reset();
        world.RenderFrame(seq, *motion, f);
        with_effects.push_back(t.ElapsedMs());
      }
      double p = 0, b = 0;
      for (int order = 0; order < 2; ++order) {
        t.Reset();
        if ((order + rep + f) % 2 == 0) {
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

  // The same frames made and written as `mmt synth` does, into a scratch folder.
  const std::filesystem::path tmp = std::filesystem::temp_directory_path() / ("mmt-synth-throughput-" + std::to_string(::getpid()));
  Scene one = scene;
  one.sequences = {seq};
  one.sequences[0].frames = r.frames;
  one.subjects = {world.subject().spec};
  SynthOptions so;
  so.out = tmp;
  so.progress = false;
  so.threads = o.threads;
  const SynthStats st = Synthesize(one, so);
  std::filesystem::remove_all(tmp);

  r.ms_frame_with_effects = Median(with_effects);
  r.ms_frame_clean = Median(pipeline);
  r.ms_frame_bare = Median(bare);
  r.effects_unnamed_overhead = Median(ratio);
  std::vector<double> made;
  for (size_t i = 0; i < st.ms_write_frames.size(); ++i) made.push_back(st.ms_render_frames[i] + st.ms_write_frames[i]);
  if (made.empty()) throw Error("synth throughput: no frame was written");
  r.write_ms_per_frame = Median(st.ms_write_frames);
  r.ms_frame_written = Median(made);
  return r;
}

Throughput MeasureThroughput(const Scene& scene, const ThroughputOptions& o) {
  Scene clean = scene;
  clean.effects = Effects{};
  std::unique_ptr<SubjectWorld> effects_world;
  if (scene.effects.any()) effects_world = std::make_unique<SubjectWorld>(scene, scene.subjects.front(), o.threads);
  SubjectWorld clean_world(clean, scene.subjects.front(), o.threads);
  return MeasureThroughput(scene, clean_world, effects_world.get(), scene.sequences.front(), o);
}

}  // namespace mmt::synth
