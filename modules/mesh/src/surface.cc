// The surface mesh from a voxel model: marching cubes, then remeshing and smoothing.

#include <algorithm>
#include <cmath>

#include "mmt/align/nearest.h"
#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/mesh/surface.h"

namespace mmt::mesh {

double MinAngleOkFraction(const raster::TriangleMesh& mesh, double degrees) {
  if (mesh.faces.empty()) return 0.0;
  const double limit = std::cos(degrees * M_PI / 180.0);
  int ok = 0;
  for (const auto& f : mesh.faces) {
    bool good = true;
    for (int k = 0; k < 3 && good; ++k) {
      const Eigen::Vector3d a = mesh.vertices[f[k]].cast<double>();
      const Eigen::Vector3d u = mesh.vertices[f[(k + 1) % 3]].cast<double>() - a;
      const Eigen::Vector3d w = mesh.vertices[f[(k + 2) % 3]].cast<double>() - a;
      const double d = u.norm() * w.norm();
      // The angle at a is below the limit when its cosine is above cos(limit).
      good = d > 0 && u.dot(w) / d <= limit;
    }
    ok += good;
  }
  return static_cast<double>(ok) / mesh.faces.size();
}

raster::TriangleMesh SurfaceFromOccupancy(const hull::OccupancyGrid& grid, const SurfaceOptions& o, SurfaceReport* report) {
  SurfaceReport local;
  SurfaceReport& r = report ? *report : local;
  Timer t;
  const raster::TriangleMesh mc = MarchingCubes(grid, o.blur_voxels);
  r.ms_marching = t.ElapsedMs();
  r.mc_vertices = mc.num_vertices();
  r.mc_faces = mc.num_faces();
  return RemeshAndSmooth(mc, grid.voxel, o, &r);
}

}  // namespace mmt::mesh

namespace mmt::mesh {

PartLabels LabelParts(const raster::TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& points, const std::vector<uint8_t>& labels) {
  if (points.empty() || points.size() != labels.size()) throw Error("mesh: labelled points and labels differ in number (or are none)");
  PartLabels out;
  align::NearestIndex index(points);
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(mesh.vertices, &nn, &d2);
  out.vertex.resize(mesh.vertices.size());
  for (size_t v = 0; v < nn.size(); ++v) out.vertex[v] = labels[nn[v]];
  out.face.resize(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const uint8_t a = out.vertex[t[0]], b = out.vertex[t[1]], c = out.vertex[t[2]];
    out.face[f] = (b == c && b != a) ? b : a;
  }
  return out;
}

}  // namespace mmt::mesh
