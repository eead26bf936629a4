#pragma once
// `mmt view DIR` for a capture folder: the rig's frusta, the subject's surface and skeleton in one
// frame (from truth/ when the capture is synthetic), and that frame's images on the frusta.

#include <filesystem>
#include <string>

#include "mmt/viz/scene.h"

namespace mmt::viz {

struct CaptureViewOptions {
  std::filesystem::path capture;  // a capture folder (rig.yaml, sequences/, [truth/])
  std::string sequence;           // empty: the first in capture.json (or sequences/)
  int frame = 0;
  bool images = true;             // the frame's colour images as textured planes
  double image_depth_m = 0.9;     // where the image planes stand in front of each camera
  bool truth = true;              // surface and skeleton from truth/ when present
};

struct CaptureView {
  Scene scene;
  ViewCamera camera;       // looking at the capture area from outside the rig
  std::string title;       // "subject1 turntable frame 0"
};

// Throws InputError naming the file when the folder is not a capture folder.
CaptureView BuildCaptureView(const CaptureViewOptions& options);

}  // namespace mmt::viz
