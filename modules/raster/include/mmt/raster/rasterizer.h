#pragma once
// A CPU z-buffer rasteriser for the synthetic world and the renderers.
//
// Vertices are projected through the full camera model (lens distortion included), snapped to
// 1/1024 pixel and rasterised with integer edge functions and the top-left fill rule, so triangles
// that share an edge never cover a sample twice nor leave a gap. Each pixel has five visibility
// samples: sample 0 at the pixel centre decides silhouettes, depth and labels - a mask is exactly
// the set of pixel centres the projected surface covers - and samples 1-4, a rotated grid at
// (+-1/8, +-3/8) pixel, are averaged for anti-aliased colour. Depth is tested on 1/z, which is
// linear in the image.
//
// With lens distortion a triangle's edges are drawn straight between its distorted vertices; for
// triangles of a pixel or two, as the synthetic subjects have, the difference is far below a pixel.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "mmt/capture/camera.h"

namespace mmt::raster {

inline constexpr int kSubpixelBits = 10;
inline constexpr int kSamples = 5;
inline constexpr int kColorSamples = 4;  // samples 1..4

// Offsets of the samples from the pixel centre, pixels.
const std::array<Eigen::Vector2d, kSamples>& SampleOffsets();

// A camera pixel's response along one axis to light at offset u (pixels) from its centre: its box
// convolved with a Gaussian point spread of sigma pixels, Phi((u + 1/2) / sigma) - Phi((u - 1/2) /
// sigma); the box alone (1 inside, 0 outside) for sigma 0. The synthetic area sensor and the
// renderer's silhouette both filter with it.
double PixelResponse(double u, double sigma);

struct RasterStats {
  int faces_drawn = 0;
  int faces_culled = 0;  // back-facing or degenerate
  int faces_clipped = 0;  // a vertex behind the near plane (skipped)
};

class Rasterizer {
 public:
  static constexpr float kNear = 1e-3f;  // metres in front of the camera

  // Sizes the buffers and clears them.
  void Reset(int width, int height);
  // Clears depth and faces, keeping the size (only the rows drawn since the last clear).
  void Clear();

  // Projects `vertices` (world frame) through `camera` and draws `faces` with the depth test.
  // Face indices recorded in the buffers are positions in `faces` plus `face_offset`, so several
  // meshes can share one buffer. Back faces (clockwise on screen) are skipped when asked.
  RasterStats Draw(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                   bool cull_back_faces = true, int face_offset = 0);

  int width() const { return width_; }
  int height() const { return height_; }
  // Face covering sample s of pixel p (= y * width + x), or -1.
  int32_t Face(int pixel, int sample) const { return face_[static_cast<size_t>(pixel) * kSamples + sample]; }
  // Camera z (metres) of that sample, +inf when empty.
  float Depth(int pixel, int sample) const {
    const float iz = inv_depth_[static_cast<size_t>(pixel) * kSamples + sample];
    return iz > 0 ? 1.0f / iz : std::numeric_limits<float>::infinity();
  }

  // Perspective-correct barycentric coordinates, on face f of the last Draw call of its mesh, of the
  // surface point seen at image point (x, y), pixels. The point's world position is the same
  // combination of the face's world vertices.
  Eigen::Vector3f Barycentric(int face, double x, double y) const;
  // The projected vertices of the last Draw: (u, v, 1/z) per vertex (1/z <= 0 when behind).
  const std::vector<Eigen::Vector3d>& projected() const { return projected_; }
  const std::vector<Eigen::Vector3i>& last_faces() const { return *faces_; }
  int last_face_offset() const { return face_offset_; }

 private:
  int width_ = 0, height_ = 0;
  // Rows touched since the last Clear (so clearing costs what drawing covered, not the image).
  int dirty_y0_ = 0, dirty_y1_ = -1;
  std::vector<int32_t> face_;
  std::vector<float> inv_depth_;
  std::vector<Eigen::Vector3d> projected_;
  const std::vector<Eigen::Vector3i>* faces_ = nullptr;
  int face_offset_ = 0;
};

}  // namespace mmt::raster
