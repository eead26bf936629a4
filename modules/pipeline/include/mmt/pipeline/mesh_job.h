#pragma once
// `mmt mesh`: the surface mesh of a model folder with its part labels and skinning weights
// (docs/mesh.md), as a PLY the renderer and mmt view read.

#include <filesystem>

#include "mmt/mesh/surface.h"

namespace mmt::pipeline {

// Reads MODELDIR (model.yaml, voxels.occ, parts.ply), writes `out` (default MODELDIR/mesh.ply):
// positions, normals, per-vertex part, skin_part0/1 and skin_weight0/1, per-face part.
mesh::SurfaceReport MeshModelFolder(const std::filesystem::path& model_dir, const mesh::SurfaceOptions& options,
                                    const std::filesystem::path& out = {});

}  // namespace mmt::pipeline
