// Visual hulls against exact silhouettes of analytic bodies: the octree equals the dense grid
// (with lens distortion), both agree with an independent projection through OpenCV, the
// conservative hull contains the true shape, and the hard cases of issue 4.

#include <gtest/gtest.h>

#include <functional>
#include <opencv2/calib3d.hpp>
#include <random>

#include "../support/analytic_scene.h"
#include "../support/temp_dir.h"
#include "mmt/hull/coverage.h"
#include "mmt/hull/hull_io.h"
#include "mmt/hull/visual_hull.h"

namespace mmt {
namespace {

using testing::AnalyticBody;
using testing::RingCameras;

std::vector<const Image8*> Ptrs(const std::vector<Image8>& v) {
  std::vector<const Image8*> p;
  for (const auto& i : v) p.push_back(&i);
  return p;
}

std::vector<capture::Camera> DistortedRing() {
  auto cams = RingCameras(8, 320, 240, 300);
  for (size_t k = 0; k < cams.size(); ++k) {
    // Barrel and some tangential distortion, different per camera.
    cams[k].distortion = {-0.25 + 0.02 * k, 0.08, 0.001 * (k % 3), -0.0008, -0.01, 0, 0, 0};
  }
  return cams;
}

size_t CountDiff(const hull::OccupancyGrid& a, const hull::OccupancyGrid& b) {
  size_t d = 0;
  for (size_t w = 0; w < a.bits.size(); ++w) d += __builtin_popcountll(a.bits[w] ^ b.bits[w]);
  return d;
}

// Voxels of `grid`'s geometry whose centres lie inside the body by more than `margin`.
std::vector<Eigen::Vector3i> TrueVoxels(const AnalyticBody& body, const hull::OccupancyGrid& g, double margin) {
  std::vector<Eigen::Vector3i> v;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (body.Inside(g.Center(i, j, k), margin)) v.emplace_back(i, j, k);
  return v;
}

TEST(VisualHull, OctreeEqualsDenseWithDistortionForBothTests) {
  const auto cams = DistortedRing();
  const auto frame = testing::RenderFrame(testing::Figure(), cams);
  // And strong barrel distortion (a wide lens): the octree's projected boxes must still hold
  // every voxel centre's projection.
  auto wide = RingCameras(8, 320, 240, 240);
  for (auto& c : wide) c.distortion = {-0.38, 0.16, 0.0, 0.0, -0.03, 0, 0, 0};
  const auto wide_frame = testing::RenderFrame(testing::Figure(), wide);
  hull::HullOptions wo;
  wo.voxel_m = 0.01;
  EXPECT_EQ(CountDiff(hull::CarveHull(wide, Ptrs(wide_frame.mask), wo), hull::CarveHullDense(wide, Ptrs(wide_frame.mask), wo)), 0u);
  for (const double voxel : {0.02, 0.0078125}) {
    for (const auto test : {hull::SilhouetteTest::kConservative, hull::SilhouetteTest::kPixel}) {
      hull::HullOptions o;
      o.voxel_m = voxel;
      o.test = test;
      hull::HullStats st;
      const auto octree = hull::CarveHull(cams, Ptrs(frame.mask), o, &st);
      const auto dense = hull::CarveHullDense(cams, Ptrs(frame.mask), o);
      ASSERT_EQ(octree.nx, dense.nx);
      EXPECT_EQ(CountDiff(octree, dense), 0u) << "voxel " << voxel;
      EXPECT_GT(octree.Count(), 1000u);
      // The cost follows the surface: far fewer cells classified than voxels in the cube.
      if (voxel < 0.01) EXPECT_LT(st.cells_visited, static_cast<int64_t>(octree.nx) * octree.ny * octree.nz / 50);
    }
  }
}

// Each voxel's occupancy is the definition: its centre projects into the silhouette of every camera
// that sees it, by `project` (camera frame point to pixel), written out by the test. 20,000 voxels
// sampled near the body, where the answer varies.
void ExpectHullIsTheDefinition(const std::vector<capture::Camera>& cams, unsigned seed,
                               const std::function<Eigen::Vector2d(const capture::Camera&, const Eigen::Vector3d&)>& project) {
  const auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.01;
  o.test = hull::SilhouetteTest::kPixel;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> di(60, 140), dj(60, 140), dk(0, 170);
  int checked = 0, occupied = 0;
  for (int n = 0; n < 20000; ++n) {
    const int i = di(rng), j = dj(rng), k = dk(rng);
    const Eigen::Vector3d c = g.Center(i, j, k);
    bool inside = true, ambiguous = false;
    for (size_t q = 0; q < cams.size() && inside; ++q) {
      const auto& cam = cams[q];
      const Eigen::Vector3d pc = cam.cam_from_world * c;
      if (pc.z() <= 0) continue;
      const Eigen::Vector2d px = project(cam, pc);
      const double u = px.x(), v = px.y();
      if (u < -0.5 || v < -0.5 || u >= cam.width - 0.5 || v >= cam.height - 0.5) continue;
      // Points within 1e-6 px of a pixel boundary could go either way in rounding.
      if (std::abs(u - std::floor(u) - 0.5) < 1e-6 || std::abs(v - std::floor(v) - 0.5) < 1e-6) ambiguous = true;
      inside = frame.mask[q].at(static_cast<int>(std::floor(u + 0.5)), static_cast<int>(std::floor(v + 0.5))) != 0;
    }
    if (ambiguous) continue;
    ++checked;
    occupied += inside;
    EXPECT_EQ(g.Get(i, j, k), inside) << "voxel " << i << " " << j << " " << k;
  }
  EXPECT_GT(checked, 19000);
  EXPECT_GT(occupied, 1000);
}

// The projection as cv::projectPoints computes it, distortion included.
TEST(VisualHull, AgreesWithIndependentProjection) {
  ExpectHullIsTheDefinition(DistortedRing(), 5, [](const capture::Camera& cam, const Eigen::Vector3d& pc) {
    cv::Mat K = (cv::Mat_<double>(3, 3) << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
    cv::Mat D(1, 8, CV_64F);
    for (int d = 0; d < 8; ++d) D.at<double>(d) = cam.distortion[d];
    std::vector<cv::Point3d> obj{{pc.x(), pc.y(), pc.z()}};
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D, img);
    return Eigen::Vector2d(img[0].x, img[0].y);
  });
}

// Cameras with skew (K(0,1), as real calibrations have): the projection u = (fx x + s y) / z + cx,
// v = fy y / z + cy, the masks rendered through the same skewed cameras.
TEST(VisualHull, AgreesWithTheProjectionOfSkewedCameras) {
  auto cams = RingCameras();
  for (auto& c : cams) c.skew = 6.0;
  ExpectHullIsTheDefinition(cams, 6, [](const capture::Camera& cam, const Eigen::Vector3d& pc) {
    return Eigen::Vector2d((cam.fx * pc.x() + cam.skew * pc.y()) / pc.z() + cam.cx, cam.fy * pc.y() / pc.z() + cam.cy);
  });
}

// A visual hull contains the shape: the conservative test keeps every voxel whose centre is inside
// the body by 0.5 mm (a tenth of a pixel here); the plain pixel test loses some of them.
TEST(VisualHull, ConservativeHullContainsTheTrueShape) {
  const auto cams = DistortedRing();
  const AnalyticBody body = testing::Figure();
  const auto frame = testing::RenderFrame(body, cams);
  hull::HullOptions o;
  o.voxel_m = 0.0078125;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  const auto truth = TrueVoxels(body, g, 0.0005);
  ASSERT_GT(truth.size(), 10000u);
  size_t missing = 0;
  for (const auto& v : truth) missing += !g.Get(v.x(), v.y(), v.z());
  EXPECT_EQ(missing, 0u);
  // And the hull is bounded: within 8 views of a convex-ish figure it is at most twice the truth.
  EXPECT_LT(g.Count(), 2 * truth.size());
}

// A camera whose silhouette is empty (a failed segmentation) would carve everything: it is left
// out and reported; the hull is that of the other cameras.
TEST(VisualHullHardCases, EmptySilhouetteIsIgnoredAndReported) {
  const auto cams = RingCameras();
  auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.01;
  std::vector<capture::Camera> others;
  std::vector<Image8> other_masks;
  for (size_t k = 0; k < cams.size(); ++k) {
    if (k == 3) continue;
    others.push_back(cams[k]);
    other_masks.push_back(frame.mask[k]);
  }
  const auto without = hull::CarveHull(others, Ptrs(other_masks), o);
  std::fill(frame.mask[3].data.begin(), frame.mask[3].data.end(), 0);
  hull::HullStats st;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o, &st);
  EXPECT_EQ(CountDiff(g, without), 0u);
  ASSERT_EQ(st.cameras_ignored, std::vector<int>{3});
  ASSERT_EQ(st.notes.size(), 1u);
  EXPECT_NE(st.notes[0].find("cam03: empty silhouette, ignored"), std::string::npos) << st.notes[0];
  // Asked not to ignore it, the empty silhouette carves everything, as the definition says.
  o.ignore_empty_silhouettes = false;
  EXPECT_EQ(hull::CarveHull(cams, Ptrs(frame.mask), o).Count(), 0u);
  // Every silhouette empty (ignored, nothing would be carved: the whole box) or one covering its
  // whole image: refused, naming the cameras.
  o.ignore_empty_silhouettes = true;
  for (auto& m : frame.mask) std::fill(m.data.begin(), m.data.end(), 0);
  try {
    hull::CarveHull(cams, Ptrs(frame.mask), o);
    ADD_FAILURE() << "no error for empty silhouettes";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("every camera"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(cams.back().name), std::string::npos) << e.what();
  }
  frame.mask[1].data.assign(frame.mask[1].data.size(), 255);
  try {
    hull::CarveHull(cams, Ptrs(frame.mask), o);
    ADD_FAILURE() << "no error for a silhouette with no background";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(cams[1].name + " covers the whole image"), std::string::npos) << e.what();
  }
}

