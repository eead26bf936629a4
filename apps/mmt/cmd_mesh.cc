// mmt mesh: the surface mesh of a model folder (marching cubes, CGAL remeshing and smoothing, part labels).

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/core/report.h"
#include "mmt/mesh/skinning.h"
#include "mmt/mesh/surface.h"
#include "mmt/model/kinematic.h"
#include "mmt/pipeline/mesh_job.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::cli {
namespace {

struct MeshArgs {
  std::string model, out, json, iso_method = "flying_edges";
  mesh::SurfaceOptions options;
};

void RunMesh(const MeshArgs& a) {
  const std::string out = a.out.empty() ? (std::filesystem::path(a.model) / "mesh.ply").string() : a.out;
  const mesh::SurfaceReport rep = pipeline::MeshModelFolder(a.model, a.options, out);
  std::printf(
      "mesh: %d vertices, %d faces (marching cubes %d faces, %d specks dropped); closed 2-manifold %s, self-intersections %d, "
      "triangles with angles >= 20 deg %.3f; %.0f ms (marching %.0f, collapse %.0f, remesh %.0f, smooth %.0f, checks %.0f)\n",
      rep.vertices, rep.faces, rep.mc_faces, rep.components_removed, rep.closed_manifold ? "yes" : "NO", rep.self_intersections,
      rep.min_angle_ok_fraction, rep.MsTotal(), rep.ms_marching, rep.ms_collapse, rep.ms_remesh, rep.ms_smooth, rep.ms_checks);
  Wrote(out);
  if (!a.json.empty()) {
    BenchReport r;
    r.stage = "mesh";
    r.scene = a.model;
    r.SetConfig("target_edge_m", a.options.target_edge_m);
    r.SetConfig("blur_voxels", a.options.blur_voxels);
    r.SetConfig("iso_method", std::string(mesh::IsoMethodName(a.options.iso_method)));
    r.SetMetric("closed_manifold", rep.closed_manifold ? 1 : 0);
    r.SetMetric("self_intersections", rep.self_intersections);
    r.SetMetric("min_angle_ok_fraction", rep.min_angle_ok_fraction);
    r.SetMetric("faces", rep.faces);
    r.SetMetric("components_removed", rep.components_removed);
    r.SetMetric("ms_total", rep.MsTotal());
    r.SetTiming("marching", rep.ms_marching);
    r.SetTiming("collapse", rep.ms_collapse);
    r.SetTiming("remesh", rep.ms_remesh);
    r.SetTiming("smooth", rep.ms_smooth);
    r.SetTiming("checks", rep.ms_checks);
    WriteJson(r, a.json);
    Wrote(a.json);
  }
}

}  // namespace

void AddMeshCommand(CLI::App& app) {
  auto a = std::make_shared<MeshArgs>();
  auto* c = app.add_subcommand(
      "mesh", "Surface mesh of a model folder: marching cubes, CGAL remeshing and smoothing, part labels, skinning weights -> mesh.ply");
  c->add_option("--model", a->model, "model folder (mmt model build)")->required();
  c->add_option("--out", a->out, "mesh to write (default: MODELDIR/mesh.ply)");
  c->add_option("--target-edge", a->options.target_edge_m, "remeshing edge length (metres)")->check(Bounded(0.0005, 1))->capture_default_str();
  c->add_option("--blur", a->options.blur_voxels, "occupancy blur before marching cubes (voxels)")->check(Bounded(0, 10))->capture_default_str();
  c->add_option("--remesh-iterations", a->options.remesh_iterations, "isotropic remeshing iterations")->check(Bounded(0, 100))->capture_default_str();
  c->add_option("--smooth-iterations", a->options.shape_smoothing_iterations, "shape smoothing iterations")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  c->add_option("--angle-area-smoothing", a->options.angle_area_smoothing_iterations, "CGAL angle and area smoothing iterations (Ceres)")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  c->add_option("--pre-collapse", a->options.pre_collapse, "collapse edges shorter than this x target edge before remeshing (0: off)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  c->add_option("--iso-method", a->iso_method, "iso-surface: flying_edges, marching_cubes or tetrahedra")->capture_default_str();
  c->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  c->callback([a] {
    a->options.iso_method = mesh::ParseIsoMethod(a->iso_method);
    RunMesh(*a);
  });
}

}  // namespace mmt::cli
