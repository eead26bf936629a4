#include "mmt/motion/asf_amc.h"

#include <gtest/gtest.h>

#include "../support/replace.h"
#include "../support/temp_dir.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"

namespace mmt::motion {
namespace {

constexpr const char* kAsf = R"(# a two-bone arm
:version 1.10
:name test
:units
  mass 1.0
  length 1.0
  angle deg
:root
   order TX TY TZ RX RY RZ
   axis XYZ
   position 0 0 0
   orientation 0 0 0
:bonedata
  begin
     id 1
     name upper
     direction 0 -1 0
     length 2
     axis 0 0 90 XYZ
     dof rx ry rz
     limits (-180.0 180.0)
            (-180.0 180.0)
            (-180.0 180.0)
  end
  begin
     id 2
     name lower
     direction 0 -1 0
     length 3
     axis 0 0 0 XYZ
     dof rx
  end
:hierarchy
  begin
    root upper
    upper lower
  end
)";

constexpr const char* kAmc = R"(:FULLY-SPECIFIED
:DEGREES
1
root 0 0 0 0 0 0
upper 0 0 0
lower 0
2
root 1 2 3 0 0 0
upper 90 0 0
lower 90
)";

using testing::Replace;

TEST(AsfAmc, SkeletonAndFrames) {
  const MotionClip c = ParseAsfAmc(kAsf, "t.asf", kAmc, "t.amc");
  ASSERT_EQ(c.joints.size(), 3u);
  EXPECT_EQ(c.joints[0].name, "root");
  EXPECT_EQ(c.joints[2].name, "lower");
  EXPECT_EQ(c.num_frames(), 2);
  EXPECT_DOUBLE_EQ(c.fps(), 120.0);
  EXPECT_DOUBLE_EQ(c.metres_per_unit, 0.0254);
  EXPECT_TRUE(c.joints[2].has_end_site);
  // Rest: the arm hangs down.
  const auto rest = JointPositions(c, -1);
  EXPECT_LT((rest[2] - Eigen::Vector3d(0, -2, 0)).norm(), 1e-12);
}

// Frame 2 by hand. upper: C = Rz(90), M = Rx(90): C M C^-1 is a rotation of 90 degrees about
// C's x axis = world +Y, which leaves the downward bone where it is: lower starts at (1, 0, 3).
// lower: Rx(90) after Ry(90): its bone (0,-3,0) goes to Ry90 Rx90 (0,-3,0) = (-3, 0, 0).
TEST(AsfAmc, LocalFramesAndDofOrderFollowTheAcclaimConvention) {
  const MotionClip c = ParseAsfAmc(kAsf, "t.asf", kAmc, "t.amc");
  const auto g = GlobalTransforms(c, 1);
  EXPECT_LT((g[0].translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  EXPECT_LT((g[2].translation - Eigen::Vector3d(1, 0, 3)).norm(), 1e-12);
  EXPECT_LT((g[2] * c.joints[2].end_site - Eigen::Vector3d(-2, 0, 3)).norm(), 1e-12);
}

TEST(AsfAmc, RadiansAndLengthUnits) {
  std::string asf = Replace(Replace(kAsf, "angle deg", "angle rad"), "length 1.0", "length 0.45");
  asf = Replace(asf, "axis 0 0 90 XYZ", "axis 0 0 1.5707963267948966 XYZ");  // ASF angles in radians too
  const std::string amc = Replace(Replace(kAmc, ":DEGREES", ""), "upper 90 0 0", "upper 1.5707963267948966 0 0");
  const MotionClip c = ParseAsfAmc(asf, "t.asf", Replace(amc, "lower 90", "lower 1.5707963267948966"), "t.amc");
  EXPECT_NEAR(c.metres_per_unit, 0.0254 / 0.45, 1e-15);
  const auto g = GlobalTransforms(c, 1);
  EXPECT_LT((g[2] * c.joints[2].end_site - Eigen::Vector3d(-2, 0, 3)).norm(), 1e-12);
}

std::string ErrorOf(const std::string& asf, const std::string& amc) {
  try {
    ParseAsfAmc(asf, "bad.asf", amc, "bad.amc");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(AsfAmcErrors, WrongValueCountForABone) {
  EXPECT_EQ(ErrorOf(kAsf, Replace(kAmc, "upper 90 0 0", "upper 90 0")), "bad.amc:9: frame 2.upper: expected 3 values (dof of the ASF), found 2");
}

TEST(AsfAmcErrors, UnknownBoneInTheMotion) {
  EXPECT_EQ(ErrorOf(kAsf, Replace(kAmc, "lower 90", "lowr 90")), "bad.amc:10: frame 2.lowr: bone not in the skeleton bad.asf");
}

TEST(AsfAmcErrors, FrameNumbersMustBeConsecutive) {
  EXPECT_EQ(ErrorOf(kAsf, Replace(kAmc, "\n2\n", "\n3\n")), "bad.amc:7: frame number: expected 2, found 3");
}

TEST(AsfAmcErrors, TruncatedFrame) {
  const std::string amc = std::string(kAmc).substr(0, std::string(kAmc).find("lower 90"));
  EXPECT_EQ(ErrorOf(kAsf, amc), "bad.amc:7: frame 2.lower: missing from the frame (truncated?)");
}

TEST(AsfAmcErrors, NotFiniteValue) {
  EXPECT_EQ(ErrorOf(kAsf, Replace(kAmc, "upper 90 0 0", "upper 90 NaN 0")), "bad.amc:9: frame 2.upper: 'NaN' is not a finite number");
}

TEST(AsfAmcErrors, BadSkeletons) {
  EXPECT_EQ(ErrorOf(Replace(kAsf, "dof rx ry rz", "dof rx rw rz"), kAmc), "bad.asf:20: bonedata.upper.dof: unknown or unsupported dof 'rw'");
  EXPECT_EQ(ErrorOf(Replace(kAsf, "upper lower", "upper lowest"), kAmc), "bad.asf:36: hierarchy: unknown bone 'lowest'");
  EXPECT_EQ(ErrorOf(Replace(kAsf, "length 3", "length -3"), kAmc), "bad.asf:29: bonedata.lower.length: negative");
  const std::string no_hierarchy = std::string(kAsf).substr(0, std::string(kAsf).find(":hierarchy"));
  EXPECT_EQ(ErrorOf(no_hierarchy, kAmc), "bad.asf: hierarchy: missing section");
  const std::string truncated = std::string(kAsf).substr(0, std::string(kAsf).find("     dof rx\n"));
  EXPECT_EQ(ErrorOf(truncated, kAmc), "bad.asf:30: bonedata: unexpected end of file inside a bone (truncated?)");
}

TEST(AsfAmc, FindsTheCmuSkeletonBesideTheMotion) {
  testing::TempDir dir;
  WriteFileAtomic(dir / "07.asf", kAsf);
  WriteFileAtomic(dir / "07_12.amc", kAmc);
  EXPECT_EQ(FindAsfForAmc(dir / "07_12.amc"), dir / "07.asf");
  EXPECT_EQ(ReadAsfAmc(dir / "07.asf", dir / "07_12.amc").num_frames(), 2);
}

}  // namespace
}  // namespace mmt::motion
