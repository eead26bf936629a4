#pragma once
// Triangle meshes as the rasteriser and the synthetic world use them.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace mmt::raster {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;  // #V positions
  std::vector<Eigen::Vector3i> faces;  // #F vertex indices, counter-clockwise seen from outside

  int num_vertices() const { return static_cast<int>(vertices.size()); }
  int num_faces() const { return static_cast<int>(faces.size()); }
};

struct ManifoldReport {
  bool closed = false;  // every edge has exactly two faces
  bool manifold = false;  // ... used once in each direction, and every vertex's faces form one fan
  bool oriented = false;  // consistently oriented
  int boundary_edges = 0;  // edges with one face
  int nonmanifold_edges = 0;  // edges with three or more faces
  int nonmanifold_vertices = 0;  // vertices whose faces form more than one fan
  int degenerate_faces = 0;  // repeated vertex indices
  int components = 0;  // connected components (by shared edges)
};

// Topological checks of a triangle mesh.
ManifoldReport CheckManifold(const TriangleMesh& mesh);

// Signed volume (positive for outward-facing counter-clockwise faces) and area.
double SignedVolume(const TriangleMesh& mesh);
double SurfaceArea(const TriangleMesh& mesh);

// Per-vertex normals, area-weighted from the faces.
std::vector<Eigen::Vector3f> VertexNormals(const TriangleMesh& mesh);

}  // namespace mmt::raster
