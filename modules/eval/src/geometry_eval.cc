#include "mmt/eval/geometry_eval.h"

#include <algorithm>
#include <cmath>
#include <flann/flann.hpp>
#include <random>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"

namespace mmt::eval {

hull::OccupancyGrid Voxelize(const raster::TriangleMesh& mesh, const hull::OccupancyGrid& like) {
  hull::OccupancyGrid g(like.origin, like.voxel, like.nx, like.ny, like.nz);
  // Crossings of every row of voxel centres (fixed j, k) with the mesh, along +x.
  std::vector<std::vector<double>> rows(static_cast<size_t>(g.ny) * g.nz);
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(), c = mesh.vertices[f[2]].cast<double>();
    const double ylo = std::min({a.y(), b.y(), c.y()}), yhi = std::max({a.y(), b.y(), c.y()});
    const double zlo = std::min({a.z(), b.z(), c.z()}), zhi = std::max({a.z(), b.z(), c.z()});
    const int j0 = std::max(0, static_cast<int>(std::ceil((ylo - g.origin.y()) / g.voxel - 0.5)));
    const int j1 = std::min(g.ny - 1, static_cast<int>(std::floor((yhi - g.origin.y()) / g.voxel - 0.5)));
    const int k0 = std::max(0, static_cast<int>(std::ceil((zlo - g.origin.z()) / g.voxel - 0.5)));
    const int k1 = std::min(g.nz - 1, static_cast<int>(std::floor((zhi - g.origin.z()) / g.voxel - 0.5)));
    for (int k = k0; k <= k1; ++k) {
      for (int j = j0; j <= j1; ++j) {
        // Rows pass a hair (a fixed irrational share of a voxel) off the centres, so that no row
        // runs exactly through a mesh edge or vertex, where the half-open test below would count
        // the crossing in both triangles or in neither, depending on their vertex order.
        const double y = g.origin.y() + (j + 0.5 + 1.4142e-7) * g.voxel, z = g.origin.z() + (k + 0.5 + 1.7321e-7) * g.voxel;
        // Barycentric coordinates of (y, z) in the triangle's yz projection.
        const double d = (b.y() - a.y()) * (c.z() - a.z()) - (c.y() - a.y()) * (b.z() - a.z());
        if (d == 0) continue;
        const double u = ((y - a.y()) * (c.z() - a.z()) - (c.y() - a.y()) * (z - a.z())) / d;
        const double v = ((b.y() - a.y()) * (z - a.z()) - (y - a.y()) * (b.z() - a.z())) / d;
        // Half-open edges so that a row through a shared edge is counted once.
        if (u < 0 || v < 0 || u + v >= 1) continue;
        rows[static_cast<size_t>(k) * g.ny + j].push_back(a.x() + u * (b.x() - a.x()) + v * (c.x() - a.x()));
      }
    }
  }
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      auto& xs = rows[static_cast<size_t>(k) * g.ny + j];
      std::sort(xs.begin(), xs.end());
      for (size_t n = 0; n + 1 < xs.size(); n += 2) {
        const int i0 = std::max(0, static_cast<int>(std::ceil((xs[n] - g.origin.x()) / g.voxel - 0.5)));
        const int i1 = std::min(g.nx - 1, static_cast<int>(std::floor((xs[n + 1] - g.origin.x()) / g.voxel - 0.5)));
        for (int i = i0; i <= i1; ++i) g.Set(i, j, k);
      }
    }
  }
  return g;
}

std::vector<Eigen::Vector3f> SampleSurface(const raster::TriangleMesh& mesh, int count, unsigned seed) {
  std::vector<double> cum(mesh.faces.size());
  double total = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    total += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]]).cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]).cast<double>().norm();
    cum[f] = total;
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(count);
  for (int n = 0; n < count && total > 0; ++n) {
    const size_t f = std::lower_bound(cum.begin(), cum.end(), u(rng) * total) - cum.begin();
    const auto& t = mesh.faces[std::min(f, mesh.faces.size() - 1)];
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1) {
      r1 = 1 - r1;
      r2 = 1 - r2;
    }
    pts.push_back(mesh.vertices[t[0]] + static_cast<float>(r1) * (mesh.vertices[t[1]] - mesh.vertices[t[0]]) +
                  static_cast<float>(r2) * (mesh.vertices[t[2]] - mesh.vertices[t[0]]));
  }
  return pts;
}

std::vector<float> NearestDistances(const std::vector<Eigen::Vector3f>& q, const std::vector<Eigen::Vector3f>& t) {
  std::vector<float> out(q.size(), std::numeric_limits<float>::infinity());
  if (t.empty() || q.empty()) return out;
  std::vector<float> data(t.size() * 3), qd(q.size() * 3);
  for (size_t i = 0; i < t.size(); ++i) {
    for (int k = 0; k < 3; ++k) data[i * 3 + k] = t[i][k];
  }
  for (size_t i = 0; i < q.size(); ++i) {
    for (int k = 0; k < 3; ++k) qd[i * 3 + k] = q[i][k];
  }
  flann::Index<flann::L2_Simple<float>> index(flann::Matrix<float>(data.data(), t.size(), 3), flann::KDTreeSingleIndexParams(10));
  index.buildIndex();
  std::vector<int> idx(q.size());
  flann::Matrix<int> im(idx.data(), q.size(), 1);
  flann::Matrix<float> dm(out.data(), q.size(), 1);
  index.knnSearch(flann::Matrix<float>(qd.data(), q.size(), 3), im, dm, 1, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
  for (float& d : out) d = std::sqrt(d);
  return out;
}

DistanceStats Summarize(std::vector<float> d) {
  DistanceStats s;
  s.count = static_cast<int>(d.size());
  if (d.empty()) return s;
  std::sort(d.begin(), d.end());
  double sum = 0;
  for (float v : d) sum += v;
  s.mean = sum / d.size();
  s.median = d[d.size() / 2];
  s.p95 = d[std::min(d.size() - 1, static_cast<size_t>(0.95 * d.size()))];
  s.max = d.back();
  return s;
}

double RotationErrorDeg(const Rigid3d& e, const Rigid3d& t) { return RotationAngleBetween(e.rotation, t.rotation) * 180.0 / M_PI; }

double DisplacementError(const Rigid3d& e, const Rigid3d& t, const Eigen::Vector3d& at) { return ((e * at) - (t * at)).norm(); }

}  // namespace mmt::eval
