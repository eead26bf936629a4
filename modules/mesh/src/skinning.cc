#include "mmt/mesh/skinning.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>

#include "mmt/align/nearest.h"
#include "mmt/core/error.h"

namespace mmt::mesh {

std::vector<raster::SkinInfluence> ComputeSkinWeights(const raster::TriangleMesh& mesh, const std::vector<uint8_t>& vertex_parts,
                                                      const body::BodyModel& model, const SkinOptions& o) {
  const size_t n = mesh.vertices.size();
  if (vertex_parts.size() != n) throw Error("skinning: " + std::to_string(vertex_parts.size()) + " labels for " + std::to_string(n) + " vertices");
  for (size_t v = 0; v < n; ++v)
    if (vertex_parts[v] >= body::kNumParts) throw Error("skinning: vertex " + std::to_string(v) + " has part " + std::to_string(vertex_parts[v]));
  std::vector<raster::SkinInfluence> w(n);
  // Per vertex, the joint nearest it among those its part meets, within reach (-1: none).
  std::vector<int> joint_of(n, -1);
  for (size_t v = 0; v < n; ++v) {
    const uint8_t p = vertex_parts[v];
    w[v] = {{p, p}, {1.0f, 0.0f}};
    const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
    double best = o.reach_m;
    for (int j = 0; j < body::kNumJoints; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      if (p != info.parent_part && p != info.child_part) continue;
      const double dist = (x - model.joint_in_rest[j]).norm();
      if (dist >= best) continue;
      best = dist;
      joint_of[v] = j;
    }
  }
  auto smoothstep = [](double t) {
    t = std::clamp(t, 0.0, 1.0);
    return t * t * (3 - 2 * t);
  };
  // kLabelBoundary: the vertices of each part, to find the nearest of the other part.
  std::array<std::vector<Eigen::Vector3f>, body::kNumParts> by_part;
  std::array<std::unique_ptr<align::NearestIndex>, body::kNumParts> index;
  if (o.scheme == SkinOptions::Scheme::kLabelBoundary) {
    for (size_t v = 0; v < n; ++v) by_part[vertex_parts[v]].push_back(mesh.vertices[v]);
    for (int p = 0; p < body::kNumParts; ++p)
      if (!by_part[p].empty()) index[p] = std::make_unique<align::NearestIndex>(by_part[p]);
  }
  for (size_t v = 0; v < n; ++v) {
    const int j = joint_of[v];
    if (j < 0) continue;
    const body::JointInfo& info = body::JointTable(j);
    const double blend = info.dof == 1 ? o.blend_hinge_m : o.blend_ball_m;
    const Eigen::Vector3d x = mesh.vertices[v].cast<double>();
    double child = 0;
    if (o.scheme == SkinOptions::Scheme::kJointPlane) {
      const double s = (x - model.joint_in_rest[j]).dot(model.rest_from_joint[j].col(2));
      child = smoothstep((s + blend) / (2 * blend));
    } else {
      const bool is_child = vertex_parts[v] == info.child_part;
      const int other = is_child ? info.parent_part : info.child_part;
      if (!index[other]) continue;
      std::vector<int> nn;
      std::vector<float> d2;
      index[other]->Nearest({mesh.vertices[v]}, &nn, &d2);
      const double share = 0.5 * (1 - smoothstep(std::sqrt(static_cast<double>(d2[0])) / blend));
      child = is_child ? 1 - share : share;
    }
    w[v] = {{static_cast<uint8_t>(info.parent_part), static_cast<uint8_t>(info.child_part)},
            {static_cast<float>(1 - child), static_cast<float>(child)}};
  }
  return w;
}

}  // namespace mmt::mesh
