// mmt view: the VTK viewer; --snapshot renders the same view headless.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/core/error.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/offscreen.h"

namespace mmt::cli {

void AddViewCommand(CLI::App& app) {
  struct Args {
    viz::CaptureViewOptions options;
    std::string dir, snapshot;
    int width = 1280, height = 900;
    bool no_images = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("view", "Inspect a capture folder in VTK: rig, surface, skeleton, images");
  c->add_option("DIR", a->dir, "capture folder")->required();
  c->add_option("--sequence", a->options.sequence, "sequence to show (default: the turntable, else the first)");
  c->add_option("--frame", a->options.frame, "frame to show")->capture_default_str();
  c->add_flag("--no-images", a->no_images, "leave out the images on the camera frusta");
  c->add_option("--snapshot", a->snapshot, "render headless to this PNG instead of opening a window");
  c->add_option("--size", a->width, "snapshot width in pixels (height follows at 10:7)")->capture_default_str();
  c->callback([a] {
    a->options.capture = a->dir;
    a->options.images = !a->no_images;
    const viz::CaptureView v = viz::BuildCaptureView(a->options);
    const int h = a->width * 7 / 10;
    if (!a->snapshot.empty()) {
      viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
      Wrote(a->snapshot);
    } else {
      viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: " + v.title);
    }
  });
}

}  // namespace mmt::cli
