#pragma once
// PLY (binary little-endian) for meshes with per-vertex and per-face attributes; MeshLab,
// CloudCompare, ParaView (vtkPLYReader), CGAL and PCL read it.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/raster/mesh.h"

namespace mmt::raster {

struct MeshAttributes {
  std::vector<Eigen::Vector3f> normals;  // nx ny nz, empty or #V
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // red green blue, empty or #V
  std::map<std::string, std::vector<float>> vertex_float;  // extra float properties, each #V
  std::map<std::string, std::vector<uint8_t>> vertex_uchar;  // extra uchar properties, each #V
  std::map<std::string, std::vector<uint8_t>> face_uchar;  // extra uchar properties, each #F
};

// Writes atomically. Properties appear in the order: x y z, normals, colours, float, uchar.
void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh, const MeshAttributes& attributes = {});

// Reads what WritePly writes (and any binary little-endian or ASCII PLY with float/double/uchar/
// int vertex properties and triangle faces). Throws InputError naming the file and field.
TriangleMesh ReadPly(const std::filesystem::path& path, MeshAttributes* attributes = nullptr);
// The same from the file's bytes; `file` names it in errors.
TriangleMesh ParsePly(std::string_view bytes, const std::string& file, MeshAttributes* attributes = nullptr);

}  // namespace mmt::raster
