// Articulated SFSAT on exact two-part scenes: a torso and an arm (balls and cylinders, ray cast),
// the arm turning about a known joint. What must hold: the joint centre and hinge axis come back,
// the moving part is segmented, and the hard cases of issue 5 stay sane.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../support/analytic_scene.h"
#include "mmt/core/error.h"
#include "mmt/model/articulated.h"
#include "mmt/model/kinematic.h"

namespace mmt::model {
namespace {

using mmt::testing::AnalyticBody;
using Vec3 = Eigen::Vector3d;

// The joint: the top of the arm, beside the torso.
const Vec3 kJoint(0.24, 0.0, 1.40);

AnalyticBody Torso() {
  AnalyticBody b;
  b.cylinders = {{{0.0, 0.0}, 0.16, 0.75, 1.45}, {{-0.08, 0.02}, 0.06, 0.0, 0.78}, {{0.09, -0.01}, 0.065, 0.0, 0.78}};
  b.balls = {{{0.0, 0.0, 1.58}, 0.11}};
  return b;
}

// The arm in its own frame: the joint at the origin, hanging along -z (upper arm, forearm, a
// hand held off the axis so the arm's twist shows).
AnalyticBody Arm() {
  AnalyticBody b;
  b.balls = {{{0.0, 0.0, 0.0}, 0.05}, {{0.0, -0.04, -0.60}, 0.045}};
  b.cylinders = {{{0.0, 0.0}, 0.045, -0.55, 0.0}};
  return b;
}

// Ray casting of the two bodies together: the nearer hit wins.
capture::FrameImages Render(const AnalyticBody& torso, const AnalyticBody& arm, const std::vector<capture::Camera>& cams) {
  capture::FrameImages f;
  for (const auto& cam : cams) {
    Image8 mask(cam.width, cam.height, 1, 0), color(cam.width, cam.height, 3, 30);
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
        double t1 = 1e300, t2 = 1e300;
        Vec3 b1, b2;
        const bool h1 = torso.Hit(ray.origin, ray.direction, &t1, &b1);
        const bool h2 = arm.Hit(ray.origin, ray.direction, &t2, &b2);
        if (!h1 && !h2) continue;
        mask.at(x, y) = 255;
        const Vec3 c = (h1 && t1 <= t2) ? torso.ColorAt(b1) : arm.ColorAt(b2 + Vec3(0.5, 0.5, 0.5));
        for (int ch = 0; ch < 3; ++ch) color.at(x, y, ch) = static_cast<uint8_t>(std::clamp(std::lround(c[ch]), 0L, 255L));
      }
    }
    f.mask.push_back(std::move(mask));
    f.color.push_back(std::move(color));
  }
  return f;
}

// Points on a body's surface (world frame at its pose) with outward normals, about `step` apart.
void Sample(const AnalyticBody& b, double step, ModelSurface* s) {
  auto add = [&](const Vec3& p, const Vec3& n) {
    s->points.push_back((b.world_from_body * p).cast<float>());
    s->normals.push_back((b.world_from_body.rotation * n).cast<float>());
  };
  for (const auto& ball : b.balls) {
    const int n = std::max(20, static_cast<int>(4 * M_PI * ball.radius * ball.radius / (step * step)));
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1 - z * z);
      const Vec3 d(r * std::cos(golden * i), r * std::sin(golden * i), z);
      const Vec3 p = ball.centre + ball.radius * d;
      if (b.Distance(b.world_from_body * p) < -1e-6) continue;  // inside another member
      add(p, d);
    }
  }
  for (const auto& c : b.cylinders) {
    const int na = std::max(8, static_cast<int>(2 * M_PI * c.radius / step));
    for (double z = c.z0; z <= c.z1; z += step) {
      for (int a = 0; a < na; ++a) {
        const double t = 2 * M_PI * a / na;
        const Vec3 d(std::cos(t), std::sin(t), 0.0);
        const Vec3 p(c.axis.x() + c.radius * d.x(), c.axis.y() + c.radius * d.y(), z);
        if (b.Distance(b.world_from_body * p) < -1e-6) continue;
        add(p, d);
      }
    }
  }
  s->voxel = step;
}

struct Scene {
  std::vector<capture::Camera> cams = mmt::testing::RingCameras(8, 256, 192, 240);
  ModelSurface model;
  std::vector<capture::FrameImages> frames;
  std::vector<Rigid3d> base;  // the torso's drift per frame
};

// The arm turned about the joint by `rotation(f)` (joint frame = world axes at the joint), the
// whole body moved by `drift(f)`; the model is the body at frame 0 moved by `placement`.
template <typename RotationFn, typename DriftFn>
Scene MakeScene(int frames, RotationFn rotation, DriftFn drift) {
  Scene s;
  AnalyticBody torso = Torso(), arm = Arm();
  torso.world_from_body = Rigid3d::Identity();
  arm.world_from_body = Rigid3d(Eigen::Matrix3d::Identity(), kJoint);
  Sample(torso, 0.012, &s.model);
  Sample(arm, 0.012, &s.model);
  for (int f = 0; f < frames; ++f) {
    const Rigid3d d = drift(f);
    const Eigen::Matrix3d R = rotation(f);
    AnalyticBody t = torso, a = arm;
    t.world_from_body = d;
    a.world_from_body = d * Rigid3d(R, kJoint);
    s.frames.push_back(Render(t, a, s.cams));
    s.base.push_back(d);
  }
  return s;
}

