#include "mmt/pipeline/mesh_job.h"

#include "mmt/mesh/skinning.h"
#include "mmt/model/kinematic.h"
#include "mmt/raster/skinned_mesh.h"

namespace mmt::pipeline {

mesh::SurfaceReport MeshModelFolder(const std::filesystem::path& model_dir, const mesh::SurfaceOptions& options, const std::filesystem::path& out) {
  const model::KinematicModel km = model::ReadKinematicModel(model_dir);
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = mesh::SurfaceFromOccupancy(km.voxels, options, &rep);
  const mesh::PartLabels labels = mesh::LabelParts(m, km.surface.points, km.labels);
  // Its parts and skinning weights, two influences a vertex (the synthetic truth's subject.ply's format).
  raster::SkinnedMesh skinned;
  skinned.rest = m;
  skinned.normals = raster::VertexNormals(m);
  skinned.vertex_part = labels.vertex;
  skinned.face_part = labels.face;
  skinned.skin = mesh::ComputeSkinWeights(m, labels.vertex, km.body);
  raster::WriteSkinnedMesh(out.empty() ? model_dir / "mesh.ply" : out, skinned);
  return rep;
}

}  // namespace mmt::pipeline
