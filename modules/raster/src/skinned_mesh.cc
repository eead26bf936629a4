#include "mmt/raster/skinned_mesh.h"

#include <cmath>
#include <string>

#include "mmt/core/error.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::raster {

void Skin(const std::vector<Eigen::Vector3f>& rest, const std::vector<SkinInfluence>& skin, const PartTransforms& parts,
          std::vector<Eigen::Vector3f>* vertices, const std::vector<Eigen::Vector3f>* rest_normals, std::vector<Eigen::Vector3f>* normals) {
  std::array<Eigen::Matrix3f, body::kNumParts> r;
  std::array<Eigen::Vector3f, body::kNumParts> t;
  for (int k = 0; k < body::kNumParts; ++k) {
    r[k] = parts[k].rotation.cast<float>();
    t[k] = parts[k].translation.cast<float>();
  }
  const bool with_normals = rest_normals && normals;
  const size_t n = rest.size();
  vertices->resize(n);
  if (with_normals) normals->resize(n);
  for (size_t v = 0; v < n; ++v) {
    const SkinInfluence& w = skin[v];
    const Eigen::Vector3f& p = rest[v];
    const int a = w.part[0], b = w.part[1];
    if (w.weight[1] == 0.0f) {
      (*vertices)[v] = r[a] * p + t[a];
      if (with_normals) (*normals)[v] = r[a] * (*rest_normals)[v];
    } else {
      (*vertices)[v] = w.weight[0] * (r[a] * p + t[a]) + w.weight[1] * (r[b] * p + t[b]);
      if (with_normals) (*normals)[v] = (w.weight[0] * (r[a] * (*rest_normals)[v]) + w.weight[1] * (r[b] * (*rest_normals)[v])).normalized();
    }
  }
}

std::vector<Eigen::Vector3f> SkinnedMesh::Posed(const PartTransforms& parts) const {
  std::vector<Eigen::Vector3f> out;
  Skin(rest.vertices, skin, parts, &out);
  return out;
}

SkinnedMesh ReadSkinnedMesh(const std::filesystem::path& ply, const std::string& hint) {
  const std::string file = ply.string();
  if (!std::filesystem::exists(ply)) throw InputError(file, 0, "", hint.empty() ? "missing" : "missing (" + hint + ")");
  MeshAttributes a;
  SkinnedMesh m;
  m.rest = ReadPly(ply, &a);
  const size_t nv = m.rest.vertices.size(), nf = m.rest.faces.size();
  for (const char* key : {"skin_part0", "skin_part1"})
    if (a.vertex_uchar[key].size() != nv) throw InputError(file, 0, key, "vertex property missing");
  for (const char* key : {"skin_weight0", "skin_weight1"})
    if (a.vertex_float[key].size() != nv) throw InputError(file, 0, key, "vertex property missing");
  if (a.face_uchar["part"].size() != nf) throw InputError(file, 0, "part", "face property missing");
  m.face_part = a.face_uchar["part"];
  for (uint8_t p : m.face_part)
    if (p >= body::kNumParts) throw InputError(file, 0, "part", "a face names part " + std::to_string(p) + " (there are 9)");
  if (a.vertex_uchar["part"].size() == nv) m.vertex_part = a.vertex_uchar["part"];
  m.skin.resize(nv);
  const auto &p0 = a.vertex_uchar["skin_part0"], &p1 = a.vertex_uchar["skin_part1"];
  const auto &w0 = a.vertex_float["skin_weight0"], &w1 = a.vertex_float["skin_weight1"];
  for (size_t v = 0; v < nv; ++v) {
    SkinInfluence& s = m.skin[v];
    s.part = {p0[v], p1[v]};
    s.weight = {w0[v], w1[v]};
    if (s.part[0] >= body::kNumParts || s.part[1] >= body::kNumParts)
      throw InputError(file, 0, "skin_part0", "vertex " + std::to_string(v) + " names no part");
    const float sum = s.weight[0] + s.weight[1];
    if (!(std::abs(sum - 1.0f) < 1e-3f)) throw InputError(file, 0, "skin_weight0", "vertex " + std::to_string(v) + "'s weights do not sum to one");
  }
  m.normals = std::move(a.normals);
  m.colors = std::move(a.colors);
  return m;
}

void WriteSkinnedMesh(const std::filesystem::path& ply, const SkinnedMesh& m) {
  const size_t n = m.rest.vertices.size();
  if (m.skin.size() != n) throw Error("skinned mesh: " + std::to_string(m.skin.size()) + " skin influences for " + std::to_string(n) + " vertices");
  if (m.face_part.size() != m.rest.faces.size()) throw Error("skinned mesh: a part for each face is needed");
  MeshAttributes a;
  a.normals = m.normals;
  a.colors = m.colors;
  std::vector<uint8_t> p0(n), p1(n);
  std::vector<float> w0(n), w1(n);
  for (size_t v = 0; v < n; ++v) {
    p0[v] = m.skin[v].part[0];
    p1[v] = m.skin[v].part[1];
    w0[v] = m.skin[v].weight[0];
    w1[v] = m.skin[v].weight[1];
  }
  if (!m.vertex_part.empty()) a.vertex_uchar["part"] = m.vertex_part;
  a.vertex_uchar["skin_part0"] = std::move(p0);
  a.vertex_uchar["skin_part1"] = std::move(p1);
  a.vertex_float["skin_weight0"] = std::move(w0);
  a.vertex_float["skin_weight1"] = std::move(w1);
  a.face_uchar["part"] = m.face_part;
  WritePly(ply, m.rest, a);
}

}  // namespace mmt::raster