Eigen::Matrix3d About(const Vec3& axis, double deg) { return Eigen::AngleAxisd(deg * M_PI / 180, axis.normalized()).toRotationMatrix(); }

ExerciseOptions Fast() {
  ExerciseOptions o;
  o.moving_points = 120;
  o.base_points = 400;
  o.alternations = 2;
  o.solver_iterations = 10;
  return o;
}

hull::HullVolume Volume() {
  hull::HullVolume v;
  v.min = Vec3(-0.8, -0.8, -0.05);
  v.max = Vec3(0.8, 0.8, 1.95);
  return v;
}

int ArmPoints(const ModelSurface& m) {
  int n = 0;
  for (const auto& p : m.points) n += p.x() > 0.19;
  return n;
}

// Share of the arm's points (right of the torso) segmented as moving, and of the rest as still.
std::pair<double, double> Segmentation(const ModelSurface& m, const ExerciseResult& r) {
  int arm = 0, arm_moving = 0, rest = 0, rest_still = 0;
  for (size_t i = 0; i < m.points.size(); ++i) {
    const bool in_arm = m.points[i].x() > 0.195 && m.points[i].z() < kJoint.z() - 0.02;
    const bool in_torso = m.points[i].x() < 0.15;
    if (in_arm) ++arm, arm_moving += r.moving[i];
    if (in_torso) ++rest, rest_still += !r.moving[i];
  }
  return {static_cast<double>(arm_moving) / arm, static_cast<double>(rest_still) / rest};
}

TEST(Articulated, BallJointCentreFromASwingInTwoDirections) {
  // Abduction to 40 degrees, then flexion to 40: the centre is pinned in every direction.
  const Scene s = MakeScene(
      9,
      [](int f) -> Eigen::Matrix3d {
        const double u = f / 8.0;
        return u <= 0.5 ? About(Vec3(0, 1, 0), 80 * u) : About(Vec3(0, 1, 0), 40) * About(Vec3(1, 0, 0), -80 * (u - 0.5));
      },
      [](int) { return Rigid3d::Identity(); });
  ASSERT_GT(ArmPoints(s.model), 100);
  const ExerciseResult r = EstimateJoint(s.cams, s.frames, s.model, false, Volume(), Fast());
  // 256x192 at 3.5 m: about 1.5 cm a pixel.
  EXPECT_LT((r.centre - kJoint).norm(), 0.015) << r.centre.transpose();
  EXPECT_FALSE(r.ill_conditioned) << r.message;
  const auto [arm, rest] = Segmentation(s.model, r);
  EXPECT_GT(arm, 0.9);
  EXPECT_GT(rest, 0.98);
  // The arm's tip where it truly is at the middle frame (its twist about its own axis hardly
  // shows, so the rotation angle itself is not asserted).
  const Vec3 tip = kJoint + Vec3(0, 0, -0.55);
  const Vec3 true_tip = kJoint + About(Vec3(0, 1, 0), 40) * Vec3(0, 0, -0.55);
  EXPECT_LT((r.moving_motions[4] * tip - true_tip).norm(), 0.06);  // four pixels
}

TEST(Articulated, HingeAxisAndCentreFromAFlexion) {
  const Vec3 axis(1, 0, 0);  // flexion forwards (the arm swings towards -y)
  const Scene s = MakeScene(
      8, [&](int f) -> Eigen::Matrix3d { return About(axis, -60.0 * std::sin(M_PI * f / 7.0 * 0.5)); }, [](int) { return Rigid3d::Identity(); });
  const ExerciseResult r = EstimateJoint(s.cams, s.frames, s.model, true, Volume(), Fast());
  EXPECT_LT(std::acos(std::min(1.0, std::abs(r.axis.normalized().dot(axis)))) * 180 / M_PI, 3.0) << r.axis.transpose();
  // Signed so the exercise is positive: the arm turns by -60 degrees about +x.
  EXPECT_LT(r.axis.x(), 0.0);
  EXPECT_NEAR(r.angle_deg.back(), 60.0, 4.0);
  // Along the axis the centre sits midway through the limb; across it the motion fixes it.
  const Vec3 d = r.centre - kJoint;
  EXPECT_LT((d - d.dot(axis) * axis).norm(), 0.02) << r.centre.transpose();
  EXPECT_LT(std::abs(d.dot(axis)), 0.02);
}

