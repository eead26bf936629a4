// Colored Surface Points and the alignment strategies against analytic bodies whose motion is
// known exactly; the hard cases of near rotational symmetry and a scene 1 km from the origin.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "../support/analytic_scene.h"
#include "mmt/align/strategy.h"
#include "mmt/core/rotation.h"
#include "mmt/hull/csp.h"

namespace mmt {
namespace {

using testing::AnalyticBody;

std::vector<const Image8*> Ptrs(const std::vector<Image8>& v) {
  std::vector<const Image8*> p;
  for (const auto& i : v) p.push_back(&i);
  return p;
}

double AngleDeg(const Rigid3d& a, const Rigid3d& b) { return RotationToAngleAxis(a.rotation * b.rotation.transpose()).norm() * 180.0 / M_PI; }

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * (v.size() - 1))];
}

// CSPs lie on their bounding edges close to the true surface, with its colour there.
TEST(Csp, PointsLieOnTheSurfaceWithItsColour) {
  const auto cams = testing::RingCameras(8, 640, 480, 600);
  const AnalyticBody body = testing::Figure();
  const auto frame = testing::RenderFrame(body, cams);
  align::ObserveOptions oo;
  const align::FrameObservation ob = align::Observe(cams, frame, oo);
  ASSERT_GT(ob.csps.size(), 1000u);
  std::vector<double> dist, color_err;
  for (const auto& c : ob.csps) {
    const Eigen::Vector3d p = c.point.cast<double>();
    dist.push_back(std::abs(body.Distance(p)));
    EXPECT_GT(c.edge_length, 0.0f);
    EXPECT_GE(c.views, oo.csp.min_views);
    // The boundary pixel's ray passes through the CSP.
    const capture::Ray ray = cams[c.camera].RayThrough(c.pixel.cast<double>());
    EXPECT_LT((p - ray.origin).cross(ray.direction).norm(), 1e-4);
    if (dist.back() < 0.003) {
      const Eigen::Vector3d truth = body.ColorAt(body.world_from_body.Inverse() * p);
      color_err.push_back((c.color.cast<double>() - truth).cwiseAbs().maxCoeff());
    }
  }
  // A pixel is 5.8 mm at the figure; the bounding edge is sampled every millimetre. Most CSPs sit on
  // the surface; the rest err outwards where the colours along the edge agree (CSPs can only err
  // outwards: the edge lies outside the body but for where it touches it), hence edge weighting.
  const double within_pixel = std::count_if(dist.begin(), dist.end(), [](double d) { return d < 0.0058; }) / static_cast<double>(dist.size());
  std::printf("CSP distance to the surface: median %.2f mm, 80%% %.2f mm, 90%% %.2f mm, %.1f%% within a pixel; colour error median %.1f\n",
              1e3 * Quantile(dist, 0.5), 1e3 * Quantile(dist, 0.8), 1e3 * Quantile(dist, 0.9), 100 * within_pixel, Quantile(color_err, 0.5));
  EXPECT_LT(Quantile(dist, 0.5), 0.001);
  EXPECT_GT(within_pixel, 0.7);
  EXPECT_LT(Quantile(color_err, 0.5), 5.0);
}

struct Pair {
  align::FrameObservation from, to;
  Rigid3d truth;
};

// The paper's studio: 8 cameras at 640 x 480 (a pixel is 5.8 mm at the centre).
Pair MakePair(AnalyticBody body, const Rigid3d& motion, const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  auto cams = testing::RingCameras(8, 640, 480, 600);
  for (auto& c : cams) c.cam_from_world = c.cam_from_world * Rigid3d(Eigen::Matrix3d::Identity(), -shift);
  align::ObserveOptions oo;
  oo.hull.volume.min += shift;
  oo.hull.volume.max += shift;
  const Rigid3d to_world(Eigen::Matrix3d::Identity(), shift);
  const Rigid3d m = to_world * motion * to_world.Inverse();
  body.world_from_body = to_world;
  Pair p;
  p.from = align::Observe(cams, testing::RenderFrame(body, cams), oo);
  body.world_from_body = m * to_world;
  p.to = align::Observe(cams, testing::RenderFrame(body, cams), oo);
  p.truth = m;
  return p;
}

const Rigid3d kTurn = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.004, -0.003, 0)) * testing::Turn(12.0, {0.03, -0.02});

// Cheung's strategies recover a 12 degree turn of the textured figure from no guess, to a fraction
// of a pixel at the figure's reach (0.4 m: 5.8 mm is 0.8 degrees).
TEST(Strategies, CspAndSilhouetteRecoverATurnOfTheFigure) {
  const Pair p = MakePair(testing::Figure(), kTurn);
  for (const auto& [name, tol] : std::vector<std::pair<std::string, double>>{{"silhouette", 0.6}, {"csp", 0.3}}) {
    const align::AlignSummary sum = align::MakeStrategy(name)->Align(p.from, p.to, align::AlignOptions{});
    EXPECT_LT(AngleDeg(sum.motion, p.truth), tol) << name << "\n" << sum.FullReport();
    EXPECT_FALSE(sum.ambiguous) << name << "\n" << sum.FullReport();
    EXPECT_EQ(sum.strategy, name);
    EXPECT_EQ(sum.starts, 4);
    EXPECT_GT(sum.iterations, 0);
    EXPECT_FALSE(sum.phase_ms.empty());
    EXPECT_FALSE(sum.used.empty());
  }
}

