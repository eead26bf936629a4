// mmt view: the VTK viewer; --snapshot renders the same view headless.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "mmt/core/error.h"
#include "mmt/model/kinematic.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/hull_view.h"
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
  auto* c = app.add_subcommand("view", "Inspect a capture folder (rig, surface, skeleton, images) or a model folder (parts, joints, hinge axes) in VTK");
  c->add_option("DIR", a->dir, "capture folder, or model folder (model.yaml, parts.ply: mmt model build)")->required();
  c->add_option("--sequence", a->options.sequence, "sequence to show (default: the turntable, else the first)");
  c->add_option("--frame", a->options.frame, "frame to show")->capture_default_str();
  c->add_flag("--no-images", a->no_images, "leave out the images on the camera frusta");
  c->add_option("--snapshot", a->snapshot, "render headless to this PNG instead of opening a window");
  c->add_option("--size", a->width, "snapshot width in pixels (height follows at 10:7)")->capture_default_str();
  c->callback([a] {
    const int h = a->width * 7 / 10;
    if (std::filesystem::exists(std::filesystem::path(a->dir) / "model.yaml") &&
        std::filesystem::exists(std::filesystem::path(a->dir) / "parts.ply")) {
      // A model folder: parts in colours, joints as spheres, hinge axes as lines.
      const model::KinematicModel m = model::ReadKinematicModel(a->dir);
      if (m.voxels.Count() == 0) throw Error(a->dir + "/voxels.occ: missing or empty (the model's voxels)");
      std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;
      for (uint8_t l : m.labels) colors.push_back(model::PartColor(l));
      const viz::HullView v = viz::BuildModelView(m.voxels, m.surface, colors, m.body);
      if (!a->snapshot.empty()) {
        viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
        Wrote(a->snapshot);
      } else {
        viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: model " + m.body.name);
      }
      return;
    }
    a->options.capture = a->dir;
    a->options.images = !a->no_images;
    const viz::CaptureView v = viz::BuildCaptureView(a->options);
    if (!a->snapshot.empty()) {
      viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
      Wrote(a->snapshot);
    } else {
      viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: " + v.title);
    }
  });
}

}  // namespace mmt::cli
