// mmt segment: a sequence's silhouettes from its background, as a step of its own (redone and
// compared without importing again).

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/ingest/segment.h"

namespace mmt::cli {

void AddSegmentCommand(CLI::App& app) {
  struct Args {
    ingest::SegmentSequenceOptions options;
    std::string capture, sequence, method = "clean_plate", roi, plates;
  };
  auto a = std::make_shared<Args>();
  std::string methods;
  for (const auto& m : ingest::SegmentMethods()) methods += "\n  " + std::string(m.name) + ": " + std::string(m.description);
  auto* c = app.add_subcommand("segment", "Silhouettes from the background: rewrites a sequence's masks");
  c->add_option("--capture", a->capture, "capture folder")->required();
  c->add_option("--sequence", a->sequence, "sequence")->required();
  c->add_option("--method", a->method, "how the background is known:" + methods)->capture_default_str();
  c->add_option("--roi", a->roi, "where the subject may be: JSON {\"<camera>\": [[[x, y], ...], ...]}, polygons in pixels; outside is background");
  c->add_option("--plates", a->plates, "clean plates folder (<camera>.png; default the capture's background/<sequence>/, else background/studio/)");
  ingest::SegmentOptions& s = a->options.segment;
  c->add_option("--noise", s.distance.noise_sigma, "the sensor's noise, levels of 255 (sigma)")->check(Bounded(0.1, 100))->capture_default_str();
  c->add_option("--low", s.distance.low, "hysteresis: the low threshold, noise units")->check(Bounded(0, 1000))->capture_default_str();
  c->add_option("--high", s.distance.high, "hysteresis: the high threshold, noise units")->check(Bounded(0, 1000))->capture_default_str();
  c->add_option("--shadow-min", s.distance.shadow_min, "a shadow darkens its background to no less than this share")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  c->add_option("--close", s.close_px, "radius of the closing, px at 640 px of width")->check(Bounded(0, 100))->capture_default_str();
  c->add_option("--fill-holes", s.fill_holes_share, "fill holes under this share of the image's area (0: none; real footage ~0.002)")
      ->check(Bounded(0, 0.5))
      ->capture_default_str();
  c->add_option("--components", s.max_components, "connected components kept, largest first")->check(Bounded(1, 1000))->capture_default_str();
  c->add_option("--median-frames", s.median_frames, "median: frames sampled over the sequence")->check(Bounded(1, 100000))->capture_default_str();
  c->add_option("--threads", a->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  c->callback([a] {
    a->options.segment.method = ingest::ParseSegmentMethod(a->method);
    a->options.roi = a->roi;
    a->options.plates = a->plates;
    const ingest::SegmentSequenceResult r = ingest::SegmentSequence(a->capture, a->sequence, a->options);
    for (const auto& n : r.notes) std::printf("note: %s\n", n.c_str());
    std::printf("segment: %d views of %s by %s in %.1f s; foreground share per camera:", r.views, a->sequence.c_str(), r.method.c_str(),
                r.ms / 1000.0);
    for (size_t k = 0; k < r.cameras.size(); ++k) std::printf(" %s %.3f", r.cameras[k].c_str(), r.foreground_share[k]);
    std::printf("\n");
    Wrote(a->capture + "/sequences/" + a->sequence);
  });
}

}  // namespace mmt::cli
