#pragma once
// Skinning weights on the nine parts (docs/mesh.md); the skinning itself, the type and the file are
// raster/skinned_mesh.h's.
//
// A vertex labelled with part p is rigid with p away from its joints. Near a joint j between
// parts a (parent) and b (child) (within `reach_m` of its centre, the nearest such joint), a
// vertex labelled a or b blends with the other part of the pair, by one of two schemes:
//   kLabelBoundary (the default): across the boundary the labels draw, whatever its shape: the
//     other part's weight is 0.5 (1 - smoothstep(d / blend)), d the distance to the nearest vertex
//     labelled with it: one half on the boundary, none `blend` away. A vertex keeps the part its
//     label gives it, so the parts move as the labels cut them.
//   kJointPlane (the earlier one): across the joint's plane (through the joint centre, normal to
//     the child's bone), w_b = smoothstep((s + blend) / (2 blend)), s = (x - c_j) . z_j, whatever
//     the vertex's label: a vertex labelled a beyond the plane moves wholly with b.
// At most two influences a vertex (the format of the synthetic world's truth/subject.ply:
// skin_part0/1, skin_weight0/1).

#include <array>
#include <cstdint>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/raster/mesh.h"
#include "mmt/raster/skinned_mesh.h"

namespace mmt::mesh {

struct SkinOptions {
  enum class Scheme { kLabelBoundary, kJointPlane };
  // bench render's decomposition on paper_area.yaml (docs/rendering.md): with the true parts and
  // joints the joint plane scored 23.04 dB, the label boundary 24.93, the true weights 29.20.
  Scheme scheme = Scheme::kLabelBoundary;
  double blend_hinge_m = 0.03;  // half-width of the blend across an elbow or knee
  double blend_ball_m = 0.04;  // across a shoulder or hip
  double reach_m = 0.15;  // vertices farther than this from the joint centre stay rigid
};

// Per vertex, its two influences (the same part twice where it is rigid).
std::vector<raster::SkinInfluence> ComputeSkinWeights(const raster::TriangleMesh& mesh, const std::vector<uint8_t>& vertex_parts,
                                                      const body::BodyModel& model, const SkinOptions& options = {});

}  // namespace mmt::mesh
