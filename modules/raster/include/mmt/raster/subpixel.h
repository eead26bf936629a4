#pragma once
// Sub-pixel grids for integrating a camera's pixels (the synthetic area sensor, the super-resolved
// albedo's model of a source pixel): the camera whose pixels are F x F sub-pixels of a window of
// the image, and the filter that turns them into pixels.

#include <cmath>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/raster/rasterizer.h"

namespace mmt::raster {

// The camera whose pixels are the F x F sub-pixels of image pixels [x0, x0 + width) x [y0, y0 +
// height) (the window may reach beyond the image): sub-pixel i's centre is at image coordinate
// x0 + (i + 0.5) / F - 0.5 across, likewise down. The same lens, K scaled.
inline capture::Camera SubPixelCamera(const capture::Camera& c, int x0, int y0, int width, int height, int F) {
  capture::Camera f = c;
  f.width = width * F;
  f.height = height * F;
  f.fx *= F;
  f.fy *= F;
  f.skew *= F;
  f.cx = F * (c.cx + 0.5 - x0) - 0.5;
  f.cy = F * (c.cy + 0.5 - y0) - 0.5;
  return f;
}

// The filter along one axis that turns F sub-pixels a pixel into pixels: PixelResponse (the box
// convolved with a Gaussian of sigma pixels) at the centres of the (2R + 1) F sub-pixels of a
// pixel's window, (j + 0.5) / F - R - 0.5 from its centre, normalised to sum to one; R = ceil(3
// sigma) (0 for no point spread) is written to `radius`.
inline std::vector<float> PixelFilterTaps(double sigma, int F, int* radius) {
  const int R = sigma > 0 ? static_cast<int>(std::ceil(3 * sigma)) : 0;
  *radius = R;
  std::vector<float> k(static_cast<size_t>(2 * R + 1) * F);
  double sum = 0;
  for (size_t j = 0; j < k.size(); ++j) {
    const double w = PixelResponse((j + 0.5) / F - R - 0.5, sigma);
    k[j] = static_cast<float>(w);
    sum += w;
  }
  for (float& w : k) w = static_cast<float>(w / sum);
  return k;
}

}  // namespace mmt::raster