// The point-cloud strategies on what they assume: the same surface moved rigidly (a hull carved
// again after the motion is not that: its artefacts stay with the cameras, docs/alignment.md).
TEST(Strategies, PointCloudStrategiesRecoverARigidlyMovedSurface) {
  const auto cams = testing::RingCameras();
  AnalyticBody body = testing::Figure();
  align::FrameObservation from = align::Observe(cams, testing::RenderFrame(body, cams), {});
  align::FrameObservation to = from;
  for (size_t i = 0; i < to.surface.points.size(); ++i) {
    to.surface.points[i] = (kTurn * from.surface.points[i].cast<double>()).cast<float>();
    to.surface.normals[i] = (kTurn.rotation * from.surface.normals[i].cast<double>()).cast<float>();
  }
  for (const std::string name : {"icp_point", "icp_plane", "gicp"}) {
    const align::AlignSummary sum = align::MakeStrategy(name)->Align(from, to, align::AlignOptions{});
    EXPECT_LT(AngleDeg(sum.motion, kTurn), 0.05) << name << "\n" << sum.FullReport();
    const Eigen::Vector3d c(0, 0, 1);
    EXPECT_LT((sum.motion * c - kTurn * c).norm(), 0.001) << name;
    EXPECT_FALSE(sum.ambiguous) << name << "\n" << sum.FullReport();
  }
}

// Near rotational symmetry: a textureless upright cylinder turned about its axis looks the same
// from every start, so the strategies must say the motion is ambiguous.
TEST(StrategiesHardCases, RotationalSymmetryIsReported) {
  AnalyticBody cyl;
  cyl.cylinders = {{{0.0, 0.0}, 0.2, 0.0, 1.7}};
  cyl.textured = false;
  const Pair p = MakePair(cyl, testing::Turn(10.0));
  for (const std::string name : {"csp", "silhouette", "icp_point"}) {
    const align::AlignSummary sum = align::MakeStrategy(name)->Align(p.from, p.to, align::AlignOptions{});
    EXPECT_TRUE(sum.ambiguous) << name << "\n" << sum.FullReport();
    EXPECT_GE(sum.ambiguity_spread_deg, 3.0) << name;
    EXPECT_NE(sum.message.find("ambiguous"), std::string::npos) << name;
  }
  // With texture, colour tells the turn apart; silhouettes alone still cannot.
  cyl.textured = true;
  const Pair q = MakePair(cyl, testing::Turn(10.0));
  const align::AlignSummary csp = align::MakeStrategy("csp")->Align(q.from, q.to, align::AlignOptions{});
  EXPECT_FALSE(csp.ambiguous) << csp.FullReport();
  EXPECT_LT(AngleDeg(csp.motion, q.truth), 0.5) << csp.FullReport();
  const align::AlignSummary sil = align::MakeStrategy("silhouette")->Align(q.from, q.to, align::AlignOptions{});
  EXPECT_TRUE(sil.ambiguous) << sil.FullReport();
}

// The same turn 1 km from the origin (cameras, volume and body moved together) is recovered as
// well as at the origin.
TEST(StrategiesHardCases, SceneOneKilometreFromTheOrigin) {
  const Pair here = MakePair(testing::Figure(), kTurn);
  const Pair there = MakePair(testing::Figure(), kTurn, Eigen::Vector3d(700, -700, 30));
  EXPECT_NEAR(static_cast<double>(there.from.csps.size()), static_cast<double>(here.from.csps.size()), 0.01 * here.from.csps.size());
  for (const std::string name : {"csp", "icp_plane"}) {
    const auto s = align::MakeStrategy(name);
    const double e_here = AngleDeg(s->Align(here.from, here.to, {}).motion, here.truth);
    const align::AlignSummary far = s->Align(there.from, there.to, {});
    const double e_there = AngleDeg(far.motion, there.truth);
    EXPECT_LT(e_there, e_here + 0.1) << name << "\n" << far.FullReport();
    // The translation of the motion is large there (the turn is about an axis 1 km away) but the
    // displacement of the figure is right to a few millimetres.
    const Eigen::Vector3d c = there.from.hull.origin + Eigen::Vector3d(1, 1, 1);
    EXPECT_LT((far.motion * c - there.truth * c).norm(), 0.01) << name;
  }
}

TEST(Strategies, NamesAndErrors) {
  const auto list = align::ListStrategies();
  std::vector<std::string> names;
  for (const auto& [n, d] : list) names.push_back(n);
  EXPECT_EQ(names, (std::vector<std::string>{"icp_point", "icp_plane", "silhouette", "csp", "gicp"}));
  try {
    align::MakeStrategy("ransac");
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("icp_point"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmt
