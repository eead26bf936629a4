#include "mmt/raster/rasterizer.h"

#include <gtest/gtest.h>

#include <random>

#include "../support/raycast.h"
#include "mmt/raster/mesh.h"

namespace mmt::raster {
namespace {

capture::Camera TestCamera(int w = 96, int h = 72) {
  capture::Camera c;
  c.width = w;
  c.height = h;
  c.fx = c.fy = 80;
  c.cx = 0.5 * (w - 1);
  c.cy = 0.5 * (h - 1);
  c.cam_from_world = capture::LookAt({0, -3, 0.2}, {0, 0, 0});
  return c;
}

// A closed octahedron with random jitter, counter-clockwise faces seen from outside.
TriangleMesh Octahedron(double r, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.15f, 0.15f);
  TriangleMesh m;
  const float rf = static_cast<float>(r);
  m.vertices = {{rf, 0, 0}, {-rf, 0, 0}, {0, rf, 0}, {0, -rf, 0}, {0, 0, rf}, {0, 0, -rf}};
  for (auto& v : m.vertices) v += Eigen::Vector3f(u(rng), u(rng), u(rng)) * rf;
  m.faces = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

// Subdivides every face into four, `levels` times: many triangles sharing edges.
TriangleMesh Subdivide(TriangleMesh m, int levels) {
  for (int l = 0; l < levels; ++l) {
    TriangleMesh n;
    n.vertices = m.vertices;
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      n.vertices.push_back(0.5f * (m.vertices[a] + m.vertices[b]));
      return mid[key] = static_cast<int>(n.vertices.size()) - 1;
    };
    for (const auto& f : m.faces) {
      const int ab = midpoint(f[0], f[1]), bc = midpoint(f[1], f[2]), ca = midpoint(f[2], f[0]);
      n.faces.push_back({f[0], ab, ca});
      n.faces.push_back({ab, f[1], bc});
      n.faces.push_back({ca, bc, f[2]});
      n.faces.push_back({ab, bc, ca});
    }
    m = n;
  }
  return m;
}

// Every pixel centre of the rasterised mesh against a ray cast through it: how many disagree on
// coverage, and how many are covered; with `depths`, equal depth where both see the mesh.
struct RayCastAgreement {
  int mismatches = 0, covered = 0;
};
RayCastAgreement CompareWithRayCast(const capture::Camera& cam, const TriangleMesh& mesh, bool depths) {
  Rasterizer r;
  r.Reset(cam.width, cam.height);
  r.Draw(cam, mesh.vertices, mesh.faces);
  std::vector<int> all(mesh.faces.size());
  std::iota(all.begin(), all.end(), 0);
  RayCastAgreement a;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      const testing::RayHit hit = testing::CastPixel(cam, mesh.vertices, mesh.faces, x, y, all);
      const int face = r.Face(y * cam.width + x, 0);
      a.covered += face >= 0;
      if ((hit.face >= 0) != (face >= 0)) {
        ++a.mismatches;
      } else if (face >= 0 && depths) {
        // Same surface point: equal depth (camera z), to what snapping vertices to 1/1024 px moves
        // a slanted surface (1e-4 relative at this camera's 80 px focal length).
        const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
        const double z = (cam.cam_from_world * (ray.origin + hit.t * ray.direction)).z();
        EXPECT_NEAR(r.Depth(y * cam.width + x, 0), z, 1e-4 * z);
      }
    }
  }
  return a;
}

TEST(Rasterizer, CentreSamplesAreExactlyTheRayCastCoverage) {
  const capture::Camera cam = TestCamera();
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const TriangleMesh mesh = Subdivide(Octahedron(0.8, seed), 3);  // 512 faces sharing edges
    const RayCastAgreement a = CompareWithRayCast(cam, mesh, true);
    // Disagreement is possible only for a centre within 1/1024 px of an edge (vertex snapping);
    // with random shapes that does not happen.
    EXPECT_EQ(a.mismatches, 0) << "seed " << seed;
    EXPECT_GT(a.covered, 500);
  }
}

// The same through a skewed lens (K(0,1) = 9.5 px): the rasteriser projects with the skew, the ray
// cast goes back through it (Camera::RayThrough).
TEST(Rasterizer, CentreSamplesMatchTheRayCastThroughASkewedLens) {
  capture::Camera cam = TestCamera();
  cam.skew = 9.5;
  const RayCastAgreement a = CompareWithRayCast(cam, Subdivide(Octahedron(0.8, 2), 3), false);
  EXPECT_EQ(a.mismatches, 0);
  EXPECT_GT(a.covered, 500);
}

