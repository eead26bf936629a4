#include <algorithm>
#include <cmath>
#include <limits>

#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/parallel.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::hull {
namespace {

bool Occ(const OccupancyGrid& g, int i, int j, int k) { return g.Inside(i, j, k) && g.Get(i, j, k); }

}  // namespace

std::vector<ImageF> SurfaceDepthMaps(const SurfaceCloud& s, double voxel, const std::vector<capture::Camera>& cameras) {
  std::vector<ImageF> maps(cameras.size());
  ParallelFor(static_cast<int>(cameras.size()), [&](int k) {
    const capture::Camera& cam = cameras[k];
    ImageF& z = maps[k];
    z = ImageF(cam.width, cam.height, 1, std::numeric_limits<float>::infinity());
    for (const Eigen::Vector3f& p : s.points) {
      Eigen::Vector2d px;
      double depth = 0;
      if (!cam.Project(p.cast<double>(), &px, &depth)) continue;
      // Splat the voxel over the pixels its cube covers.
      const int r = std::max(0, static_cast<int>(std::ceil(0.6 * cam.fx * voxel / depth)));
      const int cx = static_cast<int>(std::floor(px.x() + 0.5)), cy = static_cast<int>(std::floor(px.y() + 0.5));
      for (int y = std::max(0, cy - r); y <= std::min(cam.height - 1, cy + r); ++y) {
        for (int x = std::max(0, cx - r); x <= std::min(cam.width - 1, cx + r); ++x) {
          float& d = z.at(x, y);
          d = std::min(d, static_cast<float>(depth));
        }
      }
    }
  });
  return maps;
}

Eigen::Vector3d SurfaceCentroid(const SurfaceCloud& s) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : s.points) c += p.cast<double>();
  return s.points.empty() ? c : Eigen::Vector3d(c / static_cast<double>(s.points.size()));
}

