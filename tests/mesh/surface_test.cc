// Surface meshes from voxel models against exact shapes (spheres and capsules voxelised at their
// centres), with the tolerances stated per test.

#include <gtest/gtest.h>

#include <cmath>

#include "mmt/core/error.h"
#include "mmt/mesh/surface.h"

namespace mmt {
namespace {

// Voxels (voxel centres) inside any of the spheres (centre, radius).
hull::OccupancyGrid Spheres(const std::vector<std::pair<Eigen::Vector3d, double>>& spheres, double voxel, double half = 0.2) {
  const int n = static_cast<int>(std::ceil(2 * half / voxel));
  hull::OccupancyGrid g(Eigen::Vector3d::Constant(-half), voxel, n, n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = g.Center(i, j, k);
        for (const auto& [centre, r] : spheres)
          if ((c - centre).norm() <= r) {
            g.Set(i, j, k);
            break;
          }
      }
  return g;
}

// The surface at 8 mm edges, checked closed and free of self-intersections.
raster::TriangleMesh CheckedSurface(const hull::OccupancyGrid& grid, mesh::SurfaceReport* rep) {
  mesh::SurfaceOptions o;
  o.target_edge_m = 0.008;
  raster::TriangleMesh m = mesh::SurfaceFromOccupancy(grid, o, rep);
  EXPECT_TRUE(rep->closed_manifold);
  EXPECT_EQ(rep->self_intersections, 0);
  return m;
}

// A 10 cm sphere at 5 mm voxels: closed manifold, no self-intersections, within 1 mm of the
// sphere on average and 2.5 mm at worst, volume within 3 %, 95 % of the triangles with angles
// of 20 degrees or more.
TEST(Surface, SphereAtFiveMillimetres) {
  const double r = 0.1;
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = CheckedSurface(Spheres({{Eigen::Vector3d::Zero(), r}}, 0.005), &rep);
  const raster::ManifoldReport mr = raster::CheckManifold(m);
  EXPECT_TRUE(mr.closed && mr.manifold && mr.oriented);
  EXPECT_EQ(mr.components, 1);
  double sum = 0, worst = 0;
  for (const auto& v : m.vertices) {
    const double d = std::abs(v.cast<double>().norm() - r);
    sum += d;
    worst = std::max(worst, d);
  }
  EXPECT_LT(sum / m.vertices.size(), 0.001);
  EXPECT_LT(worst, 0.0025);
  const double volume = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(raster::SignedVolume(m), volume, 0.03 * volume);
  EXPECT_GT(rep.min_angle_ok_fraction, 0.95);
  EXPECT_GT(rep.mc_faces, 0);
}

// A target edge given in millimetres where metres are expected is refused before CGAL runs.
TEST(Surface, TargetEdgeInTheWrongUnitsIsRefused) {
  const auto grid = Spheres({{Eigen::Vector3d::Zero(), 0.05}}, 0.005, 0.1);
  mesh::SurfaceOptions o;
  o.target_edge_m = 10.0;  // "10 mm"
  try {
    mesh::SurfaceFromOccupancy(grid, o, nullptr);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("target_edge_m"), std::string::npos) << e.what();
  }
  o.target_edge_m = 1e-5;
  EXPECT_THROW(mesh::SurfaceFromOccupancy(grid, o, nullptr), Error);
}

// A spurious blob beside the body stays a separate closed component (no bridge, no
// self-intersection); an empty model is an error.
TEST(Surface, SpuriousBlobAndEmptyModel) {
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = CheckedSurface(Spheres({{Eigen::Vector3d::Zero(), 0.08}, {Eigen::Vector3d(0.14, 0, 0), 0.015}}, 0.005), &rep);
  EXPECT_EQ(raster::CheckManifold(m).components, 2);
  hull::OccupancyGrid empty(Eigen::Vector3d::Zero(), 0.01, 4, 4, 4);
  EXPECT_THROW(mesh::SurfaceFromOccupancy(empty, mesh::SurfaceOptions{}, nullptr), Error);
}

// Specks (a stray voxel, a pair of them) apart from the body are dropped, where remeshing would
// leave a few triangles of half a millimetre; the body and a real blob stay.
TEST(Surface, SpecksAreDropped) {
  auto grid = Spheres({{Eigen::Vector3d::Zero(), 0.08}, {Eigen::Vector3d(0.14, 0, 0), 0.015}}, 0.005);
  const auto voxel = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = (p - grid.origin) / grid.voxel;
    grid.Set(static_cast<int>(q.x()), static_cast<int>(q.y()), static_cast<int>(q.z()));
  };
  voxel(Eigen::Vector3d(0, 0.15, 0));
  voxel(Eigen::Vector3d(0, -0.15, 0.1));
  voxel(Eigen::Vector3d(0.005, -0.15, 0.1));
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = CheckedSurface(grid, &rep);
  EXPECT_EQ(rep.components_removed, 2);
  EXPECT_EQ(raster::CheckManifold(m).components, 2) << "the body and the blob";
  for (const auto& v : m.vertices) EXPECT_LT(std::abs(v.y()), 0.1) << "no vertex of a speck";
  // Off, they are kept.
  mesh::SurfaceOptions o;
  o.target_edge_m = 0.008;
  o.min_component_area = 0;
  mesh::SurfaceReport kept;
  EXPECT_EQ(raster::CheckManifold(mesh::SurfaceFromOccupancy(grid, o, &kept)).components, 4);
  EXPECT_EQ(kept.components_removed, 0);
}

}  // namespace
}  // namespace mmt

namespace mmt {
namespace {

// Voxelising the sphere's mesh gives the sphere's volume (within 3 %); the distance of a mesh to
// itself is zero and to a copy grown by 2 mm is 2 mm (within 0.2 mm on average, the chords of
// the grown copy's triangles apart).
TEST(Surface, VoxelizeAndDistance) {
  const double r = 0.1;
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = CheckedSurface(Spheres({{Eigen::Vector3d::Zero(), r}}, 0.005), &rep);
  const hull::OccupancyGrid g = mesh::VoxelizeMesh(m, 0.004);
  EXPECT_NEAR(g.Volume(), raster::SignedVolume(m), 0.03 * raster::SignedVolume(m));
  EXPECT_NEAR(mesh::MeshDistance(m, m).max_m, 0.0, 1e-9);
  raster::TriangleMesh grown = m;
  for (auto& v : grown.vertices) v *= static_cast<float>((r + 0.002) / r);
  const mesh::SurfaceDistance d = mesh::MeshDistance(m, grown);
  EXPECT_NEAR(d.mean_m, 0.002, 0.0002);
  EXPECT_LT(d.max_m, 0.0025);
}

}  // namespace
}  // namespace mmt
