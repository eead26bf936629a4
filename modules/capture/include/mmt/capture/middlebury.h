#pragma once
// Import of a Middlebury multi-view data set (Seitz et al.'s dino and temple rings): the
// calibration file <name>_par.txt ("img.png k11 .. k33 r11 .. r33 t1 t2 t3" per view, projection
// K [R t], no lens distortion), the images, the list of views whose silhouettes can be thresholded
// (<name>_good_silhouette_images.txt) and the bounding box of README.txt, written as a capture
// folder (docs/formats.md) with one frame per camera and silhouettes by the data set's recipe:
// threshold on the largest channel (Otsu's level per image unless one is given), the largest
// component, dilate, erode. The world is turned into mmt's: Z up (the cameras' mean image up), the
// floor z = 0 at the bounding box's bottom, the box centred on the origin (capture.json "world"
// says how it maps to the data set's frame).

#include <filesystem>
#include <string>
#include <vector>

namespace mmt::capture {

struct MiddleburyOptions {
  double threshold = 0;  // foreground: largest channel above this (colours in [0, 1]); 0: Otsu's level per image
  int dilate_px = 10;  // then dilated by a disc of this radius ...
  int erode_px = 7;  // ... and eroded by one of this radius
  bool all_views = false;  // also the views not listed as having good silhouettes
  std::string sequence = "object";
  double volume_margin_m = 0.005;  // added to README.txt's bounding box on every side
};

struct MiddleburyImport {
  std::string name;  // "dinoSR"
  std::vector<std::string> cameras;  // image stems, in the calibration file's order
  bool volume = false;  // the bounding box was found in README.txt
};

// Throws InputError naming the file, line and field of a malformed input.
MiddleburyImport ImportMiddlebury(const std::filesystem::path& dir, const std::filesystem::path& out, const MiddleburyOptions& options = {});

// The silhouette of one image by the recipe above (RGB in, 0 / 255 out).
// `level`, when given, receives the threshold used (Otsu's when options.threshold is 0), in [0, 1].
std::vector<uint8_t> MiddleburySilhouette(const std::vector<uint8_t>& rgb, int width, int height, const MiddleburyOptions& options,
                                          double* level = nullptr);

}  // namespace mmt::capture
