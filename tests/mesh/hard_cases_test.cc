// Hard cases of the surface mesh (issue 7): an arm one voxel from the body, samples exactly at the
// iso-level (degenerate triangles), the three iso-surface extractors against an exact sphere, our
// collapse before remeshing, and CGAL's angle and area smoothing with Ceres. Tolerances per test.

#include <gtest/gtest.h>

#include <cmath>

#include "mmt/core/error.h"
#include "mmt/mesh/surface.h"

namespace mmt {
namespace {

// Crossings of the ray from p along +z (nudged off edges) with the mesh: odd inside, even outside.
int RayCrossings(const raster::TriangleMesh& m, const Eigen::Vector3d& p0) {
  const Eigen::Vector3d p = p0 + Eigen::Vector3d(1.234567e-7, 2.345678e-7, 0);
  int n = 0;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = m.vertices[f[0]].cast<double>(), b = m.vertices[f[1]].cast<double>(), c = m.vertices[f[2]].cast<double>();
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-300) continue;
    const double u = ((p.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (p.y() - a.y())) / det;
    const double v = ((b.x() - a.x()) * (p.y() - a.y()) - (p.x() - a.x()) * (b.y() - a.y())) / det;
    if (u < 0 || v < 0 || u + v > 1) continue;
    n += a.z() + u * (b.z() - a.z()) + v * (c.z() - a.z()) > p.z();
  }
  return n;
}

// A sphere of radius r about the origin, voxelised at its voxel centres in a 30 cm box.
hull::OccupancyGrid SphereGrid(double r, double voxel) {
  const int n = static_cast<int>(std::lround(0.3 / voxel));
  hull::OccupancyGrid g(Eigen::Vector3d::Constant(-0.15), voxel, n, n, n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (g.Center(i, j, k).norm() <= r) g.Set(i, j, k);
  return g;
}

// Mean and largest distance of the mesh's vertices from the sphere of radius r about the origin.
std::pair<double, double> SphereDistance(const raster::TriangleMesh& m, double r) {
  double sum = 0, worst = 0;
  for (const auto& v : m.vertices) {
    const double d = std::abs(v.cast<double>().norm() - r);
    sum += d;
    worst = std::max(worst, d);
  }
  return {sum / m.vertices.size(), worst};
}

// A box "torso" and a box "arm" pressed flat against it with one empty voxel layer between them
// (5 mm voxels). With a wide blur (1 voxel) the blurred gap rises above the level (0.6) and the
// extractors bridge it: one component. Classifying by the voxels keeps the gap: two closed components, no
// self-intersections, and the gap's voxel centres outside the mesh.
TEST(MeshHardCases, ArmOneVoxelFromTheBodyKeepsItsGap) {
  const double voxel = 0.005;
  hull::OccupancyGrid g(Eigen::Vector3d::Zero(), voxel, 52, 34, 62);
  const int gap_i = 28;
  for (int k = 4; k < 58; ++k)
    for (int j = 6; j < 28; ++j)
      for (int i = 6; i < 50; ++i) {
        const bool torso = i < gap_i;
        const bool arm = i > gap_i && i < 42 && j >= 10 && j < 24;
        if (torso || arm) g.Set(i, j, k);
      }
  // The arm's nearest column touches the gap.
  ASSERT_TRUE(g.Get(gap_i + 1, 17, 30));
  ASSERT_FALSE(g.Get(gap_i, 17, 30));

  mesh::SurfaceOptions o;
  o.blur_voxels = 1.0;
  o.target_edge_m = 0.008;
  o.keep_voxel_topology = false;
  EXPECT_EQ(raster::CheckManifold(mesh::MarchingCubes(g, o.blur_voxels, o.iso_method, false)).components, 1) << "the hazard: the gap fills";

  o.keep_voxel_topology = true;
  mesh::SurfaceReport rep;
  const raster::TriangleMesh m = mesh::SurfaceFromOccupancy(g, o, &rep);
  EXPECT_TRUE(rep.closed_manifold);
  EXPECT_EQ(rep.self_intersections, 0);
  EXPECT_EQ(raster::CheckManifold(m).components, 2);
  for (int k = 10; k < 52; k += 6)
    for (int j = 12; j < 23; j += 2) EXPECT_EQ(RayCrossings(m, g.Center(gap_i, j, k)) % 2, 0) << "gap voxel " << j << "," << k << " inside";
  // Inside the arm and the torso is inside.
  EXPECT_EQ(RayCrossings(m, g.Center(36, 17, 30)) % 2, 1);
  EXPECT_EQ(RayCrossings(m, g.Center(15, 17, 30)) % 2, 1);
}

// A sphere's field quantised to 0, 0.5 and 1, so thousands of samples sit exactly at the level:
// unguarded, the extractors put several vertices on one sample and emit zero-area triangles; the
// guard moves each sample off the level, and every extractor then gives a closed 2-manifold with
// no degenerate triangle, which CGAL remeshes into a valid surface.
TEST(MeshHardCases, SamplesAtTheLevelGiveNoDegenerateTriangles) {
  mesh::ScalarVolume v;
  v.nx = v.ny = v.nz = 40;
  v.spacing = 0.005;
  v.origin = Eigen::Vector3d::Constant(-0.1);
  v.values.resize(40 * 40 * 40);
  int at_level = 0;
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const double d = 0.07 - (v.origin + v.spacing * Eigen::Vector3d(i, j, k)).norm();  // signed, inside positive
        const float x = d > 0.004 ? 1.0f : (d > -0.004 ? 0.5f : 0.0f);
        v.at(i, j, k) = x;
        at_level += x == 0.5f;
      }
  ASSERT_GT(at_level, 1000);
  const raster::TriangleMesh raw = mesh::IsoSurface(v, 0.5, mesh::IsoMethod::kFlyingEdges, 0.0);
  EXPECT_GT(mesh::DegenerateFaces(raw, 1e-12), 0) << "the hazard: zero-area triangles";
  for (mesh::IsoMethod method : {mesh::IsoMethod::kFlyingEdges, mesh::IsoMethod::kMarchingCubes, mesh::IsoMethod::kTetrahedra}) {
    SCOPED_TRACE(mesh::IsoMethodName(method));
    const raster::TriangleMesh m = mesh::IsoSurface(v, 0.5, method);
    EXPECT_EQ(mesh::DegenerateFaces(m, 1e-12), 0);
    const raster::ManifoldReport mr = raster::CheckManifold(m);
    EXPECT_TRUE(mr.closed && mr.manifold && mr.oriented);
    EXPECT_EQ(mr.components, 1);
    mesh::SurfaceOptions o;
    o.target_edge_m = 0.008;
    mesh::SurfaceReport rep;
    const raster::TriangleMesh r = mesh::RemeshAndSmooth(m, v.spacing, o, &rep);
    EXPECT_TRUE(rep.closed_manifold);
    EXPECT_EQ(rep.self_intersections, 0);
    EXPECT_EQ(mesh::DegenerateFaces(r, 1e-12), 0);
  }
}

// The three extractors on a 10 cm sphere at 5 mm voxels: closed 2-manifolds within 1 mm of the
// sphere on average (2.5 mm at worst); flying edges and marching cubes share their case table
// (the same number of faces); the tetrahedra give more.
TEST(MeshHardCases, ExtractorsAgreeOnASphere) {
  const double r = 0.1, voxel = 0.005;
  const hull::OccupancyGrid g = SphereGrid(r, voxel);
  std::vector<int> faces;
  for (mesh::IsoMethod method : {mesh::IsoMethod::kFlyingEdges, mesh::IsoMethod::kMarchingCubes, mesh::IsoMethod::kTetrahedra}) {
    SCOPED_TRACE(mesh::IsoMethodName(method));
    const raster::TriangleMesh m = mesh::MarchingCubes(g, 0.6, method);
    const raster::ManifoldReport mr = raster::CheckManifold(m);
    EXPECT_TRUE(mr.closed && mr.manifold && mr.oriented);
    EXPECT_EQ(mr.components, 1);
    const auto [mean, worst] = SphereDistance(m, r);
    EXPECT_LT(mean, 0.001);
    EXPECT_LT(worst, 0.0025);
    faces.push_back(m.num_faces());
  }
  EXPECT_EQ(faces[0], faces[1]);
  EXPECT_GT(faces[2], faces[0]);
  EXPECT_EQ(mesh::ParseIsoMethod("tetrahedra"), mesh::IsoMethod::kTetrahedra);
  EXPECT_THROW(mesh::ParseIsoMethod("dual_contouring"), Error);
}

// Our collapse before remeshing on the sphere's iso-surface: fewer than half the faces, still one
// closed oriented 2-manifold, volume within 1 %, within 1 mm of the sphere on average, no edge
// longer than the bound.
TEST(MeshHardCases, CollapseKeepsAClosedManifold) {
  const double r = 0.1, voxel = 0.005;
  const hull::OccupancyGrid g = SphereGrid(r, voxel);
  const raster::TriangleMesh iso = mesh::MarchingCubes(g, 0.6);
  int collapses = 0;
  const raster::TriangleMesh m = mesh::CollapseShortEdges(iso, 0.005, 0.0133, &collapses);
  EXPECT_GT(collapses, 0);
  EXPECT_LT(m.num_faces(), iso.num_faces() / 2);
  const raster::ManifoldReport mr = raster::CheckManifold(m);
  EXPECT_TRUE(mr.closed && mr.manifold && mr.oriented);
  EXPECT_EQ(mr.components, 1);
  EXPECT_NEAR(raster::SignedVolume(m), raster::SignedVolume(iso), 0.01 * raster::SignedVolume(iso));
  double longest = 0;
  for (const auto& f : m.faces)
    for (int k = 0; k < 3; ++k) longest = std::max(longest, static_cast<double>((m.vertices[f[k]] - m.vertices[f[(k + 1) % 3]]).norm()));
  EXPECT_LT(SphereDistance(m, r).first, 0.001);
  EXPECT_LE(longest, 0.0133 + 1e-6);
}

// CGAL's angle and area smoothing (the area term solved by Ceres) keeps the sphere's surface
// closed and free of self-intersections, within 1 mm of the sphere on average, with volume
// within 3 % and at least as many well-shaped triangles (angles >= 20 degrees) as without it.
TEST(MeshHardCases, AngleAndAreaSmoothingWithCeres) {
  const double r = 0.1, voxel = 0.005;
  const hull::OccupancyGrid g = SphereGrid(r, voxel);
  mesh::SurfaceOptions o;
  o.target_edge_m = 0.01;
  mesh::SurfaceReport plain, smoothed;
  mesh::SurfaceFromOccupancy(g, o, &plain);
  o.angle_area_smoothing_iterations = 2;
  const raster::TriangleMesh m = mesh::SurfaceFromOccupancy(g, o, &smoothed);
  EXPECT_TRUE(smoothed.closed_manifold);
  EXPECT_EQ(smoothed.self_intersections, 0);
  EXPECT_GE(smoothed.min_angle_ok_fraction, plain.min_angle_ok_fraction - 1e-9);
  EXPECT_LT(SphereDistance(m, r).first, 0.001);
  const double volume = 4.0 / 3.0 * M_PI * r * r * r;
  EXPECT_NEAR(raster::SignedVolume(m), volume, 0.03 * volume);
}

}  // namespace
}  // namespace mmt
