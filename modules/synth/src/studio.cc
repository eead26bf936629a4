#include "mmt/synth/studio.h"

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

namespace mmt::synth {
namespace {

float Fract(float v) { return v - std::floor(v); }

float Hash2(int x, int y) {
  uint32_t h = static_cast<uint32_t>(x) * 374761393u + static_cast<uint32_t>(y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return static_cast<float>((h ^ (h >> 16)) & 0xffffffu) / static_cast<float>(0xffffff);
}

uint8_t ToByte(float v) { return static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); }

// Floor: 50 cm tiles with grout, each tile a slightly different grey.
Eigen::Vector3f FloorColor(const Studio& st, double x, double y) {
  const float u = static_cast<float>(x / 0.5), v = static_cast<float>(y / 0.5);
  const float fu = Fract(u), fv = Fract(v);
  if (fu < 0.02f || fv < 0.02f) return Eigen::Vector3f(0.30f, 0.30f, 0.31f);
  const float g = 0.50f + 0.06f * Hash2(static_cast<int>(std::floor(u)), static_cast<int>(std::floor(v)));
  if (st.textured) {
    // Tape marks and a rug near the capture area make the floor busy.
    if (std::abs(x) < 1.2 && std::abs(y - 1.6) < 0.5) return Eigen::Vector3f(0.55f, 0.25f, 0.20f) * (0.8f + 0.3f * Hash2(int(x * 40), int(y * 40)));
    if (std::abs(Fract(static_cast<float>((x + y) * 0.8)) - 0.5f) < 0.01f) return Eigen::Vector3f(0.85f, 0.75f, 0.15f);
  }
  return Eigen::Vector3f(g, g, g * 1.02f);
}

Eigen::Vector3f WallColor(const Studio& st, double along, double z, int wall) {
  // Panels 1.2 m wide, each its own shade, with a dark skirting board.
  if (z < 0.1) return Eigen::Vector3f(0.2f, 0.2f, 0.22f);
  const int panel = static_cast<int>(std::floor(along / 1.2));
  const float base = 0.62f + 0.08f * Hash2(panel, wall);
  Eigen::Vector3f c(base, base * 0.98f, base * 0.93f);
  if (st.textured) {
    // Posters and shelves: rectangles of strong colour.
    const float h = Hash2(panel * 7 + 3, wall * 13 + 1);
    const double pz0 = 0.9 + 0.6 * h, pz1 = pz0 + 0.5 + 0.4 * Hash2(panel, wall + 5);
    const double pa = Fract(static_cast<float>(along / 1.2));
    if (z > pz0 && z < pz1 && pa > 0.15 && pa < 0.85) {
      c = Eigen::Vector3f(Hash2(panel, wall * 3), Hash2(panel + 11, wall), Hash2(panel, wall + 17)) * 0.9f;
    }
  }
  return c;
}

// The light the subject sends towards sample (x, y) of `r`'s last draw, which saw `face` there: the
// albedo at its rest point, lit when `light` is given.
Eigen::Vector3f ShadeSample(const Subject& subject, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3f>* normals,
                            const SurfaceLight* light, const raster::Rasterizer& r, int face, double x, double y) {
  const Eigen::Vector3f b = r.Barycentric(face, x, y);
  const Eigen::Vector3i& t = subject.rest.faces[face];
  const Eigen::Vector3f rest = b[0] * subject.rest.vertices[t[0]] + b[1] * subject.rest.vertices[t[1]] + b[2] * subject.rest.vertices[t[2]];
  Eigen::Vector3f c = subject.Albedo(rest, subject.face_part[face]);
  if (light) {
    const Eigen::Vector3f world = b[0] * vertices[t[0]] + b[1] * vertices[t[1]] + b[2] * vertices[t[2]];
    const Eigen::Vector3f nrm = (b[0] * (*normals)[t[0]] + b[1] * (*normals)[t[1]] + b[2] * (*normals)[t[2]]).normalized();
    c *= light->At(world, nrm);
  }
  return c;
}

}  // namespace

Eigen::Vector3f StudioColor(const Studio& st, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = 1e30;
  Eigen::Vector3f color = st.backdrop;
  // Platform: top disc and side.
  if (st.platform) {
    const double h = st.platform_height_m;
    if (std::abs(d.z()) > 1e-12) {
      const double t = (h - o.z()) / d.z();
      if (t > 0) {
        const Eigen::Vector3d p = o + t * d;
        if ((p.head<2>() - st.platform_center).norm() <= st.platform_radius_m && t < best) {
          best = t;
          color = Eigen::Vector3f(0.34f, 0.34f, 0.36f);
        }
      }
    }
    // Side: |(o + t d)_xy - c| = r with 0 <= z <= h.
    const Eigen::Vector2d oc = o.head<2>() - st.platform_center, dd = d.head<2>();
    const double a = dd.squaredNorm(), b = 2 * oc.dot(dd), c = oc.squaredNorm() - st.platform_radius_m * st.platform_radius_m;
    const double disc = b * b - 4 * a * c;
    if (a > 1e-12 && disc >= 0) {
      const double t = (-b - std::sqrt(disc)) / (2 * a);
      const double z = o.z() + t * d.z();
      if (t > 0 && t < best && z >= 0 && z <= h) {
        best = t;
        color = Eigen::Vector3f(0.24f, 0.24f, 0.26f);
      }
    }
  }
  if (st.floor && d.z() < -1e-12) {
    const double t = -o.z() / d.z();
    const Eigen::Vector3d p = o + t * d;
    const bool inside = !st.walls || (std::abs(p.x()) <= st.room_half_size_m && std::abs(p.y()) <= st.room_half_size_m);
    if (t > 0 && t < best && inside) {
      best = t;
      color = FloorColor(st, p.x(), p.y());
    }
  }
  if (st.walls) {
    for (int axis = 0; axis < 2; ++axis) {
      for (double side : {-1.0, 1.0}) {
        if (std::abs(d[axis]) < 1e-12) continue;
        const double t = (side * st.room_half_size_m - o[axis]) / d[axis];
        if (t <= 0 || t >= best) continue;
        const Eigen::Vector3d p = o + t * d;
        if (p.z() < 0 || p.z() > st.wall_height_m || std::abs(p[1 - axis]) > st.room_half_size_m) continue;
        best = t;
        color = WallColor(st, p[1 - axis] + st.room_half_size_m, p.z(), axis * 2 + (side > 0));
      }
    }
  }
  return color;
}

std::vector<uint8_t> RenderStudio(const capture::Camera& cam, const Studio& studio, const Sensor& sensor, int threads) {
  sensor.Check();
  std::vector<uint8_t> plate(static_cast<size_t>(cam.width) * cam.height * 3);
  const auto& offsets = raster::SampleOffsets();
  if (sensor.model == Sensor::Model::kArea) {
    const std::vector<float> image = IntegrateImage(
        cam, sensor,
        [&](const Eigen::Vector2d& x) {
          const capture::Ray ray = cam.RayThrough(x);
          const Eigen::Vector3f c = StudioColor(studio, ray.origin, ray.direction);
          return Eigen::Vector4f(c.x(), c.y(), c.z(), 1.0f);
        },
        threads);
    for (size_t p = 0; p < plate.size() / 3; ++p)
      for (int k = 0; k < 3; ++k) plate[3 * p + k] = ToByte(image[4 * p + k]);
    return plate;
  }
  ParallelFor(
      cam.height,
      [&](int y) {
        for (int x = 0; x < cam.width; ++x) {
          Eigen::Vector3f c = Eigen::Vector3f::Zero();
          for (int s = 1; s <= raster::kColorSamples; ++s) {
            const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x + offsets[s].x(), y + offsets[s].y()));
            c += StudioColor(studio, ray.origin, ray.direction);
          }
          c /= static_cast<float>(raster::kColorSamples);
          uint8_t* px = &plate[(static_cast<size_t>(y) * cam.width + x) * 3];
          for (int k = 0; k < 3; ++k) px[k] = ToByte(c[k]);
        }
      },
      threads);
  return plate;
}

