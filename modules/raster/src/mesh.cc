#include "mmt/raster/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <unordered_map>

namespace mmt::raster {
namespace {

uint64_t EdgeKey(int a, int b) { return (static_cast<uint64_t>(static_cast<uint32_t>(a)) << 32) | static_cast<uint32_t>(b); }

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

}  // namespace

ManifoldReport CheckManifold(const TriangleMesh& mesh) {
  ManifoldReport r;
  // Directed half-edges: a consistently oriented closed manifold uses each directed edge once and
  // its reverse once.
  std::unordered_map<uint64_t, int> directed;
  std::unordered_map<uint64_t, std::vector<int>> undirected;
  directed.reserve(mesh.faces.size() * 3);
  undirected.reserve(mesh.faces.size() * 3);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::Vector3i& t = mesh.faces[f];
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++r.degenerate_faces;
      continue;
    }
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++directed[EdgeKey(a, b)];
      undirected[EdgeKey(std::min(a, b), std::max(a, b))].push_back(f);
    }
  }
  bool oriented = true;
  for (const auto& [key, faces] : undirected) {
    if (faces.size() == 1) ++r.boundary_edges;
    if (faces.size() > 2) ++r.nonmanifold_edges;
    const int a = static_cast<int>(key >> 32), b = static_cast<int>(key & 0xffffffffu);
    if (faces.size() == 2) {
      const auto ab = directed.find(EdgeKey(a, b)), ba = directed.find(EdgeKey(b, a));
      if (ab == directed.end() || ba == directed.end() || ab->second != 1 || ba->second != 1) oriented = false;
    }
  }
  // Vertex fans: the faces around a vertex must be connected through edges incident to it.
  std::vector<std::vector<int>> vertex_faces(mesh.vertices.size());
  for (int f = 0; f < mesh.num_faces(); ++f) {
    for (int k = 0; k < 3; ++k) vertex_faces[mesh.faces[f][k]].push_back(f);
  }
  for (size_t v = 0; v < vertex_faces.size(); ++v) {
    const auto& fs = vertex_faces[v];
    if (fs.size() < 2) continue;
    std::vector<int> parent(fs.size());
    std::iota(parent.begin(), parent.end(), 0);
    // Two faces around v are adjacent when they share another vertex besides v.
    for (size_t i = 0; i < fs.size(); ++i) {
      for (size_t j = i + 1; j < fs.size(); ++j) {
        int shared = 0;
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b < 3; ++b) {
            const int va = mesh.faces[fs[i]][a];
            if (va != static_cast<int>(v) && va == mesh.faces[fs[j]][b]) ++shared;
          }
        }
        if (shared > 0) parent[Find(parent, static_cast<int>(i))] = Find(parent, static_cast<int>(j));
      }
    }
    int roots = 0;
    for (size_t i = 0; i < fs.size(); ++i) roots += Find(parent, static_cast<int>(i)) == static_cast<int>(i);
    if (roots > 1) ++r.nonmanifold_vertices;
  }
  // Components through shared edges.
  std::vector<int> parent(mesh.faces.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const auto& [key, faces] : undirected) {
    for (size_t i = 1; i < faces.size(); ++i) parent[Find(parent, faces[0])] = Find(parent, faces[i]);
  }
  for (int f = 0; f < mesh.num_faces(); ++f) r.components += Find(parent, f) == f;
  r.closed = r.boundary_edges == 0 && r.nonmanifold_edges == 0 && r.degenerate_faces == 0;
  r.manifold = r.closed && r.nonmanifold_vertices == 0;
  r.oriented = r.manifold && oriented;
  return r;
}

double SignedVolume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(), c = mesh.vertices[f[2]].cast<double>();
    v += a.dot(b.cross(c));
  }
  return v / 6.0;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double s = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(), c = mesh.vertices[f[2]].cast<double>();
    s += 0.5 * (b - a).cross(c - a).norm();
  }
  return s;
}

std::vector<Eigen::Vector3f> VertexNormals(const TriangleMesh& mesh) {
  std::vector<Eigen::Vector3f> n(mesh.vertices.size(), Eigen::Vector3f::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3f a = mesh.vertices[f[0]], b = mesh.vertices[f[1]], c = mesh.vertices[f[2]];
    const Eigen::Vector3f fn = (b - a).cross(c - a);  // length = twice the area
    for (int k = 0; k < 3; ++k) n[f[k]] += fn;
  }
  for (auto& v : n) {
    const float l = v.norm();
    if (l > 0) v /= l;
  }
  return n;
}

}  // namespace mmt::raster
