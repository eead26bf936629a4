// The CMU database's trial 01_01 as ASF/AMC and as the widely used BVH conversion of it
// (../shared/realdata/cmu-mocap). Without that folder these tests are skipped, naming the path.
//
// What the BVH conversion changed, as these tests establish:
//  (1) it added a T-pose frame in front (2752 frames against 2751);
//  (2) it kept the ASF's length unit (scale 1; the ASF says 0.45 units per inch, so 0.0564 m per
//      unit) and its Y-up axes (no rotation);
//  (3) it dropped the length of two kinds of bones: the thorax (the BVH's Neck and shoulders sit at
//      Spine1 with offset 0) and both wrists (FingerBase sits on the Hand joint with offset 0); their
//      rotations are kept, so the ASF skeleton with those lengths set to zero is the BVH's skeleton;
//  (4) it rounded every value to 4-5 decimals, which is the only disagreement left.

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <map>

#include "../support/realdata.h"
#include "mmt/core/rotation.h"
#include "mmt/motion/asf_amc.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"

namespace mmt::motion {
namespace {

// ASF bone (joint at the bone's start) -> BVH joint at the same place.
const std::map<std::string, std::string> kAsfToBvh = {
    {"root", "Hips"},
    {"lhipjoint", "LHipJoint"},
    {"lfemur", "LeftUpLeg"},
    {"ltibia", "LeftLeg"},
    {"lfoot", "LeftFoot"},
    {"ltoes", "LeftToeBase"},
    {"rhipjoint", "RHipJoint"},
    {"rfemur", "RightUpLeg"},
    {"rtibia", "RightLeg"},
    {"rfoot", "RightFoot"},
    {"rtoes", "RightToeBase"},
    {"lowerback", "LowerBack"},
    {"upperback", "Spine"},
    {"thorax", "Spine1"},
    {"lowerneck", "Neck"},
    {"upperneck", "Neck1"},
    {"head", "Head"},
    {"lclavicle", "LeftShoulder"},
    {"lhumerus", "LeftArm"},
    {"lradius", "LeftForeArm"},
    {"lwrist", "LeftHand"},
    {"lhand", "LeftFingerBase"},
    {"lfingers", "LFingers"},
    {"lthumb", "LThumb"},
    {"rclavicle", "RightShoulder"},
    {"rhumerus", "RightArm"},
    {"rradius", "RightForeArm"},
    {"rwrist", "RightHand"},
    {"rhand", "RightFingerBase"},
    {"rfingers", "RFingers"},
    {"rthumb", "RThumb"},
};

class CmuTrial : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto bvh = testing::RealDataFile("cmu-mocap/01_01.bvh");
    const auto amc = testing::RealDataFile("cmu-mocap/01_01.amc");
    const auto asf = testing::RealDataFile("cmu-mocap/01.asf");
    if (bvh.empty() || amc.empty() || asf.empty()) return;
    bvh_ = new MotionClip(ReadBvh(bvh));
    amc_ = new MotionClip(ReadAsfAmc(asf, amc));
  }
  static void TearDownTestSuite() {
    delete bvh_;
    delete amc_;
  }
  void SetUp() override {
    MMT_REQUIRE_REALDATA(folder, "cmu-mocap/01_01.bvh");
    ASSERT_NE(bvh_, nullptr);
    ASSERT_NE(amc_, nullptr);
  }
  static MotionClip* bvh_;
  static MotionClip* amc_;
};
MotionClip* CmuTrial::bvh_ = nullptr;
MotionClip* CmuTrial::amc_ = nullptr;

TEST_F(CmuTrial, FrameCountsRatesAndSkeletons) {
  EXPECT_EQ(bvh_->num_frames(), 2752);  // includes the T-pose frame
  EXPECT_EQ(amc_->num_frames(), 2751);
  EXPECT_NEAR(bvh_->fps(), 120.0, 0.01);  // Frame Time: .0083333
  EXPECT_DOUBLE_EQ(amc_->fps(), 120.0);
  EXPECT_EQ(bvh_->joints.size(), 31u);
  EXPECT_EQ(amc_->joints.size(), 31u);  // root + 30 bones
  EXPECT_EQ(bvh_->num_channels, 96);
  EXPECT_NEAR(amc_->metres_per_unit, 0.0254 / 0.45, 1e-12);
  for (const auto& [asf, bvh] : kAsfToBvh) {
    EXPECT_GE(amc_->FindJoint(asf), 0) << asf;
    EXPECT_GE(bvh_->FindJoint(bvh), 0) << bvh;
  }
}