// A camera that sees nothing of the volume (looking away from it) constrains nothing, whatever its
// silhouette holds.
TEST(VisualHullHardCases, CameraThatSeesNothingChangesNothing) {
  auto cams = RingCameras();
  auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.01;
  const auto before = hull::CarveHull(cams, Ptrs(frame.mask), o);
  // Outside the volume at (5, 0, 1), looking further out along +x.
  capture::Camera away = cams[0];
  away.name = "away";
  const Eigen::Vector3d centre(5, 0, 1);
  Eigen::Matrix3d R;  // rows: camera axes in the world; z (forward) = +x, y (down) = -z
  R.row(2) = Eigen::Vector3d(1, 0, 0);
  R.row(1) = Eigen::Vector3d(0, 0, -1);
  R.row(0) = R.row(1).cross(R.row(2));
  away.cam_from_world = Rigid3d(R, -R * centre);
  // A silhouette with a hole pattern: if it constrained anything, it would carve.
  Image8 mask(away.width, away.height, 1, 0);
  for (int y = 0; y < mask.height; ++y)
    for (int x = 0; x < mask.width; ++x) mask.at(x, y) = ((x / 20 + y / 20) % 2) ? 255 : 0;
  cams.push_back(away);
  frame.mask.push_back(mask);
  hull::HullStats st;
  const auto after = hull::CarveHull(cams, Ptrs(frame.mask), o, &st);
  EXPECT_EQ(CountDiff(before, after), 0u);
  EXPECT_TRUE(st.cameras_ignored.empty());
  EXPECT_EQ(CountDiff(after, hull::CarveHullDense(cams, Ptrs(frame.mask), o)), 0u);
}

