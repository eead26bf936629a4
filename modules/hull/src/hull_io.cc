#include "mmt/hull/hull_io.h"

#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstring>
#include <nlohmann/json.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::hull {

void WriteSurfacePly(const SurfaceCloud& s, const std::filesystem::path& path) {
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  cloud.resize(s.points.size());
  for (size_t i = 0; i < s.points.size(); ++i) {
    auto& p = cloud[i];
    p.x = s.points[i].x();
    p.y = s.points[i].y();
    p.z = s.points[i].z();
    p.normal_x = s.normals[i].x();
    p.normal_y = s.normals[i].y();
    p.normal_z = s.normals[i].z();
    if (!s.colors.empty()) {
      p.r = s.colors[i][0];
      p.g = s.colors[i][1];
      p.b = s.colors[i][2];
    }
  }
  AtomicOutputFile out(path);
  if (cloud.empty()) {
    // PCL refuses to write an empty cloud; an empty PLY is still a valid answer.
    WriteFileAtomic(out.temp_path(), "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  } else if (pcl::io::savePLYFileBinary(out.temp_path().string(), cloud) != 0) {
    throw Error(path.string() + ": PLY write failed");
  }
  out.Commit();
}

void WriteCspPly(const std::vector<Csp>& csps, const std::filesystem::path& path) {
  pcl::PointCloud<pcl::PointXYZRGB> cloud;
  cloud.resize(csps.size());
  for (size_t i = 0; i < csps.size(); ++i) {
    cloud[i].x = csps[i].point.x();
    cloud[i].y = csps[i].point.y();
    cloud[i].z = csps[i].point.z();
    cloud[i].r = csps[i].color[0];
    cloud[i].g = csps[i].color[1];
    cloud[i].b = csps[i].color[2];
  }
  AtomicOutputFile out(path);
  if (cloud.empty()) {
    WriteFileAtomic(out.temp_path(), "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  } else if (pcl::io::savePLYFileBinary(out.temp_path().string(), cloud) != 0) {
    throw Error(path.string() + ": PLY write failed");
  }
  out.Commit();
}

SurfaceCloud ReadSurfacePly(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) ThrowInputError(path.string(), 0, "", "no such file");
  pcl::PointCloud<pcl::PointXYZRGBNormal> cloud;
  // PCL's reader warns about the camera element its own writer adds; errors still show.
  const pcl::console::VERBOSITY_LEVEL level = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  const int read = pcl::io::loadPLYFile(path.string(), cloud);
  pcl::console::setVerbosityLevel(level);
  if (read != 0) ThrowInputError(path.string(), 0, "", "cannot be read as a PLY point cloud");
  SurfaceCloud s;
  for (const auto& p : cloud) {
    s.points.emplace_back(p.x, p.y, p.z);
    s.normals.emplace_back(p.normal_x, p.normal_y, p.normal_z);
    s.colors.emplace_back(p.r, p.g, p.b);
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
