#include "mmt/pipeline/mesh_job.h"

#include "mmt/mesh/skinning.h"
#include "mmt/model/kinematic.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::pipeline {

mesh::SurfaceReport MeshModelFolder(const std::filesystem::path& model_dir, const mesh::SurfaceOptions& options, const std::filesystem::path& out) {
  const model::KinematicModel km = model::ReadKinematicModel(model_dir);
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = mesh::SurfaceFromOccupancy(km.voxels, options, &rep);
  const mesh::PartLabels labels = mesh::LabelParts(m, km.surface.points, km.labels);
  raster::MeshAttributes attr;
  attr.normals = raster::VertexNormals(m);
  attr.vertex_uchar["part"] = labels.vertex;
  attr.face_uchar["part"] = labels.face;
  // Skinning weights, two influences a vertex (as the synthetic truth's subject.ply).
  const mesh::SkinWeights skin = mesh::ComputeSkinWeights(m, labels.vertex, km.body);
  std::vector<uint8_t> p0(m.vertices.size()), p1(m.vertices.size());
  std::vector<float> w0(m.vertices.size()), w1(m.vertices.size());
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    p0[v] = skin.part[v][0];
    p1[v] = skin.part[v][1];
    w0[v] = skin.weight[v][0];
    w1[v] = skin.weight[v][1];
  }
  attr.vertex_float["skin_weight0"] = w0;
  attr.vertex_float["skin_weight1"] = w1;
  attr.vertex_uchar["skin_part0"] = p0;
  attr.vertex_uchar["skin_part1"] = p1;
  raster::WritePly(out.empty() ? model_dir / "mesh.ply" : out, m, attr);
  return rep;
}

}  // namespace mmt::pipeline
