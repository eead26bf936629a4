// Mesh decimation with CGAL's edge collapse (Garland-Heckbert quadrics, placement bounded so that
// no face normal flips). Edge collapse checks the link condition, so a closed 2-manifold stays one.

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Bounded_normal_change_placement.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/GarlandHeckbert_plane_policies.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>

#include "decimate.h"
#include "mmt/core/error.h"

namespace mmt::synth {

raster::TriangleMesh Decimate(const raster::TriangleMesh& in, int target_faces) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  namespace SMS = CGAL::Surface_mesh_simplification;
  if (target_faces >= in.num_faces()) return in;
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vs;
  vs.reserve(in.vertices.size());
  for (const auto& v : in.vertices) vs.push_back(mesh.add_vertex(Kernel::Point_3(v.x(), v.y(), v.z())));
  for (const auto& f : in.faces) {
    if (mesh.add_face(vs[f[0]], vs[f[1]], vs[f[2]]) == Mesh::null_face()) {
      throw Error("decimate: the input mesh is not an oriented 2-manifold");
    }
  }
  using Policies = SMS::GarlandHeckbert_plane_policies<Mesh, Kernel>;
  Policies policies(mesh);
  const SMS::Bounded_normal_change_placement<Policies::Get_placement> placement(policies.get_placement());
  // A closed triangle mesh has E = 3F / 2 edges.
  SMS::Count_stop_predicate<Mesh> stop(static_cast<std::size_t>(target_faces) * 3 / 2);
  SMS::edge_collapse(mesh, stop, CGAL::parameters::get_cost(policies.get_cost()).get_placement(placement));
  mesh.collect_garbage();

  raster::TriangleMesh out;
  out.vertices.reserve(mesh.number_of_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  out.faces.reserve(mesh.number_of_faces());
  for (auto f : mesh.faces()) {
    Eigen::Vector3i t;
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) t[k++] = static_cast<int>(v.idx());
    out.faces.push_back(t);
  }
  return out;
}

}  // namespace mmt::synth
