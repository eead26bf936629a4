#include "mmt/raster/mesh_io.h"

#include <gtest/gtest.h>

#include "../support/temp_dir.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"

namespace mmt::raster {
namespace {

TEST(MeshIo, PlyRoundTripKeepsGeometryAndAttributes) {
  testing::TempDir dir;
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.25f, 0.5f, 1.5f}};
  m.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  MeshAttributes a;
  a.normals = {{0, 0, -1}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  a.colors = {{255, 0, 0}, {0, 255, 0}, {0, 0, 255}, {9, 8, 7}};
  a.vertex_float["weight"] = {0.1f, 0.2f, 0.3f, 0.4f};
  a.vertex_uchar["part"] = {1, 2, 3, 4};
  a.face_uchar["part"] = {5, 6, 7, 8};
  WritePly(dir / "m.ply", m, a);
  MeshAttributes b;
  const TriangleMesh n = ReadPly(dir / "m.ply", &b);
  EXPECT_EQ(n.vertices, m.vertices);
  EXPECT_EQ(n.faces, m.faces);
  EXPECT_EQ(b.normals, a.normals);
  EXPECT_EQ(b.colors, a.colors);
  EXPECT_EQ(b.vertex_float["weight"], a.vertex_float["weight"]);
  EXPECT_EQ(b.vertex_uchar["part"], a.vertex_uchar["part"]);
  EXPECT_EQ(b.face_uchar["part"], a.face_uchar["part"]);
}

TEST(MeshIo, ReadsAsciiAndRejectsBadFiles) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "a.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const TriangleMesh m = ReadPly(dir / "a.ply");
  ASSERT_EQ(m.faces.size(), 1u);
  EXPECT_EQ(m.vertices[1], Eigen::Vector3f(1, 0, 0));
  WriteFileAtomic(dir / "b.ply", "not a ply");
  EXPECT_THROW(ReadPly(dir / "b.ply"), InputError);
  WriteFileAtomic(dir / "c.ply",
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n");
  try {
    ReadPly(dir / "c.ply");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmt::raster
