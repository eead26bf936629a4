#include "mmt/raster/rasterizer.h"

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"

namespace mmt::raster {
namespace {

constexpr int64_t kOne = int64_t{1} << kSubpixelBits;

// Sample offsets in fixed point (multiples of 1/8 pixel, exact at 1/1024).
constexpr std::array<std::array<int64_t, 2>, kSamples> kOffsetsFixed = {{
    {0, 0},
    {kOne / 8, -3 * kOne / 8},
    {3 * kOne / 8, kOne / 8},
    {-kOne / 8, 3 * kOne / 8},
    {-3 * kOne / 8, -kOne / 8},
}};

struct Edge {
  int64_t a, b, c;  // E(x, y) = a x + b y + c, in fixed point; inside when E > 0, or E == 0 on a top-left edge
  bool top_left;
  int64_t At(int64_t x, int64_t y) const { return a * x + b * y + c; }
};

// Edge from p to q of a triangle that is clockwise on screen (y down):
// E = (qx - px)(y - py) - (qy - py)(x - px).
Edge MakeEdge(int64_t px, int64_t py, int64_t qx, int64_t qy) {
  Edge e;
  e.a = -(qy - py);
  e.b = qx - px;
  e.c = -(e.a * px + e.b * py);
  // Top edge: horizontal, going right; left edge: going up (y decreasing).
  e.top_left = (qy == py && qx > px) || (qy < py);
  return e;
}

}  // namespace

double PixelResponse(double u, double sigma) {
  if (sigma <= 0) return std::abs(u) < 0.5 ? 1.0 : 0.0;
  const double s = std::sqrt(2.0) * sigma;
  return 0.5 * (std::erf((u + 0.5) / s) - std::erf((u - 0.5) / s));
}

const std::array<Eigen::Vector2d, kSamples>& SampleOffsets() {
  static const std::array<Eigen::Vector2d, kSamples> offsets = [] {
    std::array<Eigen::Vector2d, kSamples> o;
    for (int s = 0; s < kSamples; ++s) {
      o[s] = Eigen::Vector2d(static_cast<double>(kOffsetsFixed[s][0]) / kOne, static_cast<double>(kOffsetsFixed[s][1]) / kOne);
    }
    return o;
  }();
  return offsets;
}

void Rasterizer::Reset(int width, int height) {
  if (width < 1 || height < 1) throw Error("Rasterizer: image size must be positive");
  width_ = width;
  height_ = height;
  face_.assign(static_cast<size_t>(width) * height * kSamples, -1);
  inv_depth_.assign(face_.size(), 0.0f);
  dirty_y0_ = height;
  dirty_y1_ = -1;
}

void Rasterizer::Clear() {
  if (dirty_y1_ < dirty_y0_) return;
  const size_t a = static_cast<size_t>(dirty_y0_) * width_ * kSamples, b = static_cast<size_t>(dirty_y1_ + 1) * width_ * kSamples;
  std::fill(face_.begin() + a, face_.begin() + b, -1);
  std::fill(inv_depth_.begin() + a, inv_depth_.begin() + b, 0.0f);
  dirty_y0_ = height_;
  dirty_y1_ = -1;
}

RasterStats Rasterizer::Draw(const capture::Camera& camera, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                             bool cull_back_faces, int face_offset) {
  if (camera.width != width_ || camera.height != height_) throw Error("Rasterizer: camera size differs from the buffers");
  RasterStats stats;
  faces_ = &faces;
  face_offset_ = face_offset;
  projected_.resize(vertices.size());
  const Eigen::Matrix3d r = camera.cam_from_world.rotation;
  const Eigen::Vector3d t = camera.cam_from_world.translation;
  const bool distorted = camera.HasDistortion();
  for (size_t v = 0; v < vertices.size(); ++v) {
    const Eigen::Vector3d p = r * vertices[v].cast<double>() + t;
    if (!(p.z() > kNear)) {
      projected_[v] = Eigen::Vector3d(0, 0, -1);
      continue;
    }
    const double iz = 1.0 / p.z();
    double xn = p.x() * iz, yn = p.y() * iz;
    if (distorted) {
      const Eigen::Vector2d d = camera.Distort(Eigen::Vector2d(xn, yn));
      xn = d.x();
      yn = d.y();
    }
    projected_[v] = Eigen::Vector3d(camera.fx * xn + camera.skew * yn + camera.cx, camera.fy * yn + camera.cy, iz);
  }

  const double max_coord = 1e6;  // pixels; beyond this a vertex is treated as clipped
  for (size_t f = 0; f < faces.size(); ++f) {
    const Eigen::Vector3i& tri = faces[f];
    const Eigen::Vector3d* p[3] = {&projected_[tri[0]], &projected_[tri[1]], &projected_[tri[2]]};
    if ((*p[0]).z() <= 0 || (*p[1]).z() <= 0 || (*p[2]).z() <= 0 || std::abs((*p[0]).x()) > max_coord || std::abs((*p[1]).x()) > max_coord ||
        std::abs((*p[2]).x()) > max_coord || std::abs((*p[0]).y()) > max_coord || std::abs((*p[1]).y()) > max_coord ||
        std::abs((*p[2]).y()) > max_coord) {
      ++stats.faces_clipped;
      continue;
    }
    int64_t X[3], Y[3];
    for (int k = 0; k < 3; ++k) {
      X[k] = static_cast<int64_t>(std::lrint((*p[k]).x() * kOne));
      Y[k] = static_cast<int64_t>(std::lrint((*p[k]).y() * kOne));
    }
    // Twice the signed area on screen (y down): front faces (counter-clockwise seen from outside
    // in a right-handed camera frame) come out negative.
    const int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    if (area == 0 || (cull_back_faces && area > 0)) {
      ++stats.faces_culled;
      continue;
    }
    int order[3] = {0, 1, 2};
    if (area < 0) std::swap(order[1], order[2]);  // make it clockwise on screen: positive area
    const int i0 = order[0], i1 = order[1], i2 = order[2];
    const int64_t area_pos = std::abs(area);
    const Edge e0 = MakeEdge(X[i1], Y[i1], X[i2], Y[i2]);  // weight of vertex i0
    const Edge e1 = MakeEdge(X[i2], Y[i2], X[i0], Y[i0]);  // weight of vertex i1
    const Edge e2 = MakeEdge(X[i0], Y[i0], X[i1], Y[i1]);  // weight of vertex i2
    const double iz0 = (*p[i0]).z() / static_cast<double>(area_pos), iz1 = (*p[i1]).z() / static_cast<double>(area_pos),
                 iz2 = (*p[i2]).z() / static_cast<double>(area_pos);

    // Pixels whose samples (within 3/8 pixel of the centre) can fall inside.
    const int64_t min_x = std::min({X[0], X[1], X[2]}), max_x = std::max({X[0], X[1], X[2]});
    const int64_t min_y = std::min({Y[0], Y[1], Y[2]}), max_y = std::max({Y[0], Y[1], Y[2]});
    const int64_t reach = 3 * kOne / 8;
    const int x0 = static_cast<int>(std::max<int64_t>(0, (min_x - reach + kOne - 1) >> kSubpixelBits));
    const int x1 = static_cast<int>(std::min<int64_t>(width_ - 1, (max_x + reach) >> kSubpixelBits));
    const int y0 = static_cast<int>(std::max<int64_t>(0, (min_y - reach + kOne - 1) >> kSubpixelBits));
    const int y1 = static_cast<int>(std::min<int64_t>(height_ - 1, (max_y + reach) >> kSubpixelBits));
    if (x0 > x1 || y0 > y1) {
      ++stats.faces_drawn;
      continue;
    }
    const int32_t id = static_cast<int32_t>(f) + face_offset;
    dirty_y0_ = std::min(dirty_y0_, y0);
    dirty_y1_ = std::max(dirty_y1_, y1);
    // Edge values at each sample relative to the pixel centre: E(centre + o) = E(centre) + a ox + b oy.
    int64_t o0[kSamples], o1[kSamples], o2[kSamples];
    for (int s = 0; s < kSamples; ++s) {
      o0[s] = e0.a * kOffsetsFixed[s][0] + e0.b * kOffsetsFixed[s][1];
      o1[s] = e1.a * kOffsetsFixed[s][0] + e1.b * kOffsetsFixed[s][1];
      o2[s] = e2.a * kOffsetsFixed[s][0] + e2.b * kOffsetsFixed[s][1];
    }
    // A value is inside when > 0, or == 0 on a top-left edge: compare against -1 or 0.
    const int64_t t0 = e0.top_left ? -1 : 0, t1 = e1.top_left ? -1 : 0, t2 = e2.top_left ? -1 : 0;
    const int64_t d0 = e0.a * kOne, d1 = e1.a * kOne, d2 = e2.a * kOne;
    for (int y = y0; y <= y1; ++y) {
      const int64_t cy = static_cast<int64_t>(y) << kSubpixelBits, cx = static_cast<int64_t>(x0) << kSubpixelBits;
      int64_t w0 = e0.At(cx, cy), w1 = e1.At(cx, cy), w2 = e2.At(cx, cy);
      size_t idx = (static_cast<size_t>(y) * width_ + x0) * kSamples;
      for (int x = x0; x <= x1; ++x, w0 += d0, w1 += d1, w2 += d2, idx += kSamples) {
        for (int s = 0; s < kSamples; ++s) {
          if (w0 + o0[s] > t0 && w1 + o1[s] > t1 && w2 + o2[s] > t2) {
            const float iz = static_cast<float>((w0 + o0[s]) * iz0 + (w1 + o1[s]) * iz1 + (w2 + o2[s]) * iz2);
            if (iz > inv_depth_[idx + s]) {
              inv_depth_[idx + s] = iz;
              face_[idx + s] = id;
            }
          }
        }
      }
    }
    ++stats.faces_drawn;
  }
  return stats;
}

Eigen::Vector3f Rasterizer::Barycentric(int face, double x, double y) const {
  const Eigen::Vector3i& tri = (*faces_)[face - face_offset_];
  const Eigen::Vector3d& a = projected_[tri[0]];
  const Eigen::Vector3d& b = projected_[tri[1]];
  const Eigen::Vector3d& c = projected_[tri[2]];
  const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
  if (det == 0) return Eigen::Vector3f(1.0f / 3, 1.0f / 3, 1.0f / 3);
  const double l1 = ((x - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (y - a.y())) / det;
  const double l2 = ((b.x() - a.x()) * (y - a.y()) - (x - a.x()) * (b.y() - a.y())) / det;
  const double l0 = 1.0 - l1 - l2;
  // Screen-space weights to surface weights: divide by z (multiply by 1/z) and renormalise.
  const double q0 = l0 * a.z(), q1 = l1 * b.z(), q2 = l2 * c.z();
  const double s = q0 + q1 + q2;
  if (s == 0) return Eigen::Vector3f(static_cast<float>(l0), static_cast<float>(l1), static_cast<float>(l2));
  return Eigen::Vector3f(static_cast<float>(q0 / s), static_cast<float>(q1 / s), static_cast<float>(q2 / s));
}

}  // namespace mmt::raster
