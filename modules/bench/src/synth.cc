#include "mmt/bench/synth.h"

#include <algorithm>
#include <memory>

#include "mmt/core/error.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/synth/synthesize.h"
#include "mmt/synth/throughput.h"

namespace mmt::bench {
namespace {

// The sensor's convergence and cost: frame 0 of the sequence from `cameras` of the rig (spread
// over it) through the point-sample camera and the area sensor at supersample 1, 2, 4, 8, each
// against supersample 16 inside the body; the render's time a view (the plate made beforehand).
void SensorSweep(const synth::SubjectWorld& world, const synth::Scene& scene, const synth::SequenceSpec& seq, int cameras, BenchReport* rep) {
  const auto motion = world.Motion(seq);
  std::vector<Eigen::Vector3f> v;
  synth::PoseSurface(world.subject(), motion->At(world.FrameTime(0)), &v);
  const synth::Studio studio = world.studio(seq);
  const int K = world.true_rig().size(), n = std::min(cameras, K);
  synth::Sensor area = scene.sensor;
  area.model = synth::Sensor::Model::kArea;
  auto render = [&](int k, const synth::Sensor& sensor, double* ms) {
    synth::ViewRenderer r(world.true_rig()[k], studio, sensor);
    synth::ViewImages im;
    Timer t;
    r.Render(world.subject(), v, nullptr, nullptr, nullptr, &im);
    *ms = t.ElapsedMs();
    return im;
  };
  std::vector<std::pair<std::string, synth::Sensor>> settings;
  synth::Sensor point;
  point.model = synth::Sensor::Model::kPoint4;
  settings.emplace_back("point4", point);
  for (int F : {1, 2, 4, 8}) {
    synth::Sensor s = area;
    s.supersample = F;
    settings.emplace_back("ss" + std::to_string(F), s);
  }
  std::vector<std::vector<double>> psnr(settings.size()), ms(settings.size());
  for (int i = 0; i < n; ++i) {
    const int k = i * K / n;
    synth::Sensor ref = area;
    ref.supersample = 16;
    double unused;
    const synth::ViewImages truth = render(k, ref, &unused);
    for (size_t s = 0; s < settings.size(); ++s) {
      double t;
      const synth::ViewImages im = render(k, settings[s].second, &t);
      psnr[s].push_back(eval::MaskedPsnr(im.color, truth.color, truth.mask));
      ms[s].push_back(t);
    }
  }
  rep->SetConfig("sensor_psf_sigma_px", area.psf_sigma_px);
  rep->SetConfig("sensor_cameras", static_cast<int64_t>(n));
  for (size_t s = 0; s < settings.size(); ++s) {
    double mean = 0;
    for (double p : psnr[s]) mean += p / psnr[s].size();
    rep->SetMetric("sensor_psnr_db_" + settings[s].first, mean);
    rep->SetMetric("sensor_ms_per_view_" + settings[s].first, Median(ms[s]));
  }
}

}  // namespace

BenchReport BenchSynth(const BenchSynthOptions& o) {
  if (o.frames < 1 || o.repeats < 1) throw Error("bench synth: frames and repeats must be at least 1");
  const std::filesystem::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  synth::Scene clean = scene;
  clean.effects = synth::Effects{};
  const synth::SubjectSpec& spec = scene.subjects.front();
  const synth::SequenceSpec& seq = scene.sequences.front();

  Timer t;
  // With no effect named, one world serves both measurements.
  std::unique_ptr<synth::SubjectWorld> effects_world;
  if (scene.effects.any()) effects_world = std::make_unique<synth::SubjectWorld>(scene, spec, o.threads);
  synth::SubjectWorld clean_world(clean, spec, o.threads);
  synth::SubjectWorld& world = effects_world ? *effects_world : clean_world;
  const double ms_setup = t.ElapsedMs();
  synth::ThroughputOptions to;
  to.frames = o.frames;
  to.repeats = o.repeats;
  to.threads = o.threads;
  const synth::Throughput tp = synth::MeasureThroughput(scene, clean_world, effects_world.get(), seq, to);
  const int frames = tp.frames;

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
  rep.SetMetric("frames_per_s", tp.frames_per_s());
  rep.SetMetric("frames_per_s_bare", tp.frames_per_s_bare());
  rep.SetMetric("effects_unnamed_overhead", tp.effects_unnamed_overhead);
  rep.SetMetric("cameras", scene.rig.num_cameras);
  rep.SetMetric("width", scene.rig.width);
  rep.SetMetric("height", scene.rig.height);
  rep.SetMetric("faces", world.subject().rest.num_faces());
  rep.SetMetric("write_ms_per_frame", tp.write_ms_per_frame);
  rep.SetMetric("frames_per_s_written", tp.frames_per_s_written());
  if (o.sensor_cameras > 0) SensorSweep(clean_world, scene, seq, o.sensor_cameras, &rep);
  rep.SetTiming("setup", ms_setup);
  rep.SetTiming("frame_with_effects", tp.ms_frame_with_effects);
  rep.SetTiming("frame_clean_pipeline", tp.ms_frame_clean);
  rep.SetTiming("frame_bare", tp.ms_frame_bare);
  rep.SetTiming("frame_written", tp.ms_frame_written);
  return rep;
}

}  // namespace mmt::bench
