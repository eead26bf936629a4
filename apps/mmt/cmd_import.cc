// mmt import: other people's data sets as capture folders.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/middlebury.h"

namespace mmt::cli {

void AddImportCommands(CLI::App& app) {
  auto* imp = app.add_subcommand("import", "Convert other data sets into capture folders");
  imp->require_subcommand(1);
  struct Args {
    capture::MiddleburyOptions options;
    std::string dir, out;
  };
  auto a = std::make_shared<Args>();
  auto* mb = imp->add_subcommand("middlebury", "A Middlebury multi-view data set (dino, temple): calibration, images, silhouettes by its recipe");
  mb->add_option("--dir", a->dir, "the data set's folder (with <name>_par.txt)")->required();
  mb->add_option("--out", a->out, "capture folder to write")->required();
  mb->add_option("--threshold", a->options.threshold, "foreground: largest channel above this (0..1)")->check(Bounded(0, 1))->capture_default_str();
  mb->add_option("--dilate", a->options.dilate_px, "then dilate by a disc of this radius (px)")->check(Bounded(0, 200))->capture_default_str();
  mb->add_option("--erode", a->options.erode_px, "then erode by a disc of this radius (px)")->check(Bounded(0, 200))->capture_default_str();
  mb->add_option("--sequence", a->options.sequence, "sequence name of the one frame")->capture_default_str();
  mb->add_flag("--all-views", a->options.all_views, "also the views not listed as having good silhouettes");
  mb->callback([a] {
    const capture::MiddleburyImport r = capture::ImportMiddlebury(a->dir, a->out, a->options);
    std::printf("import: %s, %zu views as cameras of sequence '%s'%s\n", r.name.c_str(), r.cameras.size(), a->options.sequence.c_str(),
                r.volume ? ", volume from README.txt" : "");
    Wrote(a->out);
  });
}

}  // namespace mmt::cli