// Silhouettes cut by the image border carve nothing beyond the border: with two cameras so close
// that the figure overflows their images, the hull still contains the true shape.
TEST(VisualHullHardCases, SilhouettesCutByTheBorderKeepTheShape) {
  auto cams = RingCameras();
  capture::RigGeneratorOptions near;
  near.num_cameras = 2;
  near.radius_m = 1.0;
  near.width = 320;
  near.height = 240;
  near.focal_px = 300;
  near.first_azimuth_deg = -60;
  for (const auto& c : capture::GenerateRig(near).cameras) cams.push_back(c);
  const AnalyticBody body = testing::Figure();
  const auto frame = testing::RenderFrame(body, cams);
  // The near cameras' silhouettes touch the border (the body is cut).
  for (size_t k = cams.size() - 2; k < cams.size(); ++k) {
    const Image8& m = frame.mask[k];
    int border = 0;
    for (int x = 0; x < m.width; ++x) border += (m.at(x, 0) != 0) + (m.at(x, m.height - 1) != 0);
    EXPECT_GT(border, 10) << "camera " << k << " does not cut the body";
  }
  hull::HullOptions o;
  o.voxel_m = 0.0078125;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  size_t missing = 0;
  const auto truth = TrueVoxels(body, g, 0.0005);
  for (const auto& v : truth) missing += !g.Get(v.x(), v.y(), v.z());
  EXPECT_EQ(missing, 0u);
  EXPECT_EQ(CountDiff(g, hull::CarveHullDense(cams, Ptrs(frame.mask), o)), 0u);
}