TEST(Articulated, SmallRangeReportsItsUncertaintyInsteadOfAWildCentre) {
  // Six degrees of swing (the tip moves by four pixels): a pixel of silhouette error moves the
  // centre by tens of centimetres.
  const Scene s = MakeScene(
      6, [](int f) -> Eigen::Matrix3d { return About(Vec3(0, 1, 0), 6.0 * f / 5.0); }, [](int) { return Rigid3d::Identity(); });
  const ExerciseResult r = EstimateJoint(s.cams, s.frames, s.model, false, Volume(), Fast());
  EXPECT_TRUE(r.ill_conditioned);
  EXPECT_GT(r.centre_std_mm, 10.0);
  EXPECT_FALSE(r.message.empty());
  // Not a wild value: the centre stays on the arm (60 cm long), where its prior (where the moving
  // part meets the rest) and the little motion there is put it.
  EXPECT_LT((r.centre - kJoint).norm(), 0.35) << r.centre.transpose();
  EXPECT_GT(r.centre.z(), kJoint.z() - 0.62);
  EXPECT_LT(std::abs(r.centre.x() - kJoint.x()), 0.1);
  EXPECT_TRUE(r.centre.allFinite());
}

TEST(Articulated, NoMotionAtAllIsAClearError) {
  const Scene s = MakeScene(
      4, [](int) -> Eigen::Matrix3d { return Eigen::Matrix3d::Identity(); }, [](int) { return Rigid3d::Identity(); });
  try {
    EstimateJoint(s.cams, s.frames, s.model, false, Volume(), Fast());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no part of the body moves"), std::string::npos) << e.what();
  }
}

TEST(Articulated, TorsoDriftingDuringTheExerciseIsFollowed) {
  const Scene s = MakeScene(
      9, [](int f) -> Eigen::Matrix3d { return About(Vec3(0, 1, 0), 50.0 * f / 8.0) * About(Vec3(1, 0, 0), -20.0 * f / 8.0); },
      [](int f) {
        // 2 cm of sway and 1.5 degrees of turn over the exercise.
        const Eigen::Matrix3d R = About(Vec3(0, 0, 1), 1.5 * f / 8.0);
        return Rigid3d(R, Vec3(0.02 * f / 8.0, -0.01 * f / 8.0, 0.0));
      });
  const ExerciseResult r = EstimateJoint(s.cams, s.frames, s.model, false, Volume(), Fast());
  EXPECT_LT((r.centre - kJoint).norm(), 0.02) << r.centre.transpose();
  const Rigid3d& b = r.base_motions.back();
  const Rigid3d truth = s.base.back();
  // The base motion is in the exercise's frame-0 coordinates, which are the model's here.
  EXPECT_LT((b * Vec3(0, 0, 1.1) - truth * Vec3(0, 0, 1.1)).norm(), 0.006);
}

TEST(Articulated, LimbTouchingTheBody) {
  // The arm swings in across the front of the torso until it lies against it.
  const Scene s = MakeScene(
      8, [](int f) -> Eigen::Matrix3d { return About(Vec3(0, 0, 1), 50.0 * f / 7.0) * About(Vec3(1, 0, 0), -35.0 * f / 7.0); },
      [](int) { return Rigid3d::Identity(); });
  const ExerciseResult r = EstimateJoint(s.cams, s.frames, s.model, false, Volume(), Fast());
  EXPECT_LT((r.centre - kJoint).norm(), 0.03) << r.centre.transpose();
  const auto [arm, rest] = Segmentation(s.model, r);
  EXPECT_GT(arm, 0.8);
  EXPECT_GT(rest, 0.95);
}

TEST(Articulated, MissingExerciseIsAClearError) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "mmt_articulated_missing";
  std::filesystem::remove_all(dir);
  const auto cams = mmt::testing::RingCameras(4, 64, 48, 60);
  AnalyticBody torso = Torso();
  mmt::testing::WriteAnalyticCapture(dir, cams, torso, {Rigid3d::Identity(), Rigid3d::Identity()}, "turntable");
  const capture::CaptureFolder cap(dir);
  try {
    BuildKinematicModel(cap, BuildOptions{}, dir / "model");
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("exercise_shoulder_l"), std::string::npos) << w;
    EXPECT_NE(w.find("turntable"), std::string::npos) << w;  // the sequences there are
  }
  // Nothing was written.
  EXPECT_FALSE(std::filesystem::exists(dir / "model"));
  std::filesystem::remove_all(dir);
}

TEST(Articulated, LargestComponentsKeepOnePieceOfEach) {
  // A chain 0-1-2-3-4-5-6 and a separate pair 7-8: labels 1 1 0 1 1 1 0 | 0 0. The ones {0, 1}
  // are the smaller piece and go to the rest; the rest's main piece is then {0, 1, 2}; the lone 0
  // at 6 touches only the moving part and joins it; the separate pair touches nothing and stays.
  std::vector<std::vector<int>> g = {{1}, {0, 2}, {1, 3}, {2, 4}, {3, 5}, {4, 6}, {5}, {8}, {7}};
  std::vector<uint8_t> l = {1, 1, 0, 1, 1, 1, 0, 0, 0};
  EXPECT_EQ(KeepLargestComponents(g, &l), 3);
  EXPECT_EQ(l, (std::vector<uint8_t>{0, 0, 0, 1, 1, 1, 1, 0, 0}));
}

}  // namespace
}  // namespace mmt::model
