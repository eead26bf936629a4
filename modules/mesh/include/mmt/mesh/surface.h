#pragma once
// The subject's surface mesh from a voxel model (the paper's section 5 pre-processing, first half):
// marching cubes (VTK's flying edges) of the slightly blurred occupancy, then CGAL's isotropic
// remeshing and smoothing, with the closed-manifold and self-intersection checks
// (docs/mesh.md). VTK and CGAL stay inside this module's .cc files.

#include <cstdint>
#include <string>
#include <vector>

#include "mmt/hull/visual_hull.h"
#include "mmt/raster/mesh.h"

namespace mmt::mesh {

struct SurfaceOptions {
  double blur_voxels = 0.8;       // Gaussian blur of the occupancy before the iso-surface (sigma, voxels)
  double target_edge_m = 0.01;    // isotropic remeshing's edge length; must lie in [voxel / 4, 20 voxel]
  int remesh_iterations = 3;
  // CGAL smooth_shape (mean curvature flow). Off by default: on the subjects it shrank thin parts
  // (3 iterations: 0.50 -> 3.1 mm mean distance, 5.5 -> 31 mm worst; bench mesh sweep).
  int shape_smoothing_iterations = 0;
  double shape_smoothing_time = 1e-5;
  int relaxation_iterations = 3;       // tangential relaxation after remeshing
  bool check_self_intersections = true;
};

struct SurfaceReport {
  int mc_vertices = 0, mc_faces = 0;
  int vertices = 0, faces = 0;
  bool closed_manifold = false;
  int self_intersections = -1;          // intersecting face pairs (-1: not checked)
  double min_angle_ok_fraction = 0;     // share of faces whose smallest angle is >= 20 degrees
  double ms_marching = 0, ms_remesh = 0, ms_smooth = 0, ms_checks = 0;
  double MsTotal() const { return ms_marching + ms_remesh + ms_smooth + ms_checks; }
};

// Marching cubes (vtkFlyingEdges3D) of the occupancy blurred by `blur_voxels`, at level 0.5: a
// closed, outward-oriented triangle mesh in world coordinates.
raster::TriangleMesh MarchingCubes(const hull::OccupancyGrid& grid, double blur_voxels);

// CGAL isotropic remeshing and smoothing of a closed 2-manifold, then the checks. Throws
// mmt::Error naming target_edge_m when it is outside [voxel / 4, 20 voxel] of `voxel_m` (a target
// in the wrong units has made CGAL remesh for hours elsewhere), and when the input is not an
// oriented 2-manifold.
raster::TriangleMesh RemeshAndSmooth(const raster::TriangleMesh& in, double voxel_m, const SurfaceOptions& options,
                                     SurfaceReport* report);

// Both, with timings and checks in `report`.
raster::TriangleMesh SurfaceFromOccupancy(const hull::OccupancyGrid& grid, const SurfaceOptions& options, SurfaceReport* report);

// Share of faces whose smallest angle is at least `degrees`.
double MinAngleOkFraction(const raster::TriangleMesh& mesh, double degrees = 20.0);

}  // namespace mmt::mesh

namespace mmt::mesh {

// Per-vertex part labels from the nearest labelled point (FLANN), and per-face labels by the
// majority of the face's vertices (ties: the first vertex's).
struct PartLabels {
  std::vector<uint8_t> vertex, face;
};
PartLabels LabelParts(const raster::TriangleMesh& mesh, const std::vector<Eigen::Vector3f>& points,
                      const std::vector<uint8_t>& labels);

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
};
SurfaceDistance MeshDistance(const raster::TriangleMesh& a, const raster::TriangleMesh& b);

}  // namespace mmt::mesh
