#pragma once
// Skinning weights on the nine parts and linear blend skinning to any pose of the 22-DOF model
// (docs/mesh.md).
//
// A vertex labelled with part p is rigid with p away from its joints. Across a joint j between
// parts a (parent) and b (child), within `blend_m` of the joint's plane (through the joint
// centre, normal to the child's bone), the weight moves smoothly from a to b:
//   w_b = smoothstep((s + blend) / (2 blend)),  s = (x - c_j) . z_j (along the child's bone),
// for vertices labelled a or b within `reach_m` of the centre. At most two influences a vertex
// (the format of the synthetic world's truth/subject.ply: skin_part0/1, skin_weight0/1).

#include <array>
#include <cstdint>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/raster/mesh.h"

namespace mmt::mesh {

struct SkinOptions {
  double blend_hinge_m = 0.03;  // half-width of the blend across an elbow or knee
  double blend_ball_m = 0.04;   // across a shoulder or hip
  double reach_m = 0.15;        // vertices farther than this from the joint centre stay rigid
};

struct SkinWeights {
  std::vector<std::array<uint8_t, 2>> part;  // per vertex, two parts (equal when rigid)
  std::vector<std::array<float, 2>> weight;  // summing to 1
};

SkinWeights ComputeSkinWeights(const raster::TriangleMesh& mesh, const std::vector<uint8_t>& vertex_parts,
                               const body::BodyModel& model, const SkinOptions& options = {});

// v = sum_k w_k world_from_part_k(pose) v_rest.
void SkinMesh(const raster::TriangleMesh& rest, const SkinWeights& weights, const body::BodyModel& model,
              const body::Pose& pose, std::vector<Eigen::Vector3f>* vertices);

}  // namespace mmt::mesh
