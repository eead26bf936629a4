#pragma once
// Our 22-DOF model as a BVH skeleton, so tracked and synthetic motions open in Blender,
// MotionBuilder and every other tool that reads BVH.
//
// Joints: torso (root, 6 channels), upper_arm_l, lower_arm_l, upper_arm_r, lower_arm_r,
// upper_leg_l, lower_leg_l, upper_leg_r, lower_leg_r, each at the joint that moves its part
// (root at the torso base), with End Sites at the wrists and ankles. Rotations are ZXY Euler
// channels; elbows and knees carry three channels too, because a hinge axis of a measured model
// need not lie along a coordinate axis. By default the file is Y-up in centimetres, BVH's common
// convention (docs/formats.md).

#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/motion/clip.h"

namespace mmt::motion {

struct ModelClipOptions {
  double units_per_metre = 100.0;  // 100: centimetres
  bool y_up = true;                // false: keep our Z-up world axes
};

// BVH joint name of each part.
const char* ModelJointName(int part);

MotionClip ModelMotionToClip(const body::BodyModel& model, const std::vector<body::Pose>& poses,
                             double frame_time_s, const ModelClipOptions& options = {});

}  // namespace mmt::motion
