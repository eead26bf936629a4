#pragma once
// What PrepareCues makes of a frame (private to the track module).

#include <cmath>

#include "mmt/track/track.h"

namespace mmt::track {

struct CameraCue {
  capture::Camera cam;  // scaled to the cue images
  ImageF dist;  // silhouette distance transform, pixels of the cue images
  Image8 color;  // RGB, blurred (empty without colour)
};

struct FrameCues {
  std::vector<CameraCue> cams;
  std::vector<Eigen::Vector3f> hull_points, hull_normals;
  Eigen::Vector3d hull_centre = Eigen::Vector3d::Zero();
  double hull_min_z = 0;
  double scale = 1;
  bool color = false;
};

capture::Camera ScaleCamera(const capture::Camera& c, double s);

// Bilinear sample of channel c at (x, y) with its gradient; false outside [0, w-1] x [0, h-1].
template <typename T>
inline bool SampleBilinear(const Image<T>& im, double x, double y, int c, double* v, double* dx, double* dy) {
  if (!(x >= 0 && y >= 0 && x <= im.width - 1 && y <= im.height - 1)) return false;
  const int x0 = std::min(static_cast<int>(x), im.width - 2 < 0 ? 0 : im.width - 2);
  const int y0 = std::min(static_cast<int>(y), im.height - 2 < 0 ? 0 : im.height - 2);
  const int x1 = std::min(x0 + 1, im.width - 1), y1 = std::min(y0 + 1, im.height - 1);
  const double fx = x - x0, fy = y - y0;
  const double a = im.at(x0, y0, c), b = im.at(x1, y0, c), d = im.at(x0, y1, c), e = im.at(x1, y1, c);  // any pixel type
  *v = (1 - fy) * ((1 - fx) * a + fx * b) + fy * ((1 - fx) * d + fx * e);
  if (dx) *dx = (1 - fy) * (b - a) + fy * (e - d);
  if (dy) *dy = (1 - fx) * (d - a) + fx * (e - b);
  return true;
}

}  // namespace mmt::track
