// Voxelising a closed mesh and measuring the distance between two surfaces.

#include <algorithm>
#include <cmath>

#include "mmt/align/nearest.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/mesh/surface.h"

namespace mmt::mesh {

hull::OccupancyGrid VoxelizeMesh(const raster::TriangleMesh& mesh, double voxel, int margin) {
  if (mesh.faces.empty()) throw Error("voxelize: the mesh has no faces");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& v : mesh.vertices) {
    lo = lo.cwiseMin(v.cast<double>());
    hi = hi.cwiseMax(v.cast<double>());
  }
  const Eigen::Vector3d origin = lo - margin * voxel * Eigen::Vector3d::Ones();
  const Eigen::Vector3i n = (((hi - lo) / voxel).array().ceil().cast<int>() + 2 * margin + 1).matrix();
  hull::OccupancyGrid g(origin, voxel, n.x(), n.y(), n.z());
  std::vector<std::vector<double>> crossings(static_cast<size_t>(n.x()) * n.y());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(), c = mesh.vertices[f[2]].cast<double>();
    const double x0 = std::min({a.x(), b.x(), c.x()}), x1 = std::max({a.x(), b.x(), c.x()});
    const double y0 = std::min({a.y(), b.y(), c.y()}), y1 = std::max({a.y(), b.y(), c.y()});
    const int i0 = std::max(0, static_cast<int>(std::ceil((x0 - origin.x()) / voxel - 0.5)));
    const int i1 = std::min(n.x() - 1, static_cast<int>(std::floor((x1 - origin.x()) / voxel - 0.5)));
    const int j0 = std::max(0, static_cast<int>(std::ceil((y0 - origin.y()) / voxel - 0.5)));
    const int j1 = std::min(n.y() - 1, static_cast<int>(std::floor((y1 - origin.y()) / voxel - 0.5)));
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-300) continue;  // edge-on in z
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) {
        // Column centres nudged by a tiny irrational offset so no column passes through an edge.
        const double px = origin.x() + (i + 0.5) * voxel + 1.234567e-7, py = origin.y() + (j + 0.5) * voxel + 2.345678e-7;
        const double u = ((px - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (py - a.y())) / det;
        const double v = ((b.x() - a.x()) * (py - a.y()) - (px - a.x()) * (b.y() - a.y())) / det;
        if (u < 0 || v < 0 || u + v > 1) continue;
        crossings[static_cast<size_t>(j) * n.x() + i].push_back(a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()));
      }
    }
  }
  for (int j = 0; j < n.y(); ++j) {
    for (int i = 0; i < n.x(); ++i) {
      auto& z = crossings[static_cast<size_t>(j) * n.x() + i];
      std::sort(z.begin(), z.end());
      for (size_t k = 0; k + 1 < z.size(); k += 2) {
        const int k0 = std::max(0, static_cast<int>(std::ceil((z[k] - origin.z()) / voxel - 0.5)));
        const int k1 = std::min(n.z() - 1, static_cast<int>(std::floor((z[k + 1] - origin.z()) / voxel - 0.5)));
        for (int kk = k0; kk <= k1; ++kk) g.Set(i, j, kk);
      }
    }
  }
  return g;
}

namespace {

double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson, Real-Time Collision Detection, 5.1.5: the closest point by Voronoi regions.
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Each vertex of `from` to the triangles of `to` near it; the vertices split over both cores.
void OneWay(const raster::TriangleMesh& from, const raster::TriangleMesh& to, double* sum, double* mx, Eigen::Vector3f* at) {
  std::vector<std::vector<int>> faces_of(to.vertices.size());
  for (size_t f = 0; f < to.faces.size(); ++f)
    for (int k = 0; k < 3; ++k) faces_of[to.faces[f][k]].push_back(static_cast<int>(f));
  align::NearestIndex index(to.vertices);
  // The closest surface point lies on a triangle with a vertex within (nearest vertex's distance +
  // the longest edge): the triangles around those vertices are enough.
  double longest = 0;
  for (const auto& t : to.faces)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, static_cast<double>((to.vertices[t[k]] - to.vertices[t[(k + 1) % 3]]).norm()));
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(from.vertices, &nn, &d2);
  std::vector<double> dist(from.vertices.size());
  constexpr int kChunk = 1024;
  ParallelFor(static_cast<int>((from.vertices.size() + kChunk - 1) / kChunk), [&](int chunk) {
    const size_t end = std::min(from.vertices.size(), static_cast<size_t>(chunk + 1) * kChunk);
    for (size_t v = static_cast<size_t>(chunk) * kChunk; v < end; ++v) {
      const Eigen::Vector3d p = from.vertices[v].cast<double>();
      double best = std::sqrt(d2[v]);
      const auto near = index.Within({from.vertices[v]}, best + longest + 1e-6).front();
      for (int u : near) {
        for (int f : faces_of[u]) {
          const auto& t = to.faces[f];
          best = std::min(
              best, PointTriangleDistance(p, to.vertices[t[0]].cast<double>(), to.vertices[t[1]].cast<double>(), to.vertices[t[2]].cast<double>()));
        }
      }
      dist[v] = best;
    }
  });
  for (size_t v = 0; v < dist.size(); ++v) {
    *sum += dist[v];
    if (dist[v] > *mx) {
      *mx = dist[v];
      *at = from.vertices[v];
    }
  }
}

}  // namespace

SurfaceDistance MeshDistance(const raster::TriangleMesh& a, const raster::TriangleMesh& b) {
  if (a.vertices.empty() || b.vertices.empty()) throw Error("mesh distance: an empty mesh");
  double sum = 0, mx = 0;
  Eigen::Vector3f at = Eigen::Vector3f::Zero();
  OneWay(a, b, &sum, &mx, &at);
  OneWay(b, a, &sum, &mx, &at);
  return {sum / (a.vertices.size() + b.vertices.size()), mx, at};
}

}  // namespace mmt::mesh
