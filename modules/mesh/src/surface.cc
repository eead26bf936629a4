// The surface mesh from a voxel model: marching cubes, then remeshing and smoothing.

#include "mmt/mesh/surface.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "mmt/align/nearest.h"
#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/timer.h"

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

int DegenerateFaces(const raster::TriangleMesh& mesh, double min_area) {
  int n = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>();
    const double area = 0.5 * (mesh.vertices[f[1]].cast<double>() - a).cross(mesh.vertices[f[2]].cast<double>() - a).norm();
    n += f[0] == f[1] || f[1] == f[2] || f[0] == f[2] || !(area >= min_area);
  }
  return n;
}

namespace {

Eigen::Vector3d FaceNormal(const std::vector<Eigen::Vector3d>& p, const Eigen::Vector3i& f) { return (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]); }

}  // namespace

raster::TriangleMesh CollapseShortEdges(const raster::TriangleMesh& in, double min_edge_m, double max_edge_m, int* collapses) {
  const int nv = in.num_vertices();
  std::vector<Eigen::Vector3d> p(nv);
  for (int v = 0; v < nv; ++v) p[v] = in.vertices[v].cast<double>();
  std::vector<Eigen::Vector3i> faces = in.faces;
  std::vector<uint8_t> face_alive(faces.size(), 1);
  std::vector<std::vector<int>> vertex_faces(nv);
  for (size_t f = 0; f < faces.size(); ++f)
    for (int k = 0; k < 3; ++k) vertex_faces[faces[f][k]].push_back(static_cast<int>(f));
  const double min2 = min_edge_m * min_edge_m, max2 = max_edge_m * max_edge_m;
  std::vector<int> touched(nv, -1);  // the pass that last changed a vertex's 1-ring
  std::vector<int> ring_u, ring_v, common;
  auto ring = [&](int v, std::vector<int>* out) {
    out->clear();
    for (int f : vertex_faces[v])
      for (int k = 0; k < 3; ++k)
        if (faces[f][k] != v) out->push_back(faces[f][k]);
    std::sort(out->begin(), out->end());
    out->erase(std::unique(out->begin(), out->end()), out->end());
  };
  int total = 0;
  for (int pass = 0; pass < 16; ++pass) {
    // This pass's candidates, shortest first; a collapse locks its 1-ring for the rest of the pass,
    // so every candidate is judged on current geometry.
    std::vector<std::pair<double, std::pair<int, int>>> edges;
    for (size_t f = 0; f < faces.size(); ++f) {
      if (!face_alive[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = faces[f][k], b = faces[f][(k + 1) % 3];
        if (a < b) {
          const double l2 = (p[a] - p[b]).squaredNorm();
          if (l2 < min2) edges.push_back({l2, {a, b}});
        }
      }
    }
    std::sort(edges.begin(), edges.end());
    int done = 0;
    for (const auto& [l2, e] : edges) {
      const int u = e.first, v = e.second;
      if (touched[u] == pass || touched[v] == pass) continue;
      ring(u, &ring_u);
      ring(v, &ring_v);
      common.clear();
      std::set_intersection(ring_u.begin(), ring_u.end(), ring_v.begin(), ring_v.end(), std::back_inserter(common));
      // The link condition (closed 2-manifold): the two vertices opposite the edge are the only
      // common neighbours, and each keeps at least three neighbours.
      if (common.size() != 2 || ring_u.size() < 3 || ring_v.size() < 3) continue;
      ring(common[0], &ring_u);  // reused as scratch: valence of the opposite vertices
      if (ring_u.size() <= 3) continue;
      ring(common[1], &ring_u);
      if (ring_u.size() <= 3) continue;
      const Eigen::Vector3d m = 0.5 * (p[u] + p[v]);
      bool ok = true;
      for (int w : {u, v}) {
        for (int f : vertex_faces[w]) {
          const Eigen::Vector3i& t = faces[f];
          const bool has_u = t[0] == u || t[1] == u || t[2] == u, has_v = t[0] == v || t[1] == v || t[2] == v;
          if (has_u && has_v) continue;  // removed by the collapse
          const Eigen::Vector3d before = FaceNormal(p, t);
          std::vector<Eigen::Vector3d> q = {p[t[0]], p[t[1]], p[t[2]]};
          for (int k = 0; k < 3; ++k) {
            if (t[k] == w)
              q[k] = m;
            else if ((m - q[k]).squaredNorm() > max2)
              ok = false;
          }
          const Eigen::Vector3d after = (q[1] - q[0]).cross(q[2] - q[0]);
          // No face turns by more than 60 degrees or loses its area.
          if (!(after.dot(before) > 0.5 * after.norm() * before.norm()) || after.norm() < 1e-3 * before.norm()) ok = false;
          if (!ok) break;
        }
        if (!ok) break;
      }
      if (!ok) continue;
      // u goes into v at the midpoint.
      p[v] = m;
      std::vector<int> kept;
      for (int f : vertex_faces[v]) {
        const Eigen::Vector3i& t = faces[f];
        if (t[0] == u || t[1] == u || t[2] == u) {
          face_alive[f] = 0;
          for (int k = 0; k < 3; ++k) {
            auto& list = vertex_faces[t[k]];
            if (t[k] != v && t[k] != u) list.erase(std::find(list.begin(), list.end(), f));
          }
        } else {
          kept.push_back(f);
        }
      }
      for (int f : vertex_faces[u]) {
        if (!face_alive[f]) continue;
        for (int k = 0; k < 3; ++k)
          if (faces[f][k] == u) faces[f][k] = v;
        kept.push_back(f);
      }
      vertex_faces[v] = std::move(kept);
      vertex_faces[u].clear();
      ring(v, &ring_v);
      touched[u] = touched[v] = pass;
      for (int w : ring_v) touched[w] = pass;
      ++done;
    }
    total += done;
    if (done == 0) break;
  }
  if (collapses) *collapses = total;
  raster::TriangleMesh out;
  std::vector<int> index(nv, -1);
  for (size_t f = 0; f < faces.size(); ++f) {
    if (!face_alive[f]) continue;
    Eigen::Vector3i t;
    for (int k = 0; k < 3; ++k) {
      int& i = index[faces[f][k]];
      if (i < 0) {
        i = out.num_vertices();
        out.vertices.push_back(p[faces[f][k]].cast<float>());
      }
      t[k] = i;
    }
    out.faces.push_back(t);
  }
  return out;
}

raster::TriangleMesh RemoveSmallComponents(const raster::TriangleMesh& mesh, double min_area_m2, int* removed) {
  // Union-find over vertices joined by faces; each face belongs to its first vertex's piece.
  const int nv = mesh.num_vertices();
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 1; k < 3; ++k) parent[find(f[k])] = find(f[0]);
  std::vector<double> area(nv, 0.0);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices[f[1]] - mesh.vertices[f[0]], b = mesh.vertices[f[2]] - mesh.vertices[f[0]];
    area[find(f[0])] += 0.5 * static_cast<double>(a.cross(b).norm());
  }
  const int largest = nv ? static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin()) : -1;
  int count = 0;
  for (int v = 0; v < nv; ++v) count += find(v) == v && area[v] > 0 && v != largest && area[v] < min_area_m2;
  if (removed) *removed = count;
  if (count == 0) return mesh;
  raster::TriangleMesh out;
  std::vector<int> index(nv, -1);
  for (const Eigen::Vector3i& f : mesh.faces) {
    const int root = find(f[0]);
    if (root != largest && area[root] < min_area_m2) continue;
    Eigen::Vector3i g;
    for (int k = 0; k < 3; ++k) {
      if (index[f[k]] < 0) {
        index[f[k]] = out.num_vertices();
        out.vertices.push_back(mesh.vertices[f[k]]);
      }
      g[k] = index[f[k]];
    }
    out.faces.push_back(g);
  }
  return out;
}

raster::TriangleMesh SurfaceFromOccupancy(const hull::OccupancyGrid& grid, const SurfaceOptions& o, SurfaceReport* report) {
  SurfaceReport local;
  SurfaceReport& r = report ? *report : local;
  Timer t;
  raster::TriangleMesh mc = MarchingCubes(grid, o.blur_voxels, o.iso_method, o.keep_voxel_topology);
  r.ms_marching = t.ElapsedMs();
  r.mc_vertices = mc.num_vertices();
  r.mc_faces = mc.num_faces();
  if (o.min_component_area > 0) mc = RemoveSmallComponents(mc, o.min_component_area * o.target_edge_m * o.target_edge_m, &r.components_removed);
  if (o.pre_collapse > 0) {
    t.Reset();
    mc = CollapseShortEdges(mc, o.pre_collapse * o.target_edge_m, 4.0 / 3.0 * o.target_edge_m);
    r.ms_collapse = t.ElapsedMs();
  }
  raster::TriangleMesh out = RemeshAndSmooth(mc, grid.voxel, o, &r);
  CheckAllFinite(out.vertices, "mesh", "vertex");
  return out;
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