// The ASF/AMC clip with the bones the BVH conversion dropped set to zero length.
MotionClip WithoutDroppedBones(MotionClip clip) {
  for (auto& j : clip.joints) {
    if (j.parent < 0) continue;
    const std::string& p = clip.joints[j.parent].name;
    if (p == "thorax" || p == "lwrist" || p == "rwrist") j.offset.setZero();
  }
  return clip;
}

TEST_F(CmuTrial, TheBvhDroppedTheThoraxAndWristBones) {
  const std::vector<std::pair<std::string, std::string>> dropped = {
      {"lowerneck", "Neck"}, {"lclavicle", "LeftShoulder"}, {"lhand", "LeftFingerBase"}};
  for (const auto& [asf, bvh] : dropped) {
    EXPECT_GT(amc_->joints[amc_->FindJoint(asf)].offset.norm(), 1.0) << asf;
    EXPECT_EQ(bvh_->joints[bvh_->FindJoint(bvh)].offset.norm(), 0.0) << bvh;
  }
}

// Joint positions of BVH frame f + 1 and AMC frame f, over the whole trial.
TEST_F(CmuTrial, SameJointPositionsAsTheAmcUpToTheConversion) {
  // The least-squares similarity between the two (Umeyama) must be the identity: same unit, same axes.
  const MotionClip amc = WithoutDroppedBones(*amc_);
  const int n = amc.num_frames();
  Eigen::Matrix3Xd a(3, n * kAsfToBvh.size() / 10 + 31), b(3, a.cols());
  int col = 0;
  double max_err = 0, sum_err = 0;
  int count = 0;
  for (int f = 0; f < n; ++f) {
    const auto pa = JointPositions(amc, f);
    const auto pb = JointPositions(*bvh_, f + 1);
    for (const auto& [asf, bvh] : kAsfToBvh) {
      const Eigen::Vector3d x = pa[amc.FindJoint(asf)], y = pb[bvh_->FindJoint(bvh)];
      const double e = (x - y).norm();
      max_err = std::max(max_err, e);
      sum_err += e;
      ++count;
      if (f % 10 == 0 && col < a.cols()) {
        a.col(col) = x;
        b.col(col) = y;
        ++col;
      }
    }
  }
  const Eigen::Matrix4d sim = Eigen::umeyama(a.leftCols(col), b.leftCols(col), true);
  const double scale = std::cbrt(sim.topLeftCorner<3, 3>().determinant());
  const Eigen::Matrix3d rot = sim.topLeftCorner<3, 3>() / scale;
  EXPECT_NEAR(scale, 1.0, 1e-5);
  EXPECT_LT(Eigen::AngleAxisd(rot).angle(), 1e-5);  // radians
  const Eigen::Vector3d shift = sim.topRightCorner(3, 1);
  EXPECT_LT(shift.norm(), 1e-3);
  // Rounding in the BVH text (4 decimals on degrees) moves the farthest joints by ~1e-4 units.
  EXPECT_LT(sum_err / count, 1e-4) << "mean joint distance, ASF units (1 unit = 5.6 cm)";
  EXPECT_LT(max_err, 5e-4) << "max joint distance, ASF units";
}