ViewRenderer::ViewRenderer(const capture::Camera& camera, const Studio& studio, const Sensor& sensor, int threads)
    : camera_(camera), sensor_(sensor), plate_(RenderStudio(camera, studio, sensor, threads)) {
  raster_.Reset(camera.width, camera.height);
}

void ViewRenderer::AreaColor(const Subject& subject, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3f>* normals,
                             const SurfaceLight* light, const std::vector<uint8_t>& background, ViewImages* out) {
  const int W = camera_.width, H = camera_.height;
  SensorFilter filter(camera_, sensor_);
  const int F = filter.supersample(), R = filter.radius();
  // Where the subject can change a pixel: its projected box (from the pixel-centre draw of Render)
  // grown by the filter's reach; elsewhere the image is the background as it is. A vertex behind
  // the camera makes it the whole image.
  double u0 = 1e300, v0 = 1e300, u1 = -1e300, v1 = -1e300;
  bool behind = false;
  for (const Eigen::Vector3d& p : raster_.projected()) {
    if (p.z() <= 0) {
      behind = true;
      break;
    }
    u0 = std::min(u0, p.x()), u1 = std::max(u1, p.x()), v0 = std::min(v0, p.y()), v1 = std::max(v1, p.y());
  }
  int x0 = 0, x1 = W, y_lo = 0, y_hi = H;
  if (!behind) {
    x0 = static_cast<int>(std::max(0.0, std::floor(u0) - R - 1));
    x1 = static_cast<int>(std::min<double>(W, std::ceil(u1) + R + 2));
    y_lo = static_cast<int>(std::max(0.0, std::floor(v0) - R - 1));
    y_hi = static_cast<int>(std::min<double>(H, std::ceil(v1) + R + 2));
  }
  for (size_t i = 0; i < out->color.size(); ++i) out->color[i] = background[i];
  if (x1 <= x0 || y_hi <= y_lo) return;
  const int fw = filter.fine_width(), fh = filter.fine_height();
  if (fine_raster_.width() != fw || fine_raster_.height() != fh) fine_raster_.Reset(fw, fh);
  fine_.resize(static_cast<size_t>(fw) * fh * 4);
  std::vector<float> rows(static_cast<size_t>(W) * SensorFilter::kStripRows * 4);
  const auto& offsets = raster::SampleOffsets();
  // The sub-pixel columns pixels [x0, x1) read: those of pixels x0 - R to x1 + R.
  const int i0 = x0 * F, i1 = std::min(fw, (x1 + 2 * R) * F);
  for (int y0 = 0; y0 < H; y0 += SensorFilter::kStripRows) {
    const int n = std::min(SensorFilter::kStripRows, H - y0);
    if (y0 + n <= y_lo || y0 >= y_hi) continue;
    const capture::Camera sc = filter.StripCamera(y0);
    fine_raster_.Clear();
    fine_raster_.Draw(sc, vertices, subject.rest.faces, true);
    for (int y = 0; y < fh; ++y)
      for (int x = i0; x < i1; ++x) {
        const int p = y * fw + x;
        float* f = &fine_[static_cast<size_t>(p) * 4];
        f[0] = f[1] = f[2] = f[3] = 0.0f;
        for (int s = 1; s <= raster::kColorSamples; ++s) {
          const int face = fine_raster_.Face(p, s);
          if (face < 0) continue;
          const Eigen::Vector3f c = ShadeSample(subject, vertices, normals, light, fine_raster_, face, x + offsets[s].x(), y + offsets[s].y());
          for (int k = 0; k < 3; ++k) f[k] += c[k];
          f[3] += 1.0f;
        }
        for (int k = 0; k < 4; ++k) f[k] /= raster::kColorSamples;
      }
    filter.Apply(fine_, n, x0, x1, rows.data());
    // Premultiplied subject over the background, which went through the same sensor.
    for (int y = 0; y < n; ++y)
      for (int x = x0; x < x1; ++x) {
        const float* r = &rows[(static_cast<size_t>(y) * W + x) * 4];
        const size_t q = (static_cast<size_t>(y0 + y) * W + x) * 3;
        for (int k = 0; k < 3; ++k) out->color[q + k] = ToByte(r[k] + (1.0f - r[3]) * background[q + k] / 255.0f);
      }
  }
}