// The whole scene (body, cameras, volume) 1 km from the origin gives the same hull.
TEST(VisualHullHardCases, SceneOneKilometreFromTheOrigin) {
  const auto cams = RingCameras();
  AnalyticBody body = testing::Figure();
  const auto frame = testing::RenderFrame(body, cams);
  hull::HullOptions o;
  o.voxel_m = 0.0078125;
  const auto here = hull::CarveHull(cams, Ptrs(frame.mask), o);

  const Eigen::Vector3d shift(700, -700, 30);  // 990 m away
  body.world_from_body = Rigid3d(Eigen::Matrix3d::Identity(), shift);
  std::vector<capture::Camera> far = cams;
  for (auto& c : far) c.cam_from_world = c.cam_from_world * Rigid3d(Eigen::Matrix3d::Identity(), -shift);
  const auto far_frame = testing::RenderFrame(body, far);
  hull::HullOptions fo = o;
  fo.volume.min += shift;
  fo.volume.max += shift;
  const auto there = hull::CarveHull(far, Ptrs(far_frame.mask), fo);
  ASSERT_EQ(there.nx, here.nx);
  // Rendering and carving each round at ~1e-10 px there: a voxel whose centre falls that close
  // to a pixel boundary may flip, no more.
  EXPECT_LE(CountDiff(here, there), here.Count() / 10000);
  EXPECT_GT(here.Count(), 10000u);
  const auto s_here = hull::ExtractSurface(here), s_there = hull::ExtractSurface(there);
  EXPECT_NEAR(static_cast<double>(s_there.points.size()), static_cast<double>(s_here.points.size()), s_here.points.size() * 1e-3);
}

// Surface voxels: outward normals, colours from the cameras that see them.
TEST(Surface, NormalsPointOutAndColoursMatchAFlatBody) {
  const auto cams = RingCameras();
  AnalyticBody body;
  body.balls = {{{0.0, 0.0, 1.0}, 0.3}};
  body.textured = false;
  const auto frame = testing::RenderFrame(body, cams);
  hull::HullOptions o;
  o.voxel_m = 0.01;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  const auto s = hull::ExtractSurface(g, cams, Ptrs(frame.color), 0, Ptrs(frame.mask));
  ASSERT_GT(s.points.size(), 1000u);
  int outward = 0, side = 0, side_seen = 0;
  for (size_t i = 0; i < s.points.size(); ++i) {
    const Eigen::Vector3f radial = (s.points[i] - Eigen::Vector3f(0, 0, 1)).normalized();
    outward += s.normals[i].dot(radial) > 0.7f;
    // The cameras stand at one height: what faces sideways is seen, the hull's roof and floor
    // (ridges the cones leave above and below the ball) only at grazing angles.
    if (std::abs(s.normals[i].z()) < 0.5f) {
      ++side;
      side_seen += s.seen_by[i] > 0;
    }
    if (s.seen_by[i] == 0) continue;
    // Exactly the body's colour: silhouette pixels only, however far the hull overhangs.
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(s.colors[i][c], body.flat[c], 1.0);
  }
  EXPECT_GT(outward, 0.95 * s.points.size());
  // Visibility is a z-buffer at pixel resolution (a voxel is about a pixel here): where stair-step
  // voxels share a pixel, those more than 1.5 voxels behind the nearest are taken as hidden.
  EXPECT_GT(side_seen, 0.9 * side) << side;
}

