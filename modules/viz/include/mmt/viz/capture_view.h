#pragma once
// `mmt view DIR` for a capture folder: the rig's frusta, the subject's surface and skeleton in one
// frame (from truth/ when the capture is synthetic), and that frame's images on the frusta.

#include <filesystem>
#include <string>

#include "mmt/capture/rig.h"
#include "mmt/viz/scene.h"

namespace mmt::viz {

struct CaptureViewOptions {
  std::filesystem::path capture;  // a capture folder (rig.yaml, sequences/, [truth/])
  std::string sequence;  // empty: the first in capture.json (or sequences/)
  int frame = 0;
  bool images = true;  // the frame's colour images as textured planes
  bool masks = true;  // ... with their masks over them (background dimmed, outline magenta)
  double image_depth_m = 0;  // where the image planes stand in front of each camera (0: a quarter of the rig's size)
  bool truth = true;  // surface and skeleton from truth/ when present
};

struct CaptureView {
  Scene scene;
  ViewCamera camera;  // looking at the capture area from outside the rig
  std::string title;  // "subject1 turntable frame 0"
};

// How to look at a rig of any scale: the point nearest its optical axes, how far its cameras stand
// from it, an eye outside and above the rig, frusta and a floor grid in proportion.
struct RigFraming {
  Eigen::Vector3d target = Eigen::Vector3d(0, 0, 0.9), eye = Eigen::Vector3d(4.6, -6.4, 3.0);
  double extent = 3.5, frustum_depth = 0.9, grid_size = 8.0, grid_step = 1.0;
};
RigFraming FrameRig(const capture::Rig& rig);

// Throws InputError naming the file when the folder is not a capture folder.
CaptureView BuildCaptureView(const CaptureViewOptions& options);

}  // namespace mmt::viz