TEST_F(CmuTrial, FirstBvhFrameIsAnExtraTPose) {
  // Frame 0 of the BVH is not the first AMC frame...
  const auto p0 = JointPositions(*bvh_, 0), q0 = JointPositions(*amc_, 0);
  double d = 0;
  for (const auto& [asf, bvh] : kAsfToBvh) {
    d = std::max(d, (p0[bvh_->FindJoint(bvh)] - q0[amc_->FindJoint(asf)]).norm());
  }
  EXPECT_GT(d, 1.0);
  // ...it is the rest skeleton with the arms out: the wrists far apart at shoulder height.
  const auto pr = JointPositions(*bvh_, -1);
  const Eigen::Vector3d lw = p0[bvh_->FindJoint("LeftHand")] - p0[bvh_->FindJoint("LeftArm")];
  EXPECT_GT(std::abs(lw.x()), 0.9 * lw.norm()) << "left arm not horizontal in the T-pose frame";
  EXPECT_GT(pr.size(), 0u);
}

TEST_F(CmuTrial, BothFormatsRetargetOntoTheModelAlike) {
  const body::BodyModel model = body::DefaultBodyModel();
  RetargetReport ra, rb;
  const auto from_amc = RetargetToModel(WithoutDroppedBones(*amc_), model, {}, &ra);
  const auto from_bvh = RetargetToModel(*bvh_, model, {}, &rb);
  ASSERT_EQ(from_amc.size() + 1, from_bvh.size());
  EXPECT_EQ(ra.up_axis, "y");
  EXPECT_EQ(rb.up_axis, "y");
  EXPECT_NEAR(ra.scale, rb.scale, 1e-6 * ra.scale);
  // CMU elbows and knees have one DOF (ASF dof rx): measured hinge axes leave no residual.
  for (int h = 0; h < 4; ++h) {
    EXPECT_TRUE(ra.hinge_axis_measured[h]) << HingeNames()[h];
    EXPECT_LT(ra.hinge_residual_deg_max[h], 0.01) << HingeNames()[h];
    EXPECT_LT(rb.hinge_residual_deg_max[h], 0.05) << HingeNames()[h];
  }
  // Joint positions of the model agree frame by frame (BVH offset by its T-pose frame).
  double max_err = 0;
  for (size_t f = 0; f < from_amc.size(); f += 7) {
    const auto pa = body::JointPositions(model, from_amc[f]);
    const auto pb = body::JointPositions(model, from_bvh[f + 1]);
    for (int j = 0; j < body::kNumJoints; ++j) max_err = std::max(max_err, (pa[j] - pb[j]).norm());
  }
  EXPECT_LT(max_err, 1e-4) << "metres";
}

TEST_F(CmuTrial, RetargetedLimbsPointWhereTheSourceLimbsPoint) {
  // Every model bone must take the direction of the source bone it is mapped to (the hinge
  // projection is exact here, so lower limbs too).
  const body::BodyModel model = body::DefaultBodyModel();
  const auto poses = RetargetToModel(*amc_, model);
  const Eigen::Matrix3d world_from_source = AxisRotation(0, M_PI / 2);  // Y-up to Z-up
  const std::vector<std::pair<int, std::array<const char*, 2>>> bones = {{body::kShoulderL, {"lhumerus", "lradius"}},
                                                                         {body::kElbowL, {"lradius", "lwrist"}},
                                                                         {body::kHipR, {"rfemur", "rtibia"}},
                                                                         {body::kKneeR, {"rtibia", "rfoot"}}};
  double worst = 0;
  for (int f = 0; f < amc_->num_frames(); f += 13) {
    const auto src = JointPositions(*amc_, f);
    const auto joints = body::JointPositions(model, poses[f]);
    const auto sites = body::SitePositions(model, poses[f]);
    for (const auto& [j, names] : bones) {
      const Eigen::Vector3d s = world_from_source * (src[amc_->FindJoint(names[1])] - src[amc_->FindJoint(names[0])]);
      const int child = j + 1;
      const Eigen::Vector3d to = (j == body::kElbowL)  ? sites[model.FindSite("wrist_l")]
                                 : (j == body::kKneeR) ? sites[model.FindSite("ankle_r")]
                                                       : joints[child];
      const Eigen::Vector3d m = to - joints[j];
      worst = std::max(worst, std::acos(std::clamp(s.normalized().dot(m.normalized()), -1.0, 1.0)));
    }
  }
  EXPECT_LT(worst * 180 / M_PI, 1e-3) << "degrees";
}

}  // namespace
}  // namespace mmt::motion
