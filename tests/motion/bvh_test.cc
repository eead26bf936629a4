#include "mmt/motion/bvh.h"

#include <gtest/gtest.h>

#include "../support/replace.h"
#include "mmt/core/error.h"

namespace mmt::motion {
namespace {

// Two roots, a 6-channel child joint, three different rotation orders, End Sites.
constexpr const char* kBvh = R"(HIERARCHY
ROOT Hips
{
	OFFSET 0 0 0
	CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
	JOINT Chest
	{
		OFFSET 0 10 0
		CHANNELS 3 Yrotation Xrotation Zrotation
		End Site
		{
			OFFSET 0 5 0
		}
	}
	JOINT Leg
	{
		OFFSET 3 0 0
		CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation
		End Site
		{
			OFFSET 0 -8 0
		}
	}
}
ROOT Prop
{
	OFFSET 5 0 0
	CHANNELS 1 Yrotation
	End Site
	{
		OFFSET 1 0 0
	}
}
MOTION
Frames: 2
Frame Time: .04
0 0 0 0 0 0 0 0 0 3 0 0 0 0 0 0
1 2 3 90 0 0 0 0 0 3 0 0 0 0 90 90
)";

using testing::Replace;

TEST(Bvh, ParsesAnyHierarchyAndChannelOrder) {
  const MotionClip c = ParseBvh(kBvh, "t.bvh");
  ASSERT_EQ(c.joints.size(), 4u);
  EXPECT_EQ(c.num_channels, 16);
  EXPECT_EQ(c.num_frames(), 2);
  EXPECT_DOUBLE_EQ(c.frame_time_s, 0.04);
  EXPECT_DOUBLE_EQ(c.fps(), 25.0);
  EXPECT_EQ(c.joints[3].name, "Prop");
  EXPECT_EQ(c.joints[3].parent, -1);
  EXPECT_EQ(c.joints[2].parent, 0);
  EXPECT_EQ(c.joints[2].first_channel, 9);
  EXPECT_EQ(c.joints[1].channels[0], Channel::kYrotation);
  EXPECT_TRUE(c.joints[1].has_end_site);
  EXPECT_EQ(c.joints[1].end_site, Eigen::Vector3d(0, 5, 0));
}

// Positions worked out by hand for frame 1 (see the comments).
TEST(Bvh, ForwardKinematicsFollowsTheBvhConventions) {
  const MotionClip c = ParseBvh(kBvh, "t.bvh");
  const auto g = GlobalTransforms(c, 1);
  // Hips: position channels (1,2,3), ZXY with Z = 90: Rz(90).
  EXPECT_LT((g[0].translation - Eigen::Vector3d(1, 2, 3)).norm(), 1e-12);
  // Chest: (1,2,3) + Rz90 (0,10,0) = (-9,2,3); its End Site at + Rz90 (0,5,0).
  EXPECT_LT((g[1].translation - Eigen::Vector3d(-9, 2, 3)).norm(), 1e-12);
  EXPECT_LT((g[1] * c.joints[1].end_site - Eigen::Vector3d(-14, 2, 3)).norm(), 1e-12);
  // Leg: its position channels (3,0,0) replace its offset; Z rotation 90 on top of the Hips' 90.
  EXPECT_LT((g[2].translation - Eigen::Vector3d(1, 5, 3)).norm(), 1e-12);
  EXPECT_LT((g[2] * c.joints[2].end_site - Eigen::Vector3d(1, 13, 3)).norm(), 1e-12);
  // Prop, the second root: Ry(90) takes +X to -Z.
  EXPECT_LT((g[3] * c.joints[3].end_site - Eigen::Vector3d(5, 0, -1)).norm(), 1e-12);
  // The rest pose uses offsets only.
  const auto rest = JointPositions(c, -1);
  EXPECT_LT((rest[2] - Eigen::Vector3d(3, 0, 0)).norm(), 1e-12);
}

TEST(Bvh, WriteThenReadIsBitExact) {
  MotionClip c = ParseBvh(kBvh, "t.bvh");
  c.frames[1][3] = 0.1 + 0.2;  // values with long decimal expansions
  c.frames[1][0] = -1.0 / 3.0;
  c.frame_time_s = 1.0 / 120.0;
  const MotionClip d = ParseBvh(FormatBvh(c), "again.bvh");
  ASSERT_EQ(d.joints.size(), c.joints.size());
  for (size_t j = 0; j < c.joints.size(); ++j) {
    EXPECT_EQ(d.joints[j].name, c.joints[j].name);
    EXPECT_EQ(d.joints[j].parent, c.joints[j].parent);
    EXPECT_EQ(d.joints[j].offset, c.joints[j].offset);
    EXPECT_EQ(d.joints[j].channels, c.joints[j].channels);
    EXPECT_EQ(d.joints[j].end_site, c.joints[j].end_site);
  }
  EXPECT_EQ(d.frames, c.frames);
  EXPECT_EQ(d.frame_time_s, c.frame_time_s);
}

TEST(Bvh, NamesMayContainSpacesAndKeywordsAnyCase) {
  const std::string text = Replace(Replace(kBvh, "JOINT Chest", "joint Upper Chest"), "HIERARCHY", "hierarchy");
  const MotionClip c = ParseBvh(text, "t.bvh");
  EXPECT_EQ(c.joints[1].name, "Upper Chest");
}

// Bad input: one error naming the file, the line and the field.
std::string ErrorOf(const std::string& text) {
  try {
    ParseBvh(text, "bad.bvh");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(BvhErrors, TruncatedHierarchy) {
  const std::string text = std::string(kBvh).substr(0, std::string(kBvh).find("JOINT Leg"));
  EXPECT_EQ(ErrorOf(text), "bad.bvh:14: Hips: unexpected end of file inside joint (truncated?)");
}

TEST(BvhErrors, TruncatedMotion) {
  const std::string full = kBvh;
  const std::string text = full.substr(0, full.rfind("1 2 3 90"));
  EXPECT_EQ(ErrorOf(text), "bad.bvh:37: Frames: header says 2 frames, file has 1 (truncated?)");
}

TEST(BvhErrors, WrongValueCountInAFrame) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "1 2 3 90 0 0 0 0 0 3 0 0 0 0 90 90", "1 2 3 90 0 0 0 0 0 3 0 0 0 0 90")),
            "bad.bvh:38: frame 1: expected 16 values (one per channel), found 15");
}

TEST(BvhErrors, MoreFramesThanTheHeaderSays) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "Frames: 2", "Frames: 1")), "bad.bvh:38: Frames: more frame lines than the 1 the header gives");
}

TEST(BvhErrors, NotANumberInAFrame) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "1 2 3 90", "1 2 3 nan")), "bad.bvh:38: frame 1, channel Hips.Zrotation: 'nan' is not a finite number");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "1 2 3 90", "1 2 x 90")), "bad.bvh:38: frame 1, channel Hips.Zposition: expected a number, found 'x'");
}

TEST(BvhErrors, UnknownChannelName) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "Zrotation Xrotation Yrotation", "Zrot Xrotation Yrotation")),
            "bad.bvh:5: Hips.CHANNELS: unknown channel name 'Zrot' (channel 4 of 6)");
}

TEST(BvhErrors, ChannelCountDisagreesWithTheNames) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "CHANNELS 3 Yrotation Xrotation Zrotation", "CHANNELS 4 Yrotation Xrotation Zrotation")),
            "bad.bvh:10: Chest.CHANNELS: unknown channel name 'End' (channel 4 of 4)");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "CHANNELS 1 Yrotation", "CHANNELS 9 Yrotation")), "bad.bvh:28: Prop.CHANNELS: count must be 0..6, found '9'");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "CHANNELS 1 Yrotation", "CHANNELS 2 Yrotation Yrotation")),
            "bad.bvh:28: Prop.CHANNELS: channel Yrotation repeated");
}

TEST(BvhErrors, StructuralMistakes) {
  EXPECT_EQ(ErrorOf(Replace(kBvh, "\t\tOFFSET 0 10 0\n", "")), "bad.bvh:13: Chest.OFFSET: missing");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "OFFSET 3 0 0", "OFFSET 3 0")), "bad.bvh:18: Leg.OFFSET: expected a number, found 'CHANNELS'");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "OFFSET 3 0 0", "OFFSET 3 inf 0")), "bad.bvh:17: Leg.OFFSET: 'inf' is not a finite number");
  EXPECT_EQ(ErrorOf("not a bvh"), "bad.bvh:1: expected HIERARCHY, found 'not'");
  EXPECT_EQ(ErrorOf(""), "bad.bvh:1: empty file, expected HIERARCHY");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "JOINT Leg", "JOINT Chest")), "bad.bvh:15: Chest: joint name used twice");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "Frame Time: .04", "Frame Time: 0")), "bad.bvh:36: Frame Time: must be positive");
  EXPECT_EQ(ErrorOf(Replace(kBvh, "Frames: 2", "Frames: two")), "bad.bvh:35: Frames: expected a frame count, found 'two'");
  const std::string no_motion = std::string(kBvh).substr(0, std::string(kBvh).find("MOTION"));
  EXPECT_EQ(ErrorOf(no_motion), "bad.bvh:33: MOTION: unexpected end of file: no MOTION section (truncated?)");
}

TEST(BvhErrors, ReadBvhNamesAMissingFile) {
  try {
    ReadBvh("/nonexistent/dir/walk.bvh");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/walk.bvh: cannot open file");
  }
}

}  // namespace
}  // namespace mmt::motion
