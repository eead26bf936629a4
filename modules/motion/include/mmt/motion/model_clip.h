#pragma once
// Our 22-DOF model as a BVH skeleton, so tracked and synthetic motions open in Blender,
// MotionBuilder and every other tool that reads BVH.
//
// Joints: torso (root, 6 channels), upper_arm_l, lower_arm_l, upper_arm_r, lower_arm_r,
// upper_leg_l, lower_leg_l, upper_leg_r, lower_leg_r, each at the joint that moves its part
// (root at the torso base), with End Sites at the wrists and ankles; and a neck that never turns
// (the head is rigid with the torso), its End Site at the top of the head. Rotations are ZXY Euler
// channels; elbows and knees carry three channels too, because a hinge axis of a measured model
// need not lie along a coordinate axis. By default the file is Y-up in metres, which Blender's BVH
// import reads at true size with its default settings (scale 1, Y up; docs/formats.md).

#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/motion/clip.h"

namespace mmt::motion {

struct ModelClipOptions {
  double units_per_metre = 1.0;  // 1: metres (Blender's default import); 100: centimetres
  bool y_up = true;  // false: keep our Z-up world axes (lies on its back in Blender's default import)
};

// BVH joint name of each part.
const char* ModelJointName(int part);
// The joint of the head's End Site (not a part: the head is rigid with the torso).
inline constexpr const char* kNeckJointName = "neck";

MotionClip ModelMotionToClip(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s,
                             const ModelClipOptions& options = {});

}  // namespace mmt::motion
