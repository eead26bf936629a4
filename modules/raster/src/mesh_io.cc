#include "mmt/raster/mesh_io.h"

#include <cmath>
#include <cstring>
#include <sstream>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::raster {
namespace {

template <typename T>
void Put(std::string* out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out->append(b, sizeof(T));
}

struct Property {
  std::string name, type;
  bool list = false;
  std::string count_type;
};

int TypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

double Get(const char* p, const std::string& t) {
  if (t == "char" || t == "int8") return *reinterpret_cast<const int8_t*>(p);
  if (t == "uchar" || t == "uint8") return *reinterpret_cast<const uint8_t*>(p);
  int16_t s;
  uint16_t us;
  int32_t i;
  uint32_t ui;
  float f;
  double d;
  if (t == "short" || t == "int16") return std::memcpy(&s, p, 2), s;
  if (t == "ushort" || t == "uint16") return std::memcpy(&us, p, 2), us;
  if (t == "int" || t == "int32") return std::memcpy(&i, p, 4), i;
  if (t == "uint" || t == "uint32") return std::memcpy(&ui, p, 4), ui;
  if (t == "float" || t == "float32") return std::memcpy(&f, p, 4), f;
  std::memcpy(&d, p, 8);
  return d;
}

}  // namespace

void WritePly(const std::filesystem::path& path, const TriangleMesh& mesh, const MeshAttributes& a) {
  const size_t nv = mesh.vertices.size(), nf = mesh.faces.size();
  auto check = [&](size_t n, size_t want, const std::string& what) {
    if (n != 0 && n != want)
      throw Error(path.string() + ": attribute " + what + " has " + std::to_string(n) + " values, expected " + std::to_string(want));
  };
  check(a.normals.size(), nv, "normals");
  check(a.colors.size(), nv, "colors");
  for (const auto& [k, v] : a.vertex_float) check(v.size(), nv, k);
  for (const auto& [k, v] : a.vertex_uchar) check(v.size(), nv, k);
  for (const auto& [k, v] : a.face_uchar) check(v.size(), nf, k);
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by mmt\nelement vertex " + std::to_string(nv) +
                    "\nproperty float x\nproperty float y\nproperty float z\n";
  if (!a.normals.empty()) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!a.colors.empty()) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  for (const auto& [k, v] : a.vertex_float) out += "property float " + k + "\n";
  for (const auto& [k, v] : a.vertex_uchar) out += "property uchar " + k + "\n";
  // A point cloud (no faces, no face properties) has no face element.
  const bool faces = nf > 0 || !a.face_uchar.empty();
  if (faces) out += "element face " + std::to_string(nf) + "\nproperty list uchar int vertex_indices\n";
  for (const auto& [k, v] : a.face_uchar) out += "property uchar " + k + "\n";
  out += "end_header\n";
  out.reserve(out.size() + nv * 40 + nf * 16);
  for (size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) Put(&out, mesh.vertices[i][k]);
    if (!a.normals.empty()) {
      for (int k = 0; k < 3; ++k) Put(&out, a.normals[i][k]);
    }
    if (!a.colors.empty()) {
      for (int k = 0; k < 3; ++k) Put(&out, a.colors[i][k]);
    }
    for (const auto& [k, v] : a.vertex_float) Put(&out, v[i]);
    for (const auto& [k, v] : a.vertex_uchar) Put(&out, v[i]);
  }
  for (size_t f = 0; f < nf; ++f) {
    Put<uint8_t>(&out, 3);
    for (int k = 0; k < 3; ++k) Put<int32_t>(&out, mesh.faces[f][k]);
    for (const auto& [k, v] : a.face_uchar) Put(&out, v[f]);
  }
  WriteFileAtomic(path, out);
}

TriangleMesh ReadPly(const std::filesystem::path& path, MeshAttributes* attributes) {
  return ParsePly(ReadTextFile(path), path.string(), attributes);
}

