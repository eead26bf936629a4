#pragma once
// Throughput of the synthetic world on a scene: every view of a frame rendered with the scene's
// effects, through the full pipeline without them and by the bare renderer, frame by frame in
// alternating order (the median of many paired ratios is steadier on a noisy machine than a ratio
// of totals), and the same frames made and written by `mmt synth` into a scratch folder. `mmt bench synth` reports
// it with the sensor's sweep; `mmt demo` reports it for its scene.

#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"

namespace mmt::synth {

struct ThroughputOptions {
  int frames = 10;  // frames of the sequence, each rendered by every camera
  int repeats = 5;  // passes over the frames; every figure is a median over every frame of every pass
  int threads = 0;
};

struct Throughput {
  int frames = 0;  // frames timed (the options' frames, at most the sequence's)
  double ms_frame_with_effects = 0;  // medians, all K views of a frame in memory
  double ms_frame_clean = 0;  // the scene without effects through the full pipeline
  double ms_frame_bare = 0;  // the bare renderer on the same frames
  double effects_unnamed_overhead = 0;  // median of the paired ratios clean / bare
  double write_ms_per_frame = 0;  // PNG encoding and writing of one frame's outputs (median)
  double ms_frame_written = 0;  // a frame made and written by `mmt synth`: render and write (median)
  double frames_per_s() const { return ms_frame_with_effects > 0 ? 1e3 / ms_frame_with_effects : 0; }
  double frames_per_s_written() const { return ms_frame_written > 0 ? 1e3 / ms_frame_written : 0; }
  double frames_per_s_bare() const { return ms_frame_bare > 0 ? 1e3 / ms_frame_bare : 0; }
};

// On `seq` of `clean_world`'s subject: `clean_world` renders the scene without effects;
// `effects_world` (when the scene names effects; else null) with them. `scene` is the scene the
// worlds were made of, effects included.
Throughput MeasureThroughput(const Scene& scene, SubjectWorld& clean_world, SubjectWorld* effects_world, const SequenceSpec& seq,
                             const ThroughputOptions& options);

// The same on the scene's first subject and first sequence, the worlds made here.
Throughput MeasureThroughput(const Scene& scene, const ThroughputOptions& options);

}  // namespace mmt::synth