SurfaceCloud ExtractSurface(const OccupancyGrid& g, const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& colors,
                            int threads, const std::vector<const Image8*>& masks, std::vector<ImageF>* depth_out) {
  if (!colors.empty() && colors.size() != cameras.size()) {
    throw Error("surface colours: " + std::to_string(cameras.size()) + " cameras but " + std::to_string(colors.size()) + " colour images");
  }
  if (!masks.empty() && masks.size() != colors.size()) {
    throw Error("surface colours: " + std::to_string(colors.size()) + " colour images but " + std::to_string(masks.size()) + " silhouettes");
  }
  for (size_t k = 0; k < colors.size(); ++k) {
    const capture::Camera& c = cameras[k];
    if (!colors[k] || colors[k]->width != c.width || colors[k]->height != c.height || colors[k]->channels != 3 ||
        (!masks.empty() && (!masks[k] || masks[k]->width != c.width || masks[k]->height != c.height))) {
      throw Error("surface colours: the images of camera " + c.name + " do not match its size (or the colour image is not RGB)");
    }
  }
  SurfaceCloud s;
  // Occupied voxels with an empty 6-neighbour, found a 64-voxel word at a time.
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const size_t n = g.Index(i, j, k);
        const uint64_t w = g.bits[n >> 6];
        if (w == 0) {
          i += 63 - static_cast<int>(n & 63);
          continue;
        }
        if (!((w >> (n & 63)) & 1)) continue;
        if (Occ(g, i - 1, j, k) && Occ(g, i + 1, j, k) && Occ(g, i, j - 1, k) && Occ(g, i, j + 1, k) && Occ(g, i, j, k - 1) && Occ(g, i, j, k + 1)) {
          continue;
        }
        s.voxels.emplace_back(i, j, k);
      }
    }
  }
  const size_t n = s.voxels.size();
  s.points.resize(n);
  s.normals.resize(n);
  s.colors.assign(n, Eigen::Matrix<uint8_t, 3, 1>(0, 0, 0));
  s.seen_by.assign(n, 0);
  ParallelFor(
      static_cast<int>(n),
      [&](int v) {
        const Eigen::Vector3i& c = s.voxels[v];
        s.points[v] = g.Center(c.x(), c.y(), c.z()).cast<float>();
        // Outward normal: towards the empty voxels of the 5x5x5 neighbourhood, weighted by 1/|d|.
        Eigen::Vector3f nrm = Eigen::Vector3f::Zero();
        for (int dz = -2; dz <= 2; ++dz) {
          for (int dy = -2; dy <= 2; ++dy) {
            for (int dx = -2; dx <= 2; ++dx) {
              if ((dx | dy | dz) == 0) continue;
              if (!Occ(g, c.x() + dx, c.y() + dy, c.z() + dz)) {
                const Eigen::Vector3f d(dx, dy, dz);
                nrm += d / d.squaredNorm();
              }
            }
          }
        }
        s.normals[v] = nrm.norm() > 0 ? nrm.normalized() : Eigen::Vector3f(0, 0, 1);
      },
      threads);

  std::vector<ImageF> own_depth;
  if (!colors.empty() || depth_out) own_depth = SurfaceDepthMaps(s, g.voxel, cameras);
  const std::vector<ImageF>& depth = own_depth;
  if (!colors.empty()) {
    ParallelFor(
        static_cast<int>(n),
        [&](int v) {
          Eigen::Vector3f sum = Eigen::Vector3f::Zero();
          int seen = 0;
          for (size_t k = 0; k < cameras.size(); ++k) {
            Eigen::Vector2d px;
            double z = 0;
            if (!cameras[k].Project(s.points[v].cast<double>(), &px, &z)) continue;
            const int x = static_cast<int>(std::floor(px.x() + 0.5)), y = static_cast<int>(std::floor(px.y() + 0.5));
            if (!depth[k].Contains(x, y) || z > depth[k].at(x, y) + 1.5 * g.voxel) continue;
            // Facing the camera.
            const Eigen::Vector3d view = (cameras[k].CenterInWorld() - s.points[v].cast<double>()).normalized();
            if (s.normals[v].cast<double>().dot(view) < 0.1) continue;
            int cx = x, cy = y;
            if (!masks.empty() && !masks[k]->at(x, y)) {
              // Near the rim the hull overhangs the silhouette: the nearest silhouette pixel of the
              // 3x3 around has the body's colour, the background does not.
              double best = 1e9;
              cx = -1;
              for (int dy = -1; dy <= 1; ++dy) {
                for (int dx = -1; dx <= 1; ++dx) {
                  const int qx = x + dx, qy = y + dy;
                  if (!masks[k]->Contains(qx, qy) || !masks[k]->at(qx, qy)) continue;
                  const double d2 = (Eigen::Vector2d(qx, qy) - px).squaredNorm();
                  if (d2 < best) {
                    best = d2;
                    cx = qx;
                    cy = qy;
                  }
                }
              }
              if (cx < 0) continue;
            }
            const Image8& img = *colors[k];
            sum += Eigen::Vector3f(img.at(cx, cy, 0), img.at(cx, cy, 1), img.at(cx, cy, 2));
            ++seen;
          }
          s.seen_by[v] = static_cast<uint8_t>(std::min(seen, 255));
          if (seen > 0) {
            const Eigen::Vector3f c = sum / static_cast<float>(seen);
            for (int ch = 0; ch < 3; ++ch) s.colors[v][ch] = static_cast<uint8_t>(std::clamp(c[ch] + 0.5f, 0.0f, 255.0f));
          }
        },
        threads);
  }
  if (depth_out) *depth_out = std::move(own_depth);
  CheckAllFinite(s.points, "hull", "surface point");  // a grid with a NaN origin or voxel would get this far
  CheckAllFinite(s.normals, "hull", "surface normal");
  return s;
}

}  // namespace mmt::hull
