#include "mmt/hull/hull_io.h"

#include <cstring>
#include <nlohmann/json.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::hull {

// Hull clouds are PLY point clouds of raster::WritePly (the one PLY writer: x y z, nx ny nz, red
// green blue, as MeshLab, CloudCompare, Open3D and PCL read them; docs/formats.md).
void WriteSurfacePly(const SurfaceCloud& s, const std::filesystem::path& path) {
  if (s.normals.size() != s.points.size() || (!s.colors.empty() && s.colors.size() != s.points.size())) {
    throw Error(path.string() + ": the surface to write has " + std::to_string(s.points.size()) + " points but " + std::to_string(s.normals.size()) +
                " normals and " + std::to_string(s.colors.size()) + " colours");
  }
  raster::TriangleMesh cloud;
  raster::MeshAttributes a;
  for (size_t i = 0; i < s.points.size(); ++i) {
    cloud.vertices.push_back(s.points[i]);
    a.normals.push_back(s.normals[i]);
    if (!s.colors.empty()) a.colors.emplace_back(s.colors[i][0], s.colors[i][1], s.colors[i][2]);
  }
  raster::WritePly(path, cloud, a);
}

void WriteCspPly(const std::vector<Csp>& csps, const std::filesystem::path& path) {
  raster::TriangleMesh cloud;
  raster::MeshAttributes a;
  for (const Csp& c : csps) {
    cloud.vertices.push_back(c.point);
    a.colors.push_back(c.color);
  }
  raster::WritePly(path, cloud, a);
}

SurfaceCloud ReadSurfacePly(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowInputError(path.string(), 0, "", "no such file");
  raster::MeshAttributes a;
  const raster::TriangleMesh cloud = raster::ReadPly(path, &a);
  SurfaceCloud s;
  for (size_t i = 0; i < cloud.vertices.size(); ++i) {
    s.points.push_back(cloud.vertices[i]);
    s.normals.push_back(a.normals.empty() ? Eigen::Vector3f::Zero() : a.normals[i]);
    s.colors.push_back(a.colors.empty() ? Eigen::Matrix<uint8_t, 3, 1>::Zero() : a.colors[i]);
  }
  return s;
}

void WriteOccupancy(const OccupancyGrid& g, const std::filesystem::path& path) {
  nlohmann::json h;
  h["format"] = "mmt-occupancy-1";
  h["origin"] = {g.origin.x(), g.origin.y(), g.origin.z()};
  h["voxel"] = g.voxel;
  h["dims"] = {g.nx, g.ny, g.nz};
  std::string out = h.dump() + "\n";
  const size_t start = out.size();
  out.resize(start + g.bits.size() * 8);
  std::memcpy(out.data() + start, g.bits.data(), g.bits.size() * 8);
  WriteFileAtomic(path, out);
}

OccupancyGrid ReadOccupancy(const std::filesystem::path& path) {
  const std::string data = ReadTextFile(path);
  const size_t nl = data.find('\n');
  if (nl == std::string::npos) ThrowInputError(path.string(), 1, "header", "no header line");
  const auto h = nlohmann::json::parse(data.substr(0, nl), nullptr, false);
  if (h.is_discarded() || h.value("format", "") != "mmt-occupancy-1") ThrowInputError(path.string(), 1, "format", "not an mmt occupancy grid");
  try {
    OccupancyGrid g(Eigen::Vector3d(h["origin"][0], h["origin"][1], h["origin"][2]), h["voxel"].get<double>(), h["dims"][0].get<int>(),
                    h["dims"][1].get<int>(), h["dims"][2].get<int>());
    if (data.size() - nl - 1 != g.bits.size() * 8) ThrowInputError(path.string(), 0, "bits", "size does not match the dims (truncated?)");
    std::memcpy(g.bits.data(), data.data() + nl + 1, g.bits.size() * 8);
    return g;
  } catch (const nlohmann::json::exception& e) {
    ThrowInputError(path.string(), 1, "header", e.what());
  }
}

}  // namespace mmt::hull
