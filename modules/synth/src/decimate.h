#pragma once

#include "mmt/raster/mesh.h"

namespace mmt::synth {

// Simplifies a closed oriented 2-manifold to about `target_faces` faces, keeping it one.
raster::TriangleMesh Decimate(const raster::TriangleMesh& mesh, int target_faces);

}  // namespace mmt::synth