TEST(Rasterizer, SharedEdgesCoverEachSampleOnce) {
  // A flat square split into many triangles: every sample inside covered exactly once.
  const capture::Camera cam = TestCamera(64, 64);
  TriangleMesh m;
  const int n = 9;
  for (int j = 0; j <= n; ++j) {
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-0.6f + 1.2f * i / n, 0.0f, -0.6f + 1.2f * j / n);
  }
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      // Facing -Y (the camera), counter-clockwise seen from there.
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  }
  Rasterizer total;
  total.Reset(cam.width, cam.height);
  total.Draw(cam, m.vertices, m.faces);
  std::vector<int> count(static_cast<size_t>(cam.width) * cam.height * kSamples, 0);
  for (size_t f = 0; f < m.faces.size(); ++f) {
    Rasterizer one;
    one.Reset(cam.width, cam.height);
    one.Draw(cam, m.vertices, {m.faces[f]});
    for (int p = 0; p < cam.width * cam.height; ++p) {
      for (int s = 0; s < kSamples; ++s) count[static_cast<size_t>(p) * kSamples + s] += one.Face(p, s) >= 0;
    }
  }
  int inside = 0;
  for (int p = 0; p < cam.width * cam.height; ++p) {
    for (int s = 0; s < kSamples; ++s) {
      const int c = count[static_cast<size_t>(p) * kSamples + s];
      EXPECT_LE(c, 1) << "pixel " << p << " sample " << s << " covered twice";
      EXPECT_EQ(c == 1, total.Face(p, s) >= 0);
      inside += c;
    }
  }
  EXPECT_GT(inside, 1000);
}

TEST(Rasterizer, BarycentricsArePerspectiveCorrect) {
  const capture::Camera cam = TestCamera();
  // A strongly slanted triangle.
  const std::vector<Eigen::Vector3f> v = {{-1.0f, -1.5f, -0.5f}, {1.0f, 2.0f, -0.4f}, {0.0f, 0.5f, 1.0f}};
  const std::vector<Eigen::Vector3i> f = {{0, 1, 2}};
  Rasterizer r;
  r.Reset(cam.width, cam.height);
  r.Draw(cam, v, f, false);
  int checked = 0;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      if (r.Face(y * cam.width + x, 0) < 0) continue;
      const Eigen::Vector3f b = r.Barycentric(0, x, y);
      const Eigen::Vector3d p = (b[0] * v[0] + b[1] * v[1] + b[2] * v[2]).cast<double>();
      const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
      const Eigen::Vector3d w = p - ray.origin;
      EXPECT_LT((w - w.dot(ray.direction) * ray.direction).norm(), 1e-5);
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(Rasterizer, BackFacesAreCulledOnlyWhenAsked) {
  const capture::Camera cam = TestCamera();
  const std::vector<Eigen::Vector3f> v = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0, 0, 0.5f}};
  const std::vector<Eigen::Vector3i> away = {{0, 2, 1}};  // normal +Y, away from the camera at -Y
  Rasterizer r;
  r.Reset(cam.width, cam.height);
  EXPECT_EQ(r.Draw(cam, v, away).faces_culled, 1);
  const int centre = (cam.height / 2) * cam.width + cam.width / 2;
  EXPECT_EQ(r.Face(centre, 0), -1);
  r.Draw(cam, v, away, false);
  EXPECT_EQ(r.Face(centre, 0), 0);
  r.Clear();
  EXPECT_EQ(r.Face(centre, 0), -1);
}

TEST(Rasterizer, NearerSurfaceWins) {
  const capture::Camera cam = TestCamera();
  const std::vector<Eigen::Vector3f> v = {{-0.5f, 0, -0.5f}, {0.5f, 0, -0.5f}, {0, 0, 0.5f}, {-0.5f, -1, -0.5f}, {0.5f, -1, -0.5f}, {0, -1, 0.5f}};
  const std::vector<Eigen::Vector3i> f = {{0, 1, 2}, {3, 4, 5}};
  const int centre = (cam.height / 2) * cam.width + cam.width / 2;
  for (const auto& order : {f, std::vector<Eigen::Vector3i>{f[1], f[0]}}) {
    Rasterizer r;
    r.Reset(cam.width, cam.height);
    r.Draw(cam, v, order);
    const int nearer = order[0] == f[1] ? 0 : 1;
    EXPECT_EQ(r.Face(centre, 0), nearer);
    EXPECT_NEAR(r.Depth(centre, 0), 2.0, 0.02);
  }
}

TEST(Mesh, ManifoldChecks) {
  TriangleMesh tet;
  tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};
  ManifoldReport r = CheckManifold(tet);
  EXPECT_TRUE(r.closed && r.manifold && r.oriented);
  EXPECT_EQ(r.components, 1);
  EXPECT_NEAR(SignedVolume(tet), 1.0 / 6, 1e-12);
  TriangleMesh open = tet;
  open.faces.pop_back();
  r = CheckManifold(open);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.boundary_edges, 3);
  TriangleMesh flipped = tet;
  std::swap(flipped.faces[0][1], flipped.faces[0][2]);
  r = CheckManifold(flipped);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.oriented);
  // Two tetrahedra sharing one vertex: closed, but not a manifold at that vertex.
  TriangleMesh bow = tet;
  for (auto v : tet.vertices) bow.vertices.push_back(-v);
  for (auto f : tet.faces) bow.faces.push_back({f[0] == 0 ? 0 : f[0] + 4, f[2] == 0 ? 0 : f[2] + 4, f[1] == 0 ? 0 : f[1] + 4});
  r = CheckManifold(bow);
  EXPECT_TRUE(r.closed);
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.nonmanifold_vertices, 1);
}

}  // namespace
}  // namespace mmt::raster
