#pragma once
// The subject's surface mesh from a voxel model (the paper's section 5 pre-processing, first half):
// an iso-surface (VTK's flying edges by default; VTK's classic marching cubes and our own marching
// tetrahedra to compare) of the slightly blurred occupancy, then CGAL's isotropic remeshing and
// smoothing, with the closed-manifold and self-intersection checks (docs/mesh.md). VTK and CGAL
// stay inside this module's .cc files.

#include <cstdint>
#include <string>
#include <vector>

#include "mmt/hull/visual_hull.h"
#include "mmt/raster/mesh.h"

namespace mmt::mesh {

// Iso-surface extraction: vtkFlyingEdges3D, vtkMarchingCubes, or ours (marching tetrahedra on the
// six-tetrahedra Kuhn split of each cube, which has no ambiguous cases).
enum class IsoMethod { kFlyingEdges, kMarchingCubes, kTetrahedra };
// "flying_edges", "marching_cubes", "tetrahedra".
const char* IsoMethodName(IsoMethod method);
// Throws mmt::Error naming the value and the choices.
IsoMethod ParseIsoMethod(const std::string& name);

// Samples on a regular grid: sample (i, j, k) at origin + spacing (i, j, k), x fastest.
struct ScalarVolume {
  int nx = 0, ny = 0, nz = 0;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double spacing = 1.0;
  std::vector<float> values;
  float& at(int i, int j, int k) { return values[(static_cast<size_t>(k) * ny + j) * nx + i]; }
};

// The surface at `level` (inside: value > level), outward-oriented, in the volume's coordinates.
// Every sample is first moved at least `guard` (in value) away from the level on its own side, so
// no surface vertex lands on a sample: a sample exactly at the level otherwise makes the
// extractors emit zero-area triangles (several vertices at one point). guard = 0 extracts the
// samples as they are.
raster::TriangleMesh IsoSurface(ScalarVolume volume, double level, IsoMethod method, double guard = 0.02);

struct SurfaceOptions {
  double blur_voxels = 0.6;  // Gaussian blur of the occupancy before the iso-surface (sigma, voxels)
  IsoMethod iso_method = IsoMethod::kFlyingEdges;
  // Classify the blurred samples by the voxels themselves (occupied stays inside, empty outside),
  // so the blur moves the surface within a voxel but never changes its topology: without it, a
  // one-voxel gap between an arm and the body fills (blur 0.8: the gap's centre reaches 0.501).
  bool keep_voxel_topology = true;
  double target_edge_m = 0.01;  // isotropic remeshing's edge length; must lie in [voxel / 4, 20 voxel]
  // Edges shorter than pre_collapse x target_edge_m collapsed before CGAL remeshes (0: off): the
  // iso-surface has ~4x the faces of a 1 cm mesh, and CGAL's own collapses cost most of its time.
  double pre_collapse = 0.5;
  // Pieces of surface apart from the rest whose area is below this x target_edge_m^2 are dropped
  // (0: kept): specks of one or two stray voxels, which remeshing shrinks to a few triangles of
  // half a millimetre. The largest piece is always kept.
  double min_component_area = 4.0;
  int remesh_iterations = 1;
  // CGAL smooth_shape (mean curvature flow). Off by default: on the subjects it shrank thin parts
  // (3 iterations: 0.50 -> 3.1 mm mean distance, 5.5 -> 31 mm worst; bench mesh sweep).
  int shape_smoothing_iterations = 0;
  double shape_smoothing_time = 1e-5;
  // CGAL angle_and_area_smoothing (area term by Ceres) after remeshing; off by default (bench mesh
  // sweep: remeshing alone already gives every triangle angles >= 20 degrees).
  int angle_area_smoothing_iterations = 0;
  int relaxation_iterations = 3;  // tangential relaxation after remeshing
  bool check_self_intersections = true;
};

struct SurfaceReport {
  int mc_vertices = 0, mc_faces = 0;
  int components_removed = 0;  // specks dropped (SurfaceOptions::min_component_area)
  int vertices = 0, faces = 0;
  bool closed_manifold = false;
  int self_intersections = -1;  // intersecting face pairs (-1: not checked)
  double min_angle_ok_fraction = 0;  // share of faces whose smallest angle is >= 20 degrees
  double ms_marching = 0, ms_collapse = 0, ms_remesh = 0, ms_smooth = 0, ms_checks = 0;
  double MsTotal() const { return ms_marching + ms_collapse + ms_remesh + ms_smooth + ms_checks; }
};

// The iso-surface at level 0.5 of the occupancy blurred by `blur_voxels` (on its occupied box):
// a closed, outward-oriented triangle mesh in world coordinates.
raster::TriangleMesh MarchingCubes(const hull::OccupancyGrid& grid, double blur_voxels, IsoMethod method = IsoMethod::kFlyingEdges,
                                   bool keep_voxel_topology = true);

// The mesh without its connected pieces (faces sharing vertices) of less than `min_area_m2`,
// keeping the largest whatever its area; unused vertices dropped. `removed`: how many pieces went.
raster::TriangleMesh RemoveSmallComponents(const raster::TriangleMesh& mesh, double min_area_m2, int* removed = nullptr);

// CGAL isotropic remeshing and smoothing of a closed 2-manifold, then the checks. Throws
// mmt::Error naming target_edge_m when it is outside [voxel / 4, 20 voxel] of `voxel_m` (a target
// in the wrong units has made CGAL remesh for hours elsewhere), and when the input is not an
// oriented 2-manifold.
raster::TriangleMesh RemeshAndSmooth(const raster::TriangleMesh& in, double voxel_m, const SurfaceOptions& options, SurfaceReport* report);

// Both, with timings and checks in `report`.
raster::TriangleMesh SurfaceFromOccupancy(const hull::OccupancyGrid& grid, const SurfaceOptions& options, SurfaceReport* report);

// Collapses edges shorter than `min_edge_m` into their midpoints, shortest first, keeping a closed
// 2-manifold closed and manifold (the link condition; no vertex left with fewer than three
// neighbours), turning no face by more than 60 degrees and making no edge longer than
// `max_edge_m`. `collapses` (optional) gets their number.
raster::TriangleMesh CollapseShortEdges(const raster::TriangleMesh& mesh, double min_edge_m, double max_edge_m, int* collapses = nullptr);

// Share of faces whose smallest angle is at least `degrees`.
double MinAngleOkFraction(const raster::TriangleMesh& mesh, double degrees = 20.0);
// Faces with repeated vertices, or an area below `min_area` (square metres).
int DegenerateFaces(const raster::TriangleMesh& mesh, double min_area);

}  // namespace mmt::mesh

namespace mmt::mesh {

// Per-vertex part labels from the nearest labelled point (FLANN), and per-face labels by the
// majority of the face's vertices (ties: the first vertex's).
struct PartLabels {
  std::vector<uint8_t> vertex, face;
};
PartLabels LabelParts(const raster::TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& points, const std::vector<uint8_t>& labels);

}  // namespace mmt::mesh

namespace mmt::mesh {

// The voxels (centres) inside a closed mesh, by the parity of its crossings along z through each
// column of voxel centres; the grid covers the mesh's box plus `margin` voxels.
hull::OccupancyGrid VoxelizeMesh(const raster::TriangleMesh& mesh, double voxel_m, int margin = 2);

// Distances between two surfaces: each vertex of one to the other's triangles near it (the
// triangles around the vertices there within its nearest vertex's distance plus the longest edge,
// which hold the closest point), both ways.
struct SurfaceDistance {
  double mean_m = 0;  // over the vertices of both
  double max_m = 0;
  Eigen::Vector3f max_at = Eigen::Vector3f::Zero();  // the vertex (of either) farthest from the other
};
SurfaceDistance MeshDistance(const raster::TriangleMesh& a, const raster::TriangleMesh& b);

}  // namespace mmt::mesh
