// mmt synth: capture folders from a scene of the synthetic world.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/synth/synthesize.h"

namespace mmt::cli {

void AddSynthCommand(CLI::App& app) {
  struct Args {
    std::string scene, out;
    std::vector<std::string> subjects, sequences;
    int threads = 0;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("synth", "Generate capture folders (images, masks, rig, truth) from a scene file");
  c->add_option("--scene", a->scene, "scene file (datasets_synthetic/scenes/*.yaml)")->required();
  c->add_option("--out", a->out, "output folder: one capture folder per subject")->required();
  c->add_option("--subjects", a->subjects, "only these subjects")->delimiter(',');
  c->add_option("--sequences", a->sequences, "only these sequences")->delimiter(',');
  c->add_option("--threads", a->threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  c->callback([a] {
    const synth::Scene scene = synth::LoadScene(a->scene);
    synth::SynthOptions o;
    o.out = a->out;
    o.subjects = a->subjects;
    o.sequences = a->sequences;
    o.threads = a->threads;
    const synth::SynthStats s = synth::Synthesize(scene, o);
    std::printf(
        "%s: %d subject(s), %d sequence(s), %d frames; %d views rendered, %d already complete; %.1f s "
        "(subjects %.1f s, render %.1f s, write %.1f s)\n",
        scene.name.c_str(), s.subjects, s.sequences, s.frames, s.views, s.views_skipped, s.ms_total / 1e3, s.ms_subjects / 1e3, s.ms_render / 1e3,
        s.ms_write / 1e3);
    Wrote(a->out);
  });
}

}  // namespace mmt::cli
