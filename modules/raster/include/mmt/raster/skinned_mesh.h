#pragma once
// The skinned mesh: the one type of the articulated surface every stage shares (the synthetic
// subject's truth/subject.ply, `mmt mesh`'s mesh.ply, the renderer's input, the viewer's
// overlay), its linear blend skinning, and its PLY file (docs/formats.md): vertex properties
// `part`, `skin_part0`/`skin_part1` (uchar) and `skin_weight0`/`skin_weight1` (float), normals and
// colours when present, face property `part`.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/core/rigid.h"
#include "mmt/raster/mesh.h"

namespace mmt::raster {

// Up to two part influences of a vertex: rigid (one part, weight 1) away from the joints, blended
// across them; the weights sum to one.
struct SkinInfluence {
  std::array<uint8_t, 2> part{0, 0};
  std::array<float, 2> weight{1.0f, 0.0f};
  // The part of the larger weight (the first on a tie).
  uint8_t Dominant() const { return weight[0] >= weight[1] ? part[0] : part[1]; }
};

// World from part, per part: body::WorldFromParts of a pose.
using PartTransforms = std::array<Rigid3d, body::kNumParts>;

// v = w0 T_p0 v_rest + w1 T_p1 v_rest, in float (the transforms cast once). With `rest_normals`
// and `normals`, the normals too: rotated where a vertex is rigid, blended and normalised where
// two parts share it.
void Skin(const std::vector<Eigen::Vector3f>& rest, const std::vector<SkinInfluence>& skin, const PartTransforms& parts,
          std::vector<Eigen::Vector3f>* vertices, const std::vector<Eigen::Vector3f>* rest_normals = nullptr,
          std::vector<Eigen::Vector3f>* normals = nullptr);

struct SkinnedMesh {
  TriangleMesh rest;  // the rest pose
  std::vector<SkinInfluence> skin;  // per vertex
  std::vector<uint8_t> face_part;  // per face: its part
  std::vector<uint8_t> vertex_part;  // per vertex: its own part label (empty when a file has none)
  std::vector<Eigen::Vector3f> normals;  // rest normals (empty when a file has none)
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // per vertex (empty when a file has none)

  // The vertices skinned by per-part transforms.
  std::vector<Eigen::Vector3f> Posed(const PartTransforms& parts) const;
};

// Reads a skinned mesh's PLY. Throws InputError naming the file and the property that is missing
// or wrong (`hint` ends the message for a missing file, e.g. how to make it).
SkinnedMesh ReadSkinnedMesh(const std::filesystem::path& ply, const std::string& hint = "");

// Writes it atomically (normals, colours and vertex parts when the mesh has them).
void WriteSkinnedMesh(const std::filesystem::path& ply, const SkinnedMesh& mesh);

}  // namespace mmt::raster