TEST(HullIo, OccupancyAndPlyRoundTrip) {
  testing::TempDir dir;
  const auto cams = RingCameras();
  const auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.02;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  hull::WriteOccupancy(g, dir / "h.occ");
  const auto back = hull::ReadOccupancy(dir / "h.occ");
  EXPECT_EQ(back.nx, g.nx);
  EXPECT_EQ(back.voxel, g.voxel);
  EXPECT_EQ(back.origin, g.origin);
  EXPECT_EQ(back.bits, g.bits);
  const auto s = hull::ExtractSurface(g, cams, Ptrs(frame.color));
  hull::WriteSurfacePly(s, dir / "h.ply");
  const auto sb = hull::ReadSurfacePly(dir / "h.ply");
  ASSERT_EQ(sb.points.size(), s.points.size());
  for (size_t i = 0; i < s.points.size(); i += 97) {
    EXPECT_EQ(sb.points[i], s.points[i]);
    EXPECT_NEAR((sb.normals[i] - s.normals[i]).norm(), 0.0, 1e-6);
    EXPECT_EQ(sb.colors[i], s.colors[i]);
  }
  // A truncated occupancy file is an error naming the file.
  WriteFileAtomic(dir / "bad.occ", "{\"format\": \"mmt-occupancy-1\", \"origin\": [0,0,0], \"voxel\": 0.02, \"dims\": [100,100,100]}\n1234");
  try {
    hull::ReadOccupancy(dir / "bad.occ");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.occ"), std::string::npos) << e.what();
  }
}

// Ray traversal through the grid against sampling along the ray every 1/50 voxel: every sampled
// hit is found; the traversal may also find corners the samples step over.
TEST(Coverage, RayTraversalFindsWhatSamplingFinds) {
  hull::OccupancyGrid g(Eigen::Vector3d(-0.5, -0.3, 0.1), 0.05, 20, 12, 16);
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> occ(0, 30);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (occ(rng) == 0) g.Set(i, j, k);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int agree = 0, sampled_hits = 0;
  const int n = 3000;
  for (int r = 0; r < n; ++r) {
    const Eigen::Vector3d o(2 * u(rng), 2 * u(rng), 0.5 + 2 * u(rng));
    const Eigen::Vector3d target = g.origin + Eigen::Vector3d((u(rng) + 1) * 0.5 * 1.0, (u(rng) + 1) * 0.5 * 0.6, (u(rng) + 1) * 0.5 * 0.8);
    const Eigen::Vector3d d = (target - o).normalized();
    bool sampled = false;
    for (double t = 0; t < 6 && !sampled; t += g.voxel / 50) {
      const Eigen::Vector3d q = (o + t * d - g.origin) / g.voxel;
      const int i = static_cast<int>(std::floor(q.x())), j = static_cast<int>(std::floor(q.y())), k = static_cast<int>(std::floor(q.z()));
      sampled = g.Inside(i, j, k) && g.Get(i, j, k);
    }
    const bool traced = hull::RayHitsHull(g, o, d);
    sampled_hits += sampled;
    if (sampled) EXPECT_TRUE(traced) << "ray " << r;
    agree += sampled == traced;
  }
  EXPECT_GT(sampled_hits, n / 4);
  EXPECT_GT(agree, 0.99 * n);
}

