// CGAL isotropic remeshing, smoothing and the mesh checks: the module's one CGAL translation unit.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/angle_and_area_smoothing.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/smooth_shape.h>
#include <CGAL/Polygon_mesh_processing/tangential_relaxation.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <cmath>
#include <vector>

#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/mesh/surface.h"

#ifndef CGAL_PMP_USE_CERES_SOLVER
#error "CGAL::Ceres_support is not linked: angle_and_area_smoothing would silently skip its area term"
#endif

namespace mmt::mesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
namespace PMP = CGAL::Polygon_mesh_processing;

Mesh ToCgal(const raster::TriangleMesh& in) {
  Mesh m;
  std::vector<Mesh::Vertex_index> vs;
  vs.reserve(in.vertices.size());
  for (const auto& v : in.vertices) vs.push_back(m.add_vertex(Kernel::Point_3(v.x(), v.y(), v.z())));
  for (const auto& f : in.faces) {
    if (m.add_face(vs[f[0]], vs[f[1]], vs[f[2]]) == Mesh::null_face()) {
      throw Error("mesh: the surface is not an oriented 2-manifold (a face could not be added)");
    }
  }
  return m;
}

raster::TriangleMesh FromCgal(Mesh& m) {
  m.collect_garbage();
  raster::TriangleMesh out;
  out.vertices.reserve(m.number_of_vertices());
  for (auto v : m.vertices()) {
    const auto& p = m.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  for (auto f : m.faces()) {
    Eigen::Vector3i t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(m.halfedge(f), m)) t[k++] = static_cast<int>(v.idx());
    out.faces.push_back(t);
  }
  return out;
}

}  // namespace

raster::TriangleMesh RemeshAndSmooth(const raster::TriangleMesh& in, double voxel_m, const SurfaceOptions& o, SurfaceReport* report) {
  SurfaceReport local;
  SurfaceReport& r = report ? *report : local;
  if (!(o.target_edge_m >= voxel_m / 4 && o.target_edge_m <= 20 * voxel_m)) {
    throw Error("mesh: target_edge_m " + FormatDouble(o.target_edge_m) + " m is outside [" + FormatDouble(voxel_m / 4) + ", " +
                FormatDouble(20 * voxel_m) + "] for " + FormatDouble(voxel_m) + " m voxels (metres expected; millimetres given?)");
  }
  Timer t;
  Mesh m = ToCgal(in);
  if (!CGAL::is_closed(m)) throw Error("mesh: the surface to remesh is not closed");
  PMP::isotropic_remeshing(faces(m), o.target_edge_m, m, CGAL::parameters::number_of_iterations(o.remesh_iterations));
  m.collect_garbage();
  r.ms_remesh = t.ElapsedMs();
  t.Reset();
  if (o.shape_smoothing_iterations > 0) {
    PMP::smooth_shape(m, o.shape_smoothing_time, CGAL::parameters::number_of_iterations(o.shape_smoothing_iterations));
  }
  if (o.angle_area_smoothing_iterations > 0) {
    // Angle and area smoothing; the area term is solved with Ceres (CGAL::Ceres_support). Its
    // safety constraints undo moves that would worsen angles or make the surface self-intersect.
    PMP::angle_and_area_smoothing(m, CGAL::parameters::number_of_iterations(o.angle_area_smoothing_iterations)
                                         .use_area_smoothing(true)
                                         .use_safety_constraints(true)
                                         .use_Delaunay_flips(true));
  }
  if (o.relaxation_iterations > 0) {
    PMP::tangential_relaxation(vertices(m), m, CGAL::parameters::number_of_iterations(o.relaxation_iterations));
  }
  r.ms_smooth = t.ElapsedMs();
  t.Reset();
  r.closed_manifold = CGAL::is_closed(m) && CGAL::is_valid_polygon_mesh(m);
  if (o.check_self_intersections) {
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    PMP::self_intersections(faces(m), m, std::back_inserter(pairs));
    r.self_intersections = static_cast<int>(pairs.size());
  }
  raster::TriangleMesh out = FromCgal(m);
  r.min_angle_ok_fraction = MinAngleOkFraction(out, 20.0);
  r.ms_checks = t.ElapsedMs();
  r.vertices = out.num_vertices();
  r.faces = out.num_faces();
  return out;
}

}  // namespace mmt::mesh
