#pragma once
// Hull outputs as PLY point clouds (raster::WritePly): surface voxels (x y z, nx ny nz, red green
// blue) and CSPs (x y z, red green blue).

#include <filesystem>
#include <vector>

#include "mmt/hull/csp.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::hull {

void WriteSurfacePly(const SurfaceCloud& surface, const std::filesystem::path& path);  // atomic
void WriteCspPly(const std::vector<Csp>& csps, const std::filesystem::path& path);  // atomic
// Reads a cloud written by WriteSurfacePly (points, normals, colours).
SurfaceCloud ReadSurfacePly(const std::filesystem::path& path);

// Occupancy grid as a small self-describing binary file: a JSON header line
// {"format": "mmt-occupancy-1", "origin": [...], "voxel": v, "dims": [nx, ny, nz]} then the bits,
// x fastest, little-endian 64-bit words.
void WriteOccupancy(const OccupancyGrid& grid, const std::filesystem::path& path);
OccupancyGrid ReadOccupancy(const std::filesystem::path& path);

}  // namespace mmt::hull
