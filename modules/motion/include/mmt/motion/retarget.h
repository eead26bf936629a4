#pragma once
// Retargeting any humanoid BVH or ASF/AMC skeleton onto our 22-DOF model (docs/formats.md,
// "Joint mapping"):
//  - the source's up axis is detected from its rest skeleton (feet to shoulders) or given;
//  - the source is scaled by the ratio of leg lengths (hip-knee-ankle) of the two skeletons;
//  - the torso's orientation is the frame of the hip and shoulder joints (up: hips to shoulders,
//    lateral: right to left), so spine bending is averaged into the rigid torso;
//  - each limb part takes the world rotation of the source joint mapped to it, after aligning the
//    rest pose of the two bones (so T-pose and A-pose sources both work): the bone directions, and
//    about the bone the source's own elbow/knee hinge axis onto ours. A skeleton's rest pose says
//    nothing about how its limbs are twisted, so the source hinge axis is measured from the motion:
//    the principal axis of the relative rotations across the joint over all frames (sign: flexion
//    positive on average); with less than 5 degrees of motion the bones are aligned by the minimal
//    rotation alone;
//  - elbows and knees keep the component of their relative rotation about the hinge axis; the rest
//    (swing) is the projection residual, reported per hinge joint.

#include <array>
#include <map>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/motion/clip.h"

namespace mmt::motion {

// Landmarks of a source skeleton the retargeting needs, by key:
//   upper_arm_l, lower_arm_l, hand_l, upper_leg_l, lower_leg_l, foot_l (and _r):
//   the joint at the shoulder, elbow, wrist, hip, knee and ankle.
// hand_* and foot_* may be absent: the first child (or End Site) of the lower part is used.
const std::vector<std::string>& RetargetKeys();
// Joint names tried for a key, matched case-insensitively ignoring punctuation and a "mixamorig"
// prefix: CMU BVH (LeftArm), CMU ASF (lhumerus), Mixamo, common variants, and our own BVH names.
const std::vector<std::string>& RetargetAliases(const std::string& key);

struct RetargetOptions {
  std::string up_axis = "auto";  // auto, x, y, z, -x, -y, -z
  std::map<std::string, std::string> joint_map;  // key -> source joint name, overriding aliases
};

struct RetargetReport {
  std::string up_axis;  // the one used
  double scale = 1.0;  // model metres per source unit
  std::map<std::string, std::string> mapping;  // key -> source joint (or "<joint>/End Site")
  // Per hinge (elbow_l, elbow_r, knee_l, knee_r): mean and max projection residual, degrees.
  std::array<double, 4> hinge_residual_deg_mean{};
  std::array<double, 4> hinge_residual_deg_max{};
  // Per hinge: whether its axis was measured from the motion (else: minimal rest alignment).
  std::array<bool, 4> hinge_axis_measured{};
  int frames = 0;
  int frames_outside_limits = 0;  // frames with at least one DOF beyond the model's limits
  std::array<int, body::kNumDof> dof_frames_outside_limits{};  // per DOF
};

// Throws mmt::Error naming the keys that could not be mapped and the skeleton's joints.
std::vector<body::Pose> RetargetToModel(const MotionClip& clip, const body::BodyModel& model, const RetargetOptions& options = {},
                                        RetargetReport* report = nullptr);

// Names of the hinge joints in RetargetReport order.
const std::array<const char*, 4>& HingeNames();

}  // namespace mmt::motion
