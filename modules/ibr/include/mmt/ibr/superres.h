#pragma once
// Beyond the paper: the subject's albedo recovered finer than a source pixel from every source view,
// then rendered through the target camera's sensor (docs/rendering.md, "Super-resolved albedo").
//
// The texture lives on the rest surface: each face is cut into an n x n lattice of sub-triangles
// (n from the texel spacing asked for and the mesh's mean edge), its lattice points shared with the
// neighbouring faces along edges and at vertices, the albedo linear across each sub-triangle. A
// source pixel's value is modelled as a real camera makes it: the posed surface drawn on a grid of
// supersample x supersample sub-pixels, each sub-pixel the texture at the surface point its centre
// sees, filtered by the pixel's box convolved with a Gaussian point spread (raster::PixelResponse,
// reaching ceil(3 sigma) pixels around). The texels x minimise
//   sum over source pixels (A x - b)^2 + lambda sum over lattice edges (x_i - x_j)^2
// (conjugate gradients on the normal equations, started from each texel's weighted mean of the
// pixels that see it), with only pixels whose whole filter window shows the surface, seen at least
// min_cos frontally, taken: the others hold background or a surface the model cannot place.
// A texel no such pixel sees is unobserved: it is left out of the solve (its value 0, never NaN),
// and a target pixel whose window reaches one takes the paper's blend instead (marked).

#include <cstdint>
#include <vector>

#include "mmt/ibr/render.h"

namespace mmt::ibr {

struct SuperResOptions {
  double texel_m = 0.0025;  // lattice spacing asked for on the rest surface, metres
  int supersample = 2;  // sub-pixels a pixel along each axis, in the solve and the render
  double psf_sigma_px = 0.5;  // the sources' and the target's point spread (Gaussian sigma, pixels)
  // lambda, relative to the texels' mean support. bench render (paper_area.yaml, subject 1): 0.05 /
  // 0.02 / 0.005 gave 34.86 / 35.95 / 36.42 dB; subject 2, held out, 36.50 / 37.21 at 0.02 / 0.005.
  double smoothness = 0.005;
  int iterations = 40;  // conjugate-gradient iterations
  double min_cos = 0.25;  // a source pixel whose surface is seen more obliquely is left out
  double min_support = 0.05;  // a texel with less than this sum of weights is unobserved
  int threads = 0;  // 0: every core

  void Check() const;  // throws mmt::Error naming the first setting out of range
};

struct SuperResStats {
  int lattice_n = 0;  // sub-triangles along each face edge
  int texels = 0, observed_texels = 0;
  int64_t pixels_used = 0;  // source pixels in the solve
  int iterations = 0;
  double rms_start = 0, rms_end = 0;  // RMS of A x - b over the pixels used (0-255), before and after
  double ms_setup = 0, ms_solve = 0;  // sampling the sources; the iterations
};

struct SuperResFrame {
  Image8 color;  // RGB
  Image8 fallback;  // 255 where the pixel took the paper's blend (an unobserved texel in its window)
  int fallback_pixels = 0;
  double ms = 0;
};

class SuperResTexture {
 public:
  // Solves the texture of `mesh` from every image of `sources` (posed by their part transforms).
  // It keeps a reference to the mesh, which must outlive it (a temporary is refused).
  SuperResTexture(const raster::SkinnedMesh& mesh, const SourceSet& sources, const SuperResOptions& options);
  SuperResTexture(raster::SkinnedMesh&&, const SourceSet&, const SuperResOptions&) = delete;

  // The mesh posed by `target` seen by `camera` through the sensor, over the background of
  // `render_options` (its image or colour); pixels off the body's reach and those marked take
  // `blend`'s colour (the paper's render of the same frame, with its shadow and holes filled).
  SuperResFrame Render(const capture::Camera& camera, const PartTransforms& target, const RenderedFrame& blend,
                       const RenderOptions& render_options) const;

  const SuperResStats& stats() const { return stats_; }
  int num_texels() const { return static_cast<int>(observed_.size()); }
  bool observed(int texel) const { return observed_[texel] != 0; }
  // The albedo (RGB, 0-255 scale) of texel t; 0 when unobserved.
  Eigen::Vector3f texel(int t) const { return Eigen::Vector3f(x_[3 * t], x_[3 * t + 1], x_[3 * t + 2]); }
  // The texels and weights of the surface point with barycentrics b on face f (rest mesh).
  void Lookup(int face, const Eigen::Vector3f& b, int texels[3], float weights[3]) const;

 private:
  const raster::SkinnedMesh& mesh_;
  SuperResOptions options_;
  int n_ = 1;
  std::vector<int32_t> lattice_;  // per face, (n + 1)(n + 2) / 2 texel ids, point (a, b) at a (n + 1) - a (a - 1) / 2 + b
  std::vector<float> x_;  // 3 per texel
  std::vector<uint8_t> observed_;
  std::vector<float> kernel_;  // the filter's taps along one axis ((2R + 1) F)
  int radius_ = 0;
  SuperResStats stats_;
};

}  // namespace mmt::ibr
