#include "mmt/motion/foot_plants.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mmt/core/error.h"

namespace mmt::motion {
namespace {

using body::BodyModel;
using body::Pose;
constexpr double kDeg = M_PI / 180.0;
constexpr double kDt = 1.0 / 30;

Eigen::Vector3d FootCentre(const BodyModel& m, const Pose& p, int foot) {
  const auto sites = body::SitePositions(m, p);
  const char* side = foot == 0 ? "_l" : "_r";
  return 0.5 * (sites[m.FindSite(std::string("heel") + side)] + sites[m.FindSite(std::string("toe") + side)]);
}

// Every angle fixed, the root gliding forwards at `speed`: both feet slide at exactly that speed.
std::vector<Pose> Glide(const BodyModel& m, int frames, double speed) {
  std::vector<Pose> poses;
  for (int f = 0; f < frames; ++f) {
    Pose p = body::RestPose(m);
    p[1] -= speed * f * kDt;
    poses.push_back(p);
  }
  return poses;
}

TEST(FootSkate, GlidingFeetSkateAtTheRootsSpeed) {
  const BodyModel m = body::DefaultBodyModel();
  const auto poses = Glide(m, 40, 0.2);
  FootContacts all;
  for (auto& c : all) c.assign(poses.size(), true);
  const FootSkate s = MeasureFootSkate(m, poses, kDt, all);
  EXPECT_NEAR(s.mm_per_s, 200.0, 1e-6);
  EXPECT_NEAR(s.foot_mm_per_s[0], 200.0, 1e-6);
  EXPECT_NEAR(s.foot_mm_per_s[1], 200.0, 1e-6);
  EXPECT_NEAR(s.planted_s, 2 * 39 * kDt, 1e-9);
  EXPECT_EQ(s.planted_frames, 80);
  FootContacts none;
  for (auto& c : none) c.assign(poses.size(), false);
  EXPECT_EQ(MeasureFootSkate(m, poses, kDt, none).mm_per_s, 0.0);
}

TEST(FootContacts, ALiftedFootIsNotPlanted) {
  const BodyModel m = body::DefaultBodyModel();
  // The left leg lifts over frames 10..20 (hip and knee flex alike, so the shank stays upright and
  // the foot level; peak at 15) and is still otherwise.
  std::vector<Pose> poses;
  for (int f = 0; f < 31; ++f) {
    Pose p = body::RestPose(m);
    const double s = f >= 10 && f <= 20 ? std::sin(M_PI * (f - 10) / 10.0) : 0.0;
    p[body::JointTable(body::kHipL).pose_offset] = 40 * kDeg * s;
    p[body::JointTable(body::kKneeL).pose_offset] = 40 * kDeg * s;
    poses.push_back(p);
  }
  const FootContacts c = DetectFootContacts(m, poses, kDt);
  for (int f = 0; f < 31; ++f) EXPECT_TRUE(c[1][f]) << "right foot, frame " << f;
  for (int f = 0; f <= 9; ++f) EXPECT_TRUE(c[0][f]) << "left foot, frame " << f;
  for (int f = 21; f < 31; ++f) EXPECT_TRUE(c[0][f]) << "left foot, frame " << f;
  for (int f = 12; f <= 18; ++f) EXPECT_FALSE(c[0][f]) << "left foot, frame " << f;
  // A model without foot sites is refused by name.
  BodyModel bare = m;
  bare.sites.clear();
  EXPECT_THROW(DetectFootContacts(bare, poses, kDt), Error);
}

TEST(FootPlants, APlantedFootStaysWhereItWas) {
  const BodyModel m = body::DefaultBodyModel();
  const auto poses = Glide(m, 50, 0.2);
  // The left foot planted in frames 10..29 while the body glides 13 cm over it.
  FootContacts c;
  c[0].assign(poses.size(), false);
  c[1].assign(poses.size(), false);
  for (int f = 10; f < 30; ++f) c[0][f] = true;
  FootPlantOptions o;
  FootPlantReport rep;
  const auto out = RetargetFootPlants(m, poses, c, o, &rep);
  ASSERT_EQ(out.size(), poses.size());
  EXPECT_EQ(rep.solved_frames, 20);
  const double before = MeasureFootSkate(m, poses, kDt, c).mm_per_s, after = MeasureFootSkate(m, out, kDt, c).mm_per_s;
  EXPECT_NEAR(before, 200.0, 1e-6);
  EXPECT_LT(after, 5.0);  // ground truth: a planted foot does not move
  EXPECT_LT(rep.residual_mm_max, 2.0);
  // The foot stays at one point over the contact: its mean position then.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (int f = 10; f < 30; ++f) mean += FootCentre(m, poses[f], 0) / 20;
  for (int f = 10; f < 30; ++f) EXPECT_LT((FootCentre(m, out[f], 0) - mean).norm(), 2e-3) << "frame " << f;
  // Far from the contact nothing changes; within the limits everywhere; no jumps between frames.
  for (int f : {0, 1, 2, 3, 4, 5, 35, 40, 49}) EXPECT_EQ((out[f] - poses[f]).cwiseAbs().maxCoeff(), 0.0) << "frame " << f;
  for (const Pose& p : out) EXPECT_EQ(body::CountLimitViolations(m, p), 0);
  for (size_t f = 1; f < out.size(); ++f) {
    const Pose d = (out[f] - poses[f]) - (out[f - 1] - poses[f - 1]);
    EXPECT_LT(d.head<3>().norm(), 0.03) << "frame " << f;
    EXPECT_LT(d.tail<body::kNumDof - 3>().cwiseAbs().maxCoeff(), 8 * kDeg) << "frame " << f;
  }
  // The right foot, never planted, keeps its angles: only the root may carry it.
  const int hr = body::JointTable(body::kHipR).pose_offset;
  for (size_t f = 0; f < out.size(); ++f) EXPECT_NEAR((out[f] - poses[f]).segment<4>(hr).norm(), 0.0, 1e-9);
}

}  // namespace
}  // namespace mmt::motion
