#include "mmt/hull/csp.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/timer.h"
#include "mmt/hull/coverage.h"

namespace mmt::hull {
namespace {

Eigen::Vector3f Bilinear(const Image8& img, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const double fx = u - x0, fy = v - y0;
  Eigen::Vector3f out = Eigen::Vector3f::Zero();
  for (int dy = 0; dy <= 1; ++dy) {
    for (int dx = 0; dx <= 1; ++dx) {
      const int x = std::clamp(x0 + dx, 0, img.width - 1), y = std::clamp(y0 + dy, 0, img.height - 1);
      const float w = static_cast<float>((dx ? fx : 1 - fx) * (dy ? fy : 1 - fy));
      out += w * Eigen::Vector3f(img.at(x, y, 0), img.at(x, y, 1), img.at(x, y, 2));
    }
  }
  return out;
}

}  // namespace

std::vector<Csp> ComputeCsps(const std::vector<capture::Camera>& cameras, const std::vector<const Image8*>& masks,
                             const std::vector<const Image8*>& colors, const OccupancyGrid& hull, const CspOptions& o, CspStats* stats,
                             const std::vector<ImageF>* hull_depth) {
  Timer timer;
  const int K = static_cast<int>(cameras.size());
  if (static_cast<int>(masks.size()) != K || static_cast<int>(colors.size()) != K) {
    throw Error("CSPs: " + std::to_string(K) + " cameras but " + std::to_string(masks.size()) + " masks and " + std::to_string(colors.size()) +
                " colour images");
  }
  for (int k = 0; k < K; ++k) {
    if (!masks[k] || !colors[k] || masks[k]->width != cameras[k].width || masks[k]->height != cameras[k].height ||
        colors[k]->width != cameras[k].width || colors[k]->height != cameras[k].height || colors[k]->channels != 3) {
      throw Error("CSPs: the images of camera " + cameras[k].name + " do not match its size (or the colour image is not RGB)");
    }
  }
  if (hull_depth && static_cast<int>(hull_depth->size()) != K) throw Error("CSPs: one hull depth map per camera");
  if (o.pixel_stride < 1 || !(o.coarse_step_m > 0) || !(o.fine_step_m > 0)) throw Error("CSPs: strides and steps must be positive");
  // The ray range: the box of occupied voxels, a voxel wider.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = Eigen::Vector3d::Constant(-1e300);
  for (int k = 0; k < hull.nz; ++k) {
    for (int j = 0; j < hull.ny; ++j) {
      for (int i = 0; i < hull.nx; ++i) {
        if (!hull.Get(i, j, k)) continue;
        lo = lo.cwiseMin(hull.Center(i, j, k));
        hi = hi.cwiseMax(hull.Center(i, j, k));
      }
    }
  }
  std::vector<Csp> out;
  if (lo.x() > hi.x()) {
    if (stats) stats->ms = timer.ElapsedMs();
    return out;
  }
  lo -= Eigen::Vector3d::Constant(hull.voxel);
  hi += Eigen::Vector3d::Constant(hull.voxel);
  std::vector<ImageF> own_depth;
  if (!hull_depth) own_depth = SurfaceDepthMaps(ExtractSurface(hull, {}, {}, o.threads), hull.voxel, cameras);
  const std::vector<ImageF>& depth = hull_depth ? *hull_depth : own_depth;
  const double tol = o.visibility_tolerance_m > 0 ? o.visibility_tolerance_m : 1.5 * hull.voxel;

  std::vector<SilhouetteProbe> probes;
  for (int j = 0; j < K; ++j) probes.emplace_back(cameras[j], *masks[j], o.test);
  std::mutex m;
  std::atomic<int> boundary{0}, edges{0};
  ParallelFor(
      K,
      [&](int k) {
        const capture::Camera& cam = cameras[k];
        const Image8& mask = *masks[k];
        std::vector<Csp> local;
        int counter = 0;
        for (int y = 0; y < mask.height; ++y) {
          for (int x = 0; x < mask.width; ++x) {
            if (!mask.at(x, y)) continue;
            const bool edge = x == 0 || y == 0 || x + 1 == mask.width || y + 1 == mask.height || !mask.at(x - 1, y) || !mask.at(x + 1, y) ||
                              !mask.at(x, y - 1) || !mask.at(x, y + 1);
            if (!edge) continue;
            ++boundary;
            if (counter++ % o.pixel_stride) continue;
            const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
            double t0, t1;
            if (!ClipRayToBox(ray.origin, ray.direction, lo, hi, &t0, &t1)) continue;
            auto inside_others = [&](double t) {
              const Eigen::Vector3d p = ray.origin + t * ray.direction;
              for (int j = 0; j < K; ++j) {
                if (j != k && !probes[j].Inside(p)) return false;
              }
              return true;
            };
            // Intervals of the bounding edge: coarse march, ends refined by bisection.
            std::vector<std::pair<double, double>> intervals;
            bool prev = false;
            double start = 0;
            const int steps = static_cast<int>(std::ceil((t1 - t0) / o.coarse_step_m));
            for (int s = 0; s <= steps; ++s) {
              const double t = std::min(t1, t0 + s * o.coarse_step_m);
              const bool in = inside_others(t);
              if (in && !prev) {
                double a = std::max(t0, t - o.coarse_step_m), b = t;
                if (s > 0) {
                  while (b - a > 0.25 * o.fine_step_m) {
                    const double c = 0.5 * (a + b);
                    (inside_others(c) ? b : a) = c;
                  }
                }
                start = b;
              }
              if (!in && prev) {
                double a = t - o.coarse_step_m, b = t;
                while (b - a > 0.25 * o.fine_step_m) {
                  const double c = 0.5 * (a + b);
                  (inside_others(c) ? a : b) = c;
                }
                intervals.emplace_back(start, a);
              }
              prev = in;
            }
            if (prev) intervals.emplace_back(start, t1);
            if (intervals.empty()) continue;
            ++edges;
            double length = 0;
            for (const auto& [a, b] : intervals) length += b - a;
            // Photo-consistency along the edge, at most 64 samples.
            const double step = std::max(o.fine_step_m, length / 64.0);
            Csp best;
            double best_var = std::numeric_limits<double>::infinity();
            for (const auto& [a, b] : intervals) {
              for (double t = a; t <= b + 1e-12; t += step) {
                const Eigen::Vector3d p = ray.origin + t * ray.direction;
                Eigen::Vector3f sum = Eigen::Vector3f::Zero(), sum2 = Eigen::Vector3f::Zero();
                int views = 0;
                for (int j = 0; j < K; ++j) {
                  if (j == k) continue;  // the boundary pixel itself mixes subject and background
                  Eigen::Vector2d px;
                  double z = 0;
                  if (!cameras[j].Project(p, &px, &z)) continue;
                  const int xi = static_cast<int>(std::floor(px.x() + 0.5)), yi = static_cast<int>(std::floor(px.y() + 0.5));
                  if (!depth[j].Contains(xi, yi) || z > depth[j].at(xi, yi) + tol) continue;
                  const Eigen::Vector3f c = Bilinear(*colors[j], px.x(), px.y());
                  sum += c;
                  sum2 += c.cwiseProduct(c);
                  ++views;
                }
                if (views < o.min_views) continue;
                const Eigen::Vector3f mean = sum / static_cast<float>(views);
                const double var = ((sum2 / static_cast<float>(views)) - mean.cwiseProduct(mean)).sum() / 3.0;
                if (var < best_var) {
                  best_var = var;
                  best.point = p.cast<float>();
                  for (int ch = 0; ch < 3; ++ch) best.color[ch] = static_cast<uint8_t>(std::clamp(mean[ch] + 0.5f, 0.0f, 255.0f));
                  best.views = static_cast<uint8_t>(views);
                }
              }
            }
            if (!std::isfinite(best_var)) continue;
            best.camera = k;
            best.pixel = Eigen::Vector2f(static_cast<float>(x), static_cast<float>(y));
            best.variance = static_cast<float>(std::max(0.0, best_var));
            best.edge_length = static_cast<float>(length);
            local.push_back(best);
          }
        }
        std::lock_guard lock(m);
        out.insert(out.end(), local.begin(), local.end());
      },
      o.threads);
  // Deterministic order whatever the thread timing.
  std::sort(out.begin(), out.end(), [](const Csp& a, const Csp& b) {
    return a.camera != b.camera ? a.camera < b.camera : (a.pixel.y() != b.pixel.y() ? a.pixel.y() < b.pixel.y() : a.pixel.x() < b.pixel.x());
  });
  if (stats) {
    stats->boundary_pixels = boundary;
    stats->bounding_edges = edges;
    stats->csps = static_cast<int>(out.size());
    stats->ms = timer.ElapsedMs();
  }
  return out;
}

}  // namespace mmt::hull