// Exact silhouettes of one body: the conservative hull covers them all but the odd grazing rim
// pixel, and spills only by the voxels' extent beyond their centres.
TEST(Coverage, ExactSilhouettesAreCovered) {
  const auto cams = DistortedRing();
  const auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.0078125;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  std::vector<Image8> labels;
  const auto cov = hull::ReprojectionCoverage(g, cams, Ptrs(frame.mask), 0, &labels);
  ASSERT_EQ(labels.size(), cams.size());
  for (size_t k = 0; k < cov.size(); ++k) {
    EXPECT_GT(cov[k].coverage(), 0.995) << cov[k].camera;
    EXPECT_LT(cov[k].spill_fraction(), 0.15) << cov[k].camera;
    int64_t covered = 0;
    for (uint8_t l : labels[k].data) covered += l == hull::kCovered;
    EXPECT_EQ(covered, cov[k].covered);
  }
}

// Tolerating misses: a hole punched into one silhouette cuts a tunnel through the strict hull; a
// hull that lets a voxel lie outside one silhouette in eight keeps the body whole. Octree and
// dense grid agree on it too.
TEST(VisualHull, ToleratedMissesCloseSingleViewHoles) {
  const auto cams = RingCameras();
  const AnalyticBody body = testing::Figure();
  auto frame = testing::RenderFrame(body, cams);
  // A 12-pixel hole in the middle of camera 2's silhouette.
  Eigen::Vector2d centre;
  ASSERT_TRUE(cams[2].Project(Eigen::Vector3d(0, 0, 1.05), &centre));
  for (int y = -6; y <= 6; ++y)
    for (int x = -6; x <= 6; ++x) frame.mask[2].at(static_cast<int>(centre.x()) + x, static_cast<int>(centre.y()) + y) = 0;
  hull::HullOptions o;
  o.voxel_m = 0.01;
  const auto strict = hull::CarveHull(cams, Ptrs(frame.mask), o);
  o.max_miss_fraction = 1.0 / 8;
  const auto tolerant = hull::CarveHull(cams, Ptrs(frame.mask), o);
  EXPECT_EQ(CountDiff(tolerant, hull::CarveHullDense(cams, Ptrs(frame.mask), o)), 0u);
  size_t lost_strict = 0, lost_tolerant = 0;
  for (const auto& v : TrueVoxels(body, strict, 0.0005)) {
    lost_strict += !strict.Get(v.x(), v.y(), v.z());
    lost_tolerant += !tolerant.Get(v.x(), v.y(), v.z());
  }
  EXPECT_GT(lost_strict, 100u);
  EXPECT_EQ(lost_tolerant, 0u);
  // Every strict voxel stays, and the tolerant hull is larger, never smaller.
  for (size_t w = 0; w < strict.bits.size(); ++w) EXPECT_EQ(strict.bits[w] & ~tolerant.bits[w], 0u);
  o.max_miss_fraction = 1.0;
  EXPECT_THROW(hull::CarveHull(cams, Ptrs(frame.mask), o), Error);
}

}  // namespace
}  // namespace mmt

