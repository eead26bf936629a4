#include "mmt/mesh/skinning.h"

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"

namespace mmt::mesh {

SkinWeights ComputeSkinWeights(const raster::TriangleMesh& mesh, const std::vector<uint8_t>& vertex_parts, const body::BodyModel& model,
                               const SkinOptions& o) {
  const size_t n = mesh.vertices.size();
  if (vertex_parts.size() != n) throw Error("skinning: " + std::to_string(vertex_parts.size()) + " labels for " + std::to_string(n) + " vertices");
  SkinWeights w;
  w.part.resize(n);
  w.weight.resize(n);
  for (size_t v = 0; v < n; ++v) {
    const uint8_t p = vertex_parts[v];
    if (p >= body::kNumParts) throw Error("skinning: vertex " + std::to_string(v) + " has part " + std::to_string(p));
    w.part[v] = {p, p};
    w.weight[v] = {1.0f, 0.0f};
    const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
    // The joint nearest the vertex among those its part meets decides the blend.
    double best = o.reach_m;
    for (int j = 0; j < body::kNumJoints; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      if (p != info.parent_part && p != info.child_part) continue;
      const Eigen::Vector3d c = model.joint_in_rest[j];
      const double dist = (x - c).norm();
      if (dist >= best) continue;
      const double blend = info.dof == 1 ? o.blend_hinge_m : o.blend_ball_m;
      const double s = (x - c).dot(model.rest_from_joint[j].col(2));
      const double t = std::clamp((s + blend) / (2 * blend), 0.0, 1.0);
      const double child = t * t * (3 - 2 * t);
      best = dist;
      w.part[v] = {static_cast<uint8_t>(info.parent_part), static_cast<uint8_t>(info.child_part)};
      w.weight[v] = {static_cast<float>(1 - child), static_cast<float>(child)};
    }
  }
  return w;
}

void SkinMesh(const raster::TriangleMesh& rest, const SkinWeights& w, const body::BodyModel& model, const body::Pose& pose,
              std::vector<Eigen::Vector3f>* out) {
  if (w.part.size() != rest.vertices.size() || w.weight.size() != rest.vertices.size()) throw Error("skinning: weights and vertices differ in number");
  const auto parts = body::WorldFromParts(model, pose);
  std::array<Eigen::Matrix3f, body::kNumParts> R;
  std::array<Eigen::Vector3f, body::kNumParts> t;
  for (int p = 0; p < body::kNumParts; ++p) {
    R[p] = parts[p].rotation.cast<float>();
    t[p] = parts[p].translation.cast<float>();
  }
  out->resize(rest.vertices.size());
  for (size_t v = 0; v < rest.vertices.size(); ++v) {
    const Eigen::Vector3f& x = rest.vertices[v];
    const auto& pa = w.part[v];
    const auto& wa = w.weight[v];
    (*out)[v] = wa[0] * (R[pa[0]] * x + t[pa[0]]) + wa[1] * (R[pa[1]] * x + t[pa[1]]);
  }
}

}  // namespace mmt::mesh
