#pragma once
// Offscreen VTK rendering to pixels and PNG. Debian's VTK renders through X: run headless under
// `xvfb-run -a` (docs/dependencies.md).

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "mmt/viz/scene.h"

namespace mmt::viz {

// 8-bit RGB, rows from the top.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  // width * height * 3
};

class OffscreenRenderer {
 public:
  OffscreenRenderer(int width, int height);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Throws mmt::Error when no display is available (run under xvfb-run -a).
  RgbImage Render(const Scene& scene, const ViewCamera& camera);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Opens an interactive window (needs a display) and returns when it is closed.
void ShowInteractive(const Scene& scene, const ViewCamera& camera, int width, int height, const std::string& title);

// An interactive window playing `count` scenes made by `frame(i)` at `fps`, looping, with the
// camera the user moves kept across frames; returns when the window is closed.
void PlayInteractive(const std::function<Scene(int)>& frame, int count, double fps, const ViewCamera& camera, int width, int height,
                     const std::string& title);

// Writes an RGB image as PNG, atomically.
void WritePng(const RgbImage& image, const std::filesystem::path& path);

// Renders `scene` once and writes it as PNG.
void RenderSnapshot(const Scene& scene, const ViewCamera& camera, int width, int height, const std::filesystem::path& png);

}  // namespace mmt::viz