namespace mmt {
namespace {

// A voxel fewer than min_views cameras see is empty, whatever the silhouettes say; the octree
// agrees with the dense grid for every setting; a region no camera sees is never kept.
TEST(VisualHullMinViews, VoxelsSeenByTooFewCamerasAreEmpty) {
  const auto cams = RingCameras();
  const auto frame = testing::RenderFrame(testing::Figure(), cams);
  hull::HullOptions o;
  o.voxel_m = 0.05;
  o.volume.min = Eigen::Vector3d(-4, -4, 0);  // reaching beyond the cameras' fields of view
  o.volume.max = Eigen::Vector3d(4, 4, 4);
  std::vector<hull::SilhouetteProbe> probes;
  for (size_t k = 0; k < cams.size(); ++k) probes.emplace_back(cams[k], frame.mask[k]);
  size_t previous = SIZE_MAX;
  for (int min_views : {1, 3, 5, 8}) {
    o.min_views = min_views;
    hull::HullStats st;
    const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o, &st);
    EXPECT_EQ(CountDiff(g, hull::CarveHullDense(cams, Ptrs(frame.mask), o)), 0u) << min_views;
    EXPECT_LE(g.Count(), previous);
    previous = g.Count();
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i) {
          if (!g.Get(i, j, k)) continue;
          int seen = 0;
          for (const auto& p : probes) {
            const auto s = p.Test(g.Center(i, j, k));
            seen += s != hull::SilhouetteProbe::Sight::kUnseen;
            ASSERT_NE(s, hull::SilhouetteProbe::Sight::kOutside);
          }
          ASSERT_GE(seen, min_views) << i << " " << j << " " << k;
        }
  }
  // The figure itself, seen by every camera, stays whole: all eight see its centre.
  o.min_views = 8;
  const auto g = hull::CarveHull(cams, Ptrs(frame.mask), o);
  const Eigen::Vector3d c(0, 0, 1.0);
  const Eigen::Vector3i v = ((c - g.origin) / g.voxel).cast<int>();
  EXPECT_TRUE(g.Get(v.x(), v.y(), v.z()));
  // More than the cameras: lowered to them, and said.
  o.min_views = 20;
  hull::HullStats st;
  const auto all = hull::CarveHull(cams, Ptrs(frame.mask), o, &st);
  EXPECT_EQ(CountDiff(all, g), 0u);
  ASSERT_FALSE(st.notes.empty());
  EXPECT_NE(st.notes.back().find("min_views 20"), std::string::npos);
  // 0: the plain definition, space no camera sees kept (the box's far corners).
  hull::HullOptions one = o;
  one.min_views = 1;
  o.min_views = 0;
  EXPECT_GT(hull::CarveHull(cams, Ptrs(frame.mask), o).Count(), hull::CarveHull(cams, Ptrs(frame.mask), one).Count());
  o.min_views = -1;
  EXPECT_THROW(hull::CarveHull(cams, Ptrs(frame.mask), o), Error);
}

// The default volume of a capture that names none: the common field of view above the floor.
TEST(VisualHullMinViews, CommonFieldOfViewHoldsTheCaptureAreaAndStandsOnTheFloor) {
  const auto cams = RingCameras();
  const hull::HullVolume v = hull::CommonFieldOfView(cams, 3);
  EXPECT_EQ(v.min.z(), 0.0);
  // The subject's place at the ring's centre, up to 1.9 m, is inside.
  EXPECT_TRUE((v.min.array() < Eigen::Array3d(-0.4, -0.4, 0.01)).all()) << v.min.transpose();
  EXPECT_TRUE((v.max.array() > Eigen::Array3d(0.4, 0.4, 1.9)).all()) << v.max.transpose();
  // And it is bounded by the cameras: nothing far beyond the ring.
  double ring = 0;
  for (const auto& c : cams) ring = std::max(ring, c.CenterInWorld().head<2>().norm());
  // (Cameras across the ring see past each other: the region 3 of them see reaches beyond the ring.)
  EXPECT_LT(v.max.head<2>().cwiseAbs().maxCoeff(), 2 * ring);
  EXPECT_LT(v.min.head<2>().cwiseAbs().maxCoeff(), 2 * ring);
  EXPECT_LT(v.max.z(), 2 * ring);
  // Every corner region kept is seen by 3 cameras: a point at its centre is.
  int seen = 0;
  for (const auto& c : cams) {
    Eigen::Vector2d px;
    if (c.Project(0.5 * (v.min + v.max), &px) && c.InImage(px)) ++seen;
  }
  EXPECT_GE(seen, 3);
  // Cameras looking straight down at their own feet share no view: refused, not a box of nothing.
  std::vector<capture::Camera> up = cams;
  for (auto& c : up)
    c.cam_from_world = capture::LookAt(c.CenterInWorld(), c.CenterInWorld() + Eigen::Vector3d(0.01, 0, -10), Eigen::Vector3d::UnitY());
  EXPECT_THROW(hull::CommonFieldOfView(up, 3), Error);
}

}  // namespace
}  // namespace mmt
