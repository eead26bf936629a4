#include "mmt/body/body_model.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <random>

#include "mmt/body/exercise.h"
#include "mmt/core/error.h"

namespace mmt::body {
namespace {

constexpr double kDeg = M_PI / 180.0;

Pose RandomPoseWithinLimits(const BodyModel& m, std::mt19937& rng) {
  Pose p = RestPose(m);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  p.head<3>() += Eigen::Vector3d(u(rng) - 0.5, u(rng) - 0.5, 0.2 * (u(rng) - 0.5));
  for (int d = 3; d < kNumDof; ++d) {
    const double lo = std::max(m.limits[d].lower, -2.0), hi = std::min(m.limits[d].upper, 2.0);
    p[d] = lo + (hi - lo) * u(rng);
  }
  return p;
}

TEST(BodyModel, HasThePapersStructure) {
  EXPECT_EQ(kNumParts, 9);
  EXPECT_EQ(kNumJoints, 8);
  int dof = 6;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointInfo& info = JointTable(j);
    EXPECT_EQ(info.pose_offset, dof) << info.name;
    EXPECT_EQ(info.child_part, j + 1);
    dof += info.dof;
  }
  EXPECT_EQ(dof, kNumDof);
  EXPECT_EQ(JointTable(kShoulderL).dof, 3);
  EXPECT_EQ(JointTable(kHipR).dof, 3);
  EXPECT_EQ(JointTable(kElbowR).dof, 1);
  EXPECT_EQ(JointTable(kKneeL).dof, 1);
  EXPECT_EQ(JointTable(kElbowL).parent_part, kUpperArmL);
  EXPECT_EQ(PartFromName("lower_leg_r"), kLowerLegR);
  EXPECT_EQ(JointFromName("knee_l"), kKneeL);
  EXPECT_STREQ(DofName(21), "knee_r");
}

TEST(BodyModel, DefaultSubjectIsAnatomicallyPlausible) {
  const BodyModel m = DefaultBodyModel();
  EXPECT_NO_THROW(m.Check());
  const auto site = [&](const char* n) { return m.sites[m.FindSite(n)].point_in_rest; };
  EXPECT_NEAR(site("head_top").z(), 1.75, 0.02);
  EXPECT_NEAR(site("heel_l").z(), 0.0, 1e-9);
  EXPECT_GT(m.joint_in_rest[kShoulderL].x(), 0.0) << "left is +X";
  EXPECT_LT(site("toe_l").y(), site("heel_l").y()) << "the subject faces -Y";
  EXPECT_NEAR((m.joint_in_rest[kElbowL] - m.joint_in_rest[kShoulderL]).norm(), 0.186 * 1.75, 1e-9);
  EXPECT_NEAR((m.joint_in_rest[kKneeR] - m.joint_in_rest[kHipR]).norm(), 0.245 * 1.75, 1e-9);
  // Left and right mirror each other.
  for (auto [l, r] : {std::pair{kShoulderL, kShoulderR}, {kElbowL, kElbowR}, {kHipL, kHipR}, {kKneeL, kKneeR}}) {
    EXPECT_NEAR(m.joint_in_rest[l].x(), -m.joint_in_rest[r].x(), 1e-12);
    EXPECT_NEAR(m.joint_in_rest[l].z(), m.joint_in_rest[r].z(), 1e-12);
  }
}

TEST(BodyModel, RestPoseIsIdentity) {
  const BodyModel m = DefaultBodyModel();
  for (const Rigid3d& t : WorldFromParts(m, RestPose(m))) {
    EXPECT_LT((t.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-15);
    EXPECT_LT(t.translation.norm(), 1e-15);
  }
}

TEST(BodyModel, FlexionMovesLimbsTheAnatomicalWay) {
  const BodyModel m = DefaultBodyModel();
  const int wrist = m.FindSite("wrist_l"), ankle = m.FindSite("ankle_r");
  const auto rest_sites = SitePositions(m, RestPose(m));
  Pose p = RestPose(m);
  p[JointTable(kElbowL).pose_offset] = 90 * kDeg;
  p[JointTable(kKneeR).pose_offset] = 90 * kDeg;
  const auto sites = SitePositions(m, p);
  const auto joints = JointPositions(m, p);
  // Elbow flexed 90 degrees: the forearm points forward (-Y), its length unchanged.
  const Eigen::Vector3d forearm = sites[wrist] - joints[kElbowL];
  EXPECT_NEAR(forearm.y(), -0.146 * 1.75, 1e-9);
  EXPECT_NEAR(forearm.norm(), (rest_sites[wrist] - m.joint_in_rest[kElbowL]).norm(), 1e-12);
  // Knee flexed 90 degrees: the shank points backwards (+Y).
  const Eigen::Vector3d shank = sites[ankle] - joints[kKneeR];
  EXPECT_NEAR(shank.y(), 0.246 * 1.75, 1e-9);
  // Shoulder flexion raises the arm forwards.
  Pose q = RestPose(m);
  q[JointTable(kShoulderR).pose_offset] = 60 * kDeg;
  const auto jq = JointPositions(m, q);
  EXPECT_LT(jq[kElbowR].y(), -0.1);
}

TEST(BodyModel, RandomPosesAreRigidPerPart) {
  const BodyModel m = DefaultBodyModel();
  std::mt19937 rng(11);
  for (int i = 0; i < 50; ++i) {
    const Pose p = RandomPoseWithinLimits(m, rng);
    const auto parts = WorldFromParts(m, p);
    for (const Rigid3d& t : parts) {
      EXPECT_LT((t.rotation.transpose() * t.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(t.rotation.determinant(), 1.0, 1e-12);
    }
    // A joint is where both parts it connects put it.
    const auto joints = JointPositions(m, p);
    for (int j = 0; j < kNumJoints; ++j) {
      EXPECT_LT((parts[JointTable(j).child_part] * m.joint_in_rest[j] - joints[j]).norm(), 1e-12);
    }
    // The root is at the pose's root position.
    EXPECT_LT((parts[kTorso] * m.root_in_rest - p.head<3>()).norm(), 1e-12);
  }
}

TEST(BodyModel, TorsoRotationRotatesTheWholeBodyAboutTheRoot) {
  const BodyModel m = DefaultBodyModel();
  Pose p = RestPose(m);
  const Eigen::Vector3d w(0.3, -1.1, 0.4);
  p.segment<3>(3) = w;
  const Eigen::Matrix3d r = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  const auto sites = SitePositions(m, p);
  for (size_t s = 0; s < m.sites.size(); ++s) {
    const Eigen::Vector3d expected = r * (m.sites[s].point_in_rest - m.root_in_rest) + m.root_in_rest;
    EXPECT_LT((sites[s] - expected).norm(), 1e-12) << m.sites[s].name;
  }
}

// FK is templated on the scalar; with Ceres Jets its derivatives must match central differences.
TEST(BodyModel, JetDerivativesMatchFiniteDifferences) {
  const BodyModel m = DefaultBodyModel();
  std::mt19937 rng(5);
  const Pose p = RandomPoseWithinLimits(m, rng);
  using Jet = ceres::Jet<double, kNumDof>;
  std::array<Jet, kNumDof> x;
  for (int d = 0; d < kNumDof; ++d) x[d] = Jet(p[d], d);
  std::array<Rigid3<Jet>, kNumParts> parts;
  WorldFromParts<Jet>(m, x.data(), &parts);
  const Eigen::Vector3d hand = m.sites[m.FindSite("hand_r")].point_in_rest;
  const Eigen::Matrix<Jet, 3, 1> hand_jet = parts[kLowerArmR] * hand.cast<Jet>();
  for (int d = 0; d < kNumDof; ++d) {
    constexpr double h = 1e-6;
    Pose a = p, b = p;
    a[d] += h;
    b[d] -= h;
    const Eigen::Vector3d fd = (WorldFromParts(m, a)[kLowerArmR] * hand - WorldFromParts(m, b)[kLowerArmR] * hand) / (2 * h);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(hand_jet[k].v[d], fd[k], 1e-7) << DofName(d);
  }
}

TEST(BodyModel, JetDerivativeIsFiniteAtZeroRotation) {
  const BodyModel m = DefaultBodyModel();
  using Jet = ceres::Jet<double, kNumDof>;
  std::array<Jet, kNumDof> x;
  const Pose rest = RestPose(m);
  for (int d = 0; d < kNumDof; ++d) x[d] = Jet(rest[d], d);
  std::array<Rigid3<Jet>, kNumParts> parts;
  WorldFromParts<Jet>(m, x.data(), &parts);
  const Eigen::Matrix<Jet, 3, 1> e = parts[kUpperArmL] * m.joint_in_rest[kElbowL].cast<Jet>();
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(e[k].v.allFinite());
  // d(elbow)/d(shoulder rotation) at rest = omega x (elbow - shoulder) in joint-frame axes.
  const Eigen::Vector3d arm = m.joint_in_rest[kElbowL] - m.joint_in_rest[kShoulderL];
  const Eigen::Vector3d axis0 = m.rest_from_joint[kShoulderL].col(0);
  const Eigen::Vector3d expected = axis0.cross(arm);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k].v[JointTable(kShoulderL).pose_offset], expected[k], 1e-12);
}

TEST(BodyModel, PoseFromPartRotationsInvertsForwardKinematics) {
  const BodyModel m = DefaultBodyModel();
  std::mt19937 rng(9);
  for (int i = 0; i < 50; ++i) {
    Pose p = RandomPoseWithinLimits(m, rng);
    const auto parts = WorldFromParts(m, p);
    std::array<Eigen::Matrix3d, kNumParts> rot;
    for (int k = 0; k < kNumParts; ++k) rot[k] = parts[k].rotation;
    PoseFromRotationsReport rep;
    const Pose back = PoseFromPartRotations(m, p.head<3>(), rot, &rep);
    const auto a = JointPositions(m, p), b = JointPositions(m, back);
    for (int j = 0; j < kNumJoints; ++j) EXPECT_LT((a[j] - b[j]).norm(), 1e-12);
    for (double r : rep.hinge_residual_rad) EXPECT_LT(r, 1e-7);
  }
}

// Hard cases: joints at their limits, 180-degree torso rotations and 90-degree pitches.
TEST(BodyModel, ExactAtLimitsAndAtGimbalLockAngles) {
  const BodyModel m = DefaultBodyModel();
  std::vector<Pose> poses;
  Pose at_limits = RestPose(m);
  for (int d = 6; d < kNumDof; ++d) at_limits[d] = (d % 2) ? m.limits[d].upper : m.limits[d].lower;
  poses.push_back(at_limits);
  for (const Eigen::Vector3d& w : std::vector<Eigen::Vector3d>{Eigen::Vector3d(0, M_PI / 2, 0), Eigen::Vector3d(M_PI / 2, 0, 0),
                                                               Eigen::Vector3d(0, 0, M_PI), Eigen::Vector3d(M_PI * (1 - 1e-12), 0, 0)}) {
    Pose p = RestPose(m);
    p.segment<3>(3) = w;
    p.segment<3>(JointTable(kShoulderL).pose_offset) = Eigen::Vector3d(M_PI / 2, 0, 0);
    p.segment<3>(JointTable(kHipR).pose_offset) = Eigen::Vector3d(0, M_PI / 2, 0);
    poses.push_back(p);
  }
  for (const Pose& p : poses) {
    const auto parts = WorldFromParts(m, p);
    std::array<Eigen::Matrix3d, kNumParts> rot;
    for (int k = 0; k < kNumParts; ++k) rot[k] = parts[k].rotation;
    const Pose back = PoseFromPartRotations(m, p.head<3>(), rot);
    const auto a = SitePositions(m, p), b = SitePositions(m, back);
    for (size_t s = 0; s < a.size(); ++s) EXPECT_LT((a[s] - b[s]).norm(), 1e-10) << m.sites[s].name;
  }
  EXPECT_EQ(CountLimitViolations(m, at_limits), 0);
}

TEST(BodyModel, LimitsClampAndCount) {
  const BodyModel m = DefaultBodyModel();
  Pose p = RestPose(m);
  p[JointTable(kElbowR).pose_offset] = 3.0;  // beyond 150 degrees
  p[JointTable(kKneeL).pose_offset] = -1.0;  // hyperextended
  EXPECT_EQ(CountLimitViolations(m, p), 2);
  ClampToLimits(m, &p);
  EXPECT_EQ(CountLimitViolations(m, p), 0);
  EXPECT_DOUBLE_EQ(p[JointTable(kElbowR).pose_offset], 150 * kDeg);
  EXPECT_DOUBLE_EQ(p[JointTable(kKneeL).pose_offset], -5 * kDeg);
}

TEST(BodyModel, CheckNamesTheBadField) {
  BodyModel m = DefaultBodyModel();
  m.rest_from_joint[kHipL](0, 0) = 2.0;
  try {
    m.Check();
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("joints.hip_l.frame"), std::string::npos) << e.what();
  }
  BodyModel n = DefaultBodyModel();
  n.joint_in_rest[kKneeR].x() = std::nan("");
  EXPECT_THROW(n.Check(), Error);
}

TEST(Exercise, OneJointMovesThroughItsRangeFromRestToRest) {
  const BodyModel m = DefaultBodyModel();
  for (int j = 0; j < kNumJoints; ++j) {
    const auto poses = ExerciseMotion(m, j, 31);
    ASSERT_EQ(poses.size(), 31u);
    EXPECT_LT((poses.front() - RestPose(m)).norm(), 1e-12);
    EXPECT_LT((poses.back() - RestPose(m)).norm(), 1e-12);
    const JointInfo& info = JointTable(j);
    for (const Pose& p : poses) {
      for (int d = 0; d < kNumDof; ++d) {
        if (d < info.pose_offset || d >= info.pose_offset + info.dof) EXPECT_EQ(p[d], RestPose(m)[d]);
      }
      EXPECT_EQ(CountLimitViolations(m, p), 0);
    }
    for (int k = 0; k < info.dof; ++k) {
      double peak = 0;
      for (const Pose& p : poses) peak = std::max(peak, std::abs(p[info.pose_offset + k]));
      EXPECT_NEAR(peak, std::abs(ExerciseAmplitude(m, info.pose_offset + k)), 0.02) << info.name << " dof " << k;
      EXPECT_GT(peak, 20 * kDeg);
    }
  }
}

}  // namespace
}  // namespace mmt::body