namespace {

// A property's value as what it is stored into, refused (not cast) when it does not fit (found by
// fuzz_ply: 7.8e7 as a colour byte).
uint8_t AsByte(double v, const std::string& file, const std::string& field) {
  if (!(v >= 0 && v <= 255)) ThrowInputError(file, 0, field, "value " + std::to_string(v) + " is not a byte (0-255)");
  return static_cast<uint8_t>(v);
}

float AsFloat(double v, const std::string& file, const std::string& field) {
  if (!(std::abs(v) <= 3.4e38)) ThrowInputError(file, 0, field, "value " + std::to_string(v) + " is not a finite float");
  return static_cast<float>(v);
}

}  // namespace

TriangleMesh ParsePly(std::string_view bytes, const std::string& file, MeshAttributes* attributes) {
  const std::string data(bytes);
  const size_t end = data.find("end_header");
  if (data.rfind("ply", 0) != 0 || end == std::string::npos) ThrowInputError(file, 1, "header", "not a PLY file (no 'ply' ... 'end_header')");
  const size_t body = data.find('\n', end) + 1;
  std::istringstream hs(data.substr(0, end));
  std::string line, format;
  std::vector<std::pair<std::string, size_t>> elements;
  std::map<std::string, std::vector<Property>> props;
  int lineno = 0;
  while (std::getline(hs, line)) {
    ++lineno;
    const auto t = SplitWhitespace(line);
    if (t.empty()) continue;
    if (t[0] == "format" && t.size() >= 2) format = std::string(t[1]);
    if (t[0] == "element" && t.size() == 3) {
      long long n = 0;
      if (!ParseInteger(t[2], &n) || n < 0) ThrowInputError(file, lineno, "element", "bad count");
      // Every element takes at least a byte: a larger count is a damaged header, not a reason to
      // allocate (or loop) that much.
      if (static_cast<unsigned long long>(n) > data.size())
        ThrowInputError(file, lineno, "element " + std::string(t[1]), "count larger than the file");
      elements.emplace_back(std::string(t[1]), static_cast<size_t>(n));
    }
    if (t[0] == "property") {
      if (elements.empty()) ThrowInputError(file, lineno, "property", "before any element");
      Property p;
      if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        p.count_type = std::string(t[2]);
        p.type = std::string(t[3]);
        p.name = std::string(t[4]);
      } else if (t.size() == 3) {
        p.type = std::string(t[1]);
        p.name = std::string(t[2]);
      } else {
        ThrowInputError(file, lineno, "property", "malformed");
      }
      if (TypeSize(p.type) == 0 || (p.list && TypeSize(p.count_type) == 0)) ThrowInputError(file, lineno, "property " + p.name, "unknown type");
      props[elements.back().first].push_back(p);
    }
  }
  const bool ascii = format == "ascii";
  if (!ascii && format != "binary_little_endian")
    ThrowInputError(file, 2, "format", "'" + format + "' is not supported (ascii or binary_little_endian)");
  TriangleMesh mesh;
  MeshAttributes a;
  size_t pos = body;
  std::istringstream as(ascii ? data.substr(body) : std::string());
  auto read = [&](const std::string& type, const std::string& field) -> double {
    if (ascii) {
      double v;
      if (!(as >> v)) ThrowInputError(file, 0, field, "truncated data");
      return v;
    }
    const int sz = TypeSize(type);
    if (pos + sz > data.size()) ThrowInputError(file, 0, field, "truncated data");
    const double v = Get(data.data() + pos, type);
    pos += sz;
    return v;
  };
  for (const auto& [name, count] : elements) {
    const auto& ps = props[name];
    if (name == "vertex") {
      mesh.vertices.resize(count);
      for (size_t i = 0; i < count; ++i) {
        Eigen::Vector3f n = Eigen::Vector3f::Zero();
        Eigen::Matrix<uint8_t, 3, 1> c = Eigen::Matrix<uint8_t, 3, 1>::Zero();
        bool has_n = false, has_c = false;
        for (const auto& p : ps) {
          if (p.list) ThrowInputError(file, 0, "vertex." + p.name, "list properties on vertices are not supported");
          const double v = read(p.type, "vertex." + p.name);
          const std::string field = "vertex " + std::to_string(i) + " " + p.name;
          if (p.name == "x")
            mesh.vertices[i].x() = AsFloat(v, file, field);
          else if (p.name == "y")
            mesh.vertices[i].y() = AsFloat(v, file, field);
          else if (p.name == "z")
            mesh.vertices[i].z() = AsFloat(v, file, field);
          else if (p.name == "nx" || p.name == "ny" || p.name == "nz")
            n[p.name[1] - 'x'] = AsFloat(v, file, field), has_n = true;
          else if (p.name == "red")
            c[0] = AsByte(v, file, field), has_c = true;
          else if (p.name == "green")
            c[1] = AsByte(v, file, field);
          else if (p.name == "blue")
            c[2] = AsByte(v, file, field);
          else if (p.type == "uchar" || p.type == "uint8")
            a.vertex_uchar[p.name].push_back(AsByte(v, file, field));
          else
            a.vertex_float[p.name].push_back(AsFloat(v, file, field));
        }
        if (has_n) a.normals.push_back(n);
        if (has_c) a.colors.push_back(c);
      }
    } else if (name == "face") {
      mesh.faces.resize(count);
      for (size_t i = 0; i < count; ++i) {
        for (const auto& p : ps) {
          if (p.list) {
            const double n = read(p.count_type, "face." + p.name);
            if (n != 3) ThrowInputError(file, 0, "face " + std::to_string(i), "has " + std::to_string(n) + " vertices; only triangles are read");
            for (int k = 0; k < 3; ++k) {
              const double idx = read(p.type, "face." + p.name);
              if (idx < 0 || idx >= static_cast<double>(mesh.vertices.size()))
                ThrowInputError(file, 0, "face " + std::to_string(i), "vertex index out of range");
              mesh.faces[i][k] = static_cast<int>(idx);
            }
          } else {
            const double v = read(p.type, "face." + p.name);
            a.face_uchar[p.name].push_back(AsByte(v, file, "face " + std::to_string(i) + " " + p.name));
          }
        }
      }
    } else {
      for (size_t i = 0; i < count; ++i) {
        for (const auto& p : ps) {
          const double n = p.list ? read(p.count_type, name) : 1;
          if (!(n >= 0 && n <= 1e6)) ThrowInputError(file, 0, name + "." + p.name, "list length " + std::to_string(n));
          for (int k = 0; k < static_cast<int>(n); ++k) read(p.type, name);
        }
      }
    }
  }
  // Faces must be triangles of vertices the file has, whatever the order of its elements (found by
  // fuzz_ply: a face element without vertex indices, or a second vertex element, left faces
  // naming vertices that do not exist).
  size_t face_elements = 0, vertex_elements = 0;
  bool face_indices = false;
  for (const auto& [name, count] : elements) {
    face_elements += name == "face";
    vertex_elements += name == "vertex";
  }
  for (const auto& p : props["face"]) face_indices = face_indices || p.list;
  if (face_elements > 1 || vertex_elements > 1) ThrowInputError(file, 0, "element", "vertex or face appears twice");
  if (!mesh.faces.empty() && !face_indices) ThrowInputError(file, 0, "face", "no vertex index list");
  for (size_t i = 0; i < mesh.faces.size(); ++i)
    for (int k = 0; k < 3; ++k)
      if (mesh.faces[i][k] < 0 || mesh.faces[i][k] >= static_cast<int>(mesh.vertices.size())) {
        ThrowInputError(file, 0, "face " + std::to_string(i), "vertex index out of range");
      }
  if (attributes) *attributes = std::move(a);
  return mesh;
}

}  // namespace mmt::raster
