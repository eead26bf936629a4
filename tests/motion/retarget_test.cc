#include "mmt/motion/retarget.h"

#include <gtest/gtest.h>

#include <random>

#include "mmt/core/error.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"

namespace mmt::motion {
namespace {

using body::BodyModel;
using body::Pose;
constexpr double kDeg = M_PI / 180.0;

std::vector<Pose> RandomPoses(const BodyModel& m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Pose> poses;
  for (int i = 0; i < n; ++i) {
    Pose p = body::RestPose(m);
    p.head<3>() += Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0.1 * u(rng));
    for (int d = 3; d < body::kNumDof; ++d) {
      const double lo = std::max(m.limits[d].lower, -1.5), hi = std::min(m.limits[d].upper, 1.5);
      p[d] = lo + (hi - lo) * u(rng);
    }
    poses.push_back(p);
  }
  return poses;
}

// Poses at which the BVH's ZXY Euler angles lock (middle angle, about X, at +-90 degrees), and
// poses with every DOF at a limit.
std::vector<Pose> HardPoses(const BodyModel& m) {
  std::vector<Pose> poses;
  for (double pitch : {90.0, -90.0}) {
    Pose p = body::RestPose(m);
    p.segment<3>(3) = Eigen::Vector3d(pitch * kDeg, 0, 0);  // torso about world X
    // Shoulders and hips about world X too (their local rotation vector in rest axes is (+-90, 0, 0)).
    for (int j : {body::kShoulderL, body::kShoulderR, body::kHipL, body::kHipR}) {
      p.segment<3>(body::JointTable(j).pose_offset) = m.rest_from_joint[j].transpose() * Eigen::Vector3d(pitch * kDeg, 0, 0);
    }
    poses.push_back(p);
  }
  for (int side : {0, 1}) {
    Pose p = body::RestPose(m);
    for (int d = 6; d < body::kNumDof; ++d) p[d] = (d + side) % 2 ? m.limits[d].upper : m.limits[d].lower;
    poses.push_back(p);
  }
  return poses;
}

double MaxPositionError(const BodyModel& m, const std::vector<Pose>& a, const std::vector<Pose>& b) {
  double e = 0;
  for (size_t f = 0; f < a.size(); ++f) e = std::max(e, body::MaxJointSiteDistance(m, a[f], b[f]));
  return e;
}

TEST(ModelClip, SkeletonIsOurModelInYUpMetres) {
  const BodyModel m = body::DefaultBodyModel();
  Pose p = body::RestPose(m);
  p.head<3>() = Eigen::Vector3d(0.5, -0.25, 1.0);
  const MotionClip c = ModelMotionToClip(m, {p}, 1.0 / 30);
  ASSERT_EQ(c.joints.size(), 10u) << "nine parts and the neck";
  EXPECT_EQ(c.num_channels, 6 + 9 * 3);
  EXPECT_EQ(c.joints[0].name, "torso");
  EXPECT_EQ(c.joints[body::kLowerLegR].name, "lower_leg_r");
  EXPECT_TRUE(c.joints[body::kLowerArmL].has_end_site);
  // World (x, y, z) Z-up is (x, z, -y) in the Y-up file, in metres.
  EXPECT_NEAR(c.frames[0][0], 0.5, 1e-12);
  EXPECT_NEAR(c.frames[0][1], 1.0, 1e-12);
  EXPECT_NEAR(c.frames[0][2], 0.25, 1e-12);
  EXPECT_NEAR(c.joints[0].offset.y(), m.root_in_rest.z(), 1e-12);
  // The file's skeleton in its rest pose is our model's, turned.
  const auto rest = JointPositions(c, -1);
  for (int j = 0; j < body::kNumJoints; ++j) {
    const Eigen::Vector3d w = m.joint_in_rest[j];
    EXPECT_LT((rest[j + 1] - Eigen::Vector3d(w.x(), w.z(), -w.y())).norm(), 1e-12);
  }
  // The neck ends at the top of the head.
  const int neck = c.FindJoint(kNeckJointName);
  ASSERT_GE(neck, 0);
  ASSERT_TRUE(c.joints[neck].has_end_site);
  const Eigen::Vector3d top = m.sites[m.FindSite("head_top")].point_in_rest;
  EXPECT_LT((GlobalTransforms(c, -1)[neck] * c.joints[neck].end_site - Eigen::Vector3d(top.x(), top.z(), -top.y())).norm(), 1e-12);
}

// The foundation's round trip: poses -> BVH text -> poses returns every joint to 1e-6 m, also
// at gimbal-lock angles and at joint limits.
TEST(Retarget, OwnBvhRoundTripIsExactIncludingHardPoses) {
  const BodyModel m = body::DefaultBodyModel();
  std::vector<Pose> poses = RandomPoses(m, 60, 1);
  for (const Pose& p : HardPoses(m)) poses.push_back(p);
  for (bool y_up : {true, false}) {
    ModelClipOptions o;
    o.y_up = y_up;
    o.units_per_metre = y_up ? 100.0 : 1.0;
    const MotionClip read = ParseBvh(FormatBvh(ModelMotionToClip(m, poses, 1.0 / 30, o)), "own.bvh");
    RetargetReport rep;
    const std::vector<Pose> back = RetargetToModel(read, m, {}, &rep);
    ASSERT_EQ(back.size(), poses.size());
    EXPECT_LT(MaxPositionError(m, poses, back), 1e-6) << (y_up ? "Y-up cm" : "Z-up m");
    EXPECT_EQ(rep.up_axis, y_up ? "y" : "z");
    EXPECT_NEAR(rep.scale, 1.0 / o.units_per_metre, 1e-12);
    for (int h = 0; h < 4; ++h) EXPECT_LT(rep.hinge_residual_deg_max[h], 1e-6);
  }
}

// A source subject with other proportions, standing in a T-pose at rest: every model bone must
// point where the source bone points.
TEST(Retarget, OtherProportionsAndATPoseSource) {
  body::BodyDimensions dims;
  dims.height_m = 1.92;
  dims.arm_abduction_deg = 90.0;
  dims.leg_length_scale = 1.1;
  const BodyModel source = body::MakeBodyModel(dims, "tall");
  const BodyModel target = body::DefaultBodyModel();
  const std::vector<Pose> poses = RandomPoses(source, 40, 2);
  const MotionClip clip = ParseBvh(FormatBvh(ModelMotionToClip(source, poses, 1.0 / 30)), "tall.bvh");
  RetargetReport rep;
  const std::vector<Pose> out = RetargetToModel(clip, target, {}, &rep);
  EXPECT_NEAR(rep.scale, 1.75 / 1.92 / 1.1, 1e-9);
  for (int h = 0; h < 4; ++h) {
    EXPECT_TRUE(rep.hinge_axis_measured[h]);
    EXPECT_LT(rep.hinge_residual_deg_max[h], 1e-6);
  }
  double worst = 0;
  for (size_t f = 0; f < poses.size(); ++f) {
    const auto js = body::JointPositions(source, poses[f]), jt = body::JointPositions(target, out[f]);
    const auto ss = body::SitePositions(source, poses[f]), st = body::SitePositions(target, out[f]);
    auto dir = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (b - a).normalized(); };
    const int wl = target.FindSite("wrist_l"), ar = target.FindSite("ankle_r");
    const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> bones = {
        {dir(js[body::kShoulderL], js[body::kElbowL]), dir(jt[body::kShoulderL], jt[body::kElbowL])},
        {dir(js[body::kElbowL], ss[wl]), dir(jt[body::kElbowL], st[wl])},
        {dir(js[body::kHipR], js[body::kKneeR]), dir(jt[body::kHipR], jt[body::kKneeR])},
        {dir(js[body::kKneeR], ss[ar]), dir(jt[body::kKneeR], st[ar])}};
    for (const auto& [a, b] : bones) worst = std::max(worst, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
  }
  EXPECT_LT(worst / kDeg, 1e-5);  // the measured hinge axis is exact to ~1e-8 rad
}

TEST(Retarget, UnmappableSkeletonIsAClearError) {
  MotionClip c;
  SkeletonJoint hips;
  hips.name = "Hips";
  hips.channels = {Channel::kXposition, Channel::kYposition, Channel::kZposition};
  c.AddJoint(hips);
  SkeletonJoint spine;
  spine.name = "Spine";
  spine.parent = 0;
  spine.offset = {0, 10, 0};
  c.AddJoint(spine);
  c.frame_time_s = 0.01;
  c.frames = {{0, 0, 0}};
  try {
    RetargetToModel(c, body::DefaultBodyModel());
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no joint for upper_arm_l"), std::string::npos) << m;
    EXPECT_NE(m.find("joints in the file: Hips Spine"), std::string::npos) << m;
    EXPECT_NE(m.find("--map"), std::string::npos) << m;
  }
}

TEST(Retarget, ExplicitMapForUnusualNames) {
  const BodyModel m = body::DefaultBodyModel();
  const std::vector<Pose> poses = RandomPoses(m, 10, 3);
  MotionClip c = ModelMotionToClip(m, poses, 1.0 / 30);
  c.joints[body::kUpperArmL].name = "Bone_07";
  RetargetOptions o;
  EXPECT_THROW(RetargetToModel(c, m, o), Error);
  o.joint_map["upper_arm_l"] = "Bone_07";
  EXPECT_LT(MaxPositionError(m, poses, RetargetToModel(c, m, o)), 1e-9);
  o.joint_map["upper_arm_l"] = "Nope";
  EXPECT_THROW(RetargetToModel(c, m, o), Error);
  o.joint_map = {{"elbowish", "Bone_07"}};
  EXPECT_THROW(RetargetToModel(c, m, o), Error);
}

TEST(Retarget, AliasesCoverCommonNamingSchemes) {
  EXPECT_EQ(RetargetAliases("upper_arm_r")[1], "RightArm");
  const auto& leg = RetargetAliases("lower_leg_l");
  EXPECT_NE(std::find(leg.begin(), leg.end(), "ltibia"), leg.end());
  const auto& hip = RetargetAliases("upper_leg_r");
  EXPECT_NE(std::find(hip.begin(), hip.end(), "rfemur"), hip.end());
  EXPECT_THROW(RetargetAliases("tail"), Error);
}

}  // namespace
}  // namespace mmt::motion