void ViewRenderer::Render(const Subject& subject, const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3f>* normals,
                          const SurfaceLight* light, const std::vector<uint8_t>* background, ViewImages* out) {
  if (vertices.size() != subject.rest.vertices.size()) throw Error("ViewRenderer: posed vertices do not match the subject");
  if (light && !normals) throw Error("ViewRenderer: lighting needs normals");
  const int w = camera_.width, h = camera_.height;
  const size_t n = static_cast<size_t>(w) * h;
  out->width = w;
  out->height = h;
  out->color.resize(n * 3);
  out->mask.assign(n, 0);
  out->depth.assign(n, 0.0f);
  out->label.assign(n, 0);
  const std::vector<uint8_t>& bg = background ? *background : plate_;
  raster_.Clear();
  raster_.Draw(camera_, vertices, subject.rest.faces, true);
  const auto& offsets = raster::SampleOffsets();
  const bool area = sensor_.model == Sensor::Model::kArea;
  for (size_t p = 0; p < n; ++p) {
    const int x = static_cast<int>(p % w), y = static_cast<int>(p / w);
    const int f0 = raster_.Face(static_cast<int>(p), 0);
    if (f0 >= 0) {
      out->mask[p] = 255;
      out->label[p] = static_cast<uint8_t>(subject.face_part[f0] + 1);
      out->depth[p] = raster_.Depth(static_cast<int>(p), 0);
    }
    if (area) continue;  // the colour comes from the sub-pixels below
    bool any = f0 >= 0;
    for (int s = 1; s <= raster::kColorSamples && !any; ++s) any = raster_.Face(static_cast<int>(p), s) >= 0;
    uint8_t* px = &out->color[p * 3];
    const uint8_t* bp = &bg[p * 3];
    if (!any) {
      px[0] = bp[0];
      px[1] = bp[1];
      px[2] = bp[2];
      continue;
    }
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int s = 1; s <= raster::kColorSamples; ++s) {
      const int f = raster_.Face(static_cast<int>(p), s);
      if (f < 0) {
        sum += Eigen::Vector3f(bp[0], bp[1], bp[2]) / 255.0f;
        continue;
      }
      sum += ShadeSample(subject, vertices, normals, light, raster_, f, x + offsets[s].x(), y + offsets[s].y());
    }
    sum /= static_cast<float>(raster::kColorSamples);
    for (int k = 0; k < 3; ++k) px[k] = ToByte(sum[k]);
  }
  if (area) AreaColor(subject, vertices, normals, light, bg, out);
}

}  // namespace mmt::synth
