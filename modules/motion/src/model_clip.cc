#include "mmt/motion/model_clip.h"

#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::motion {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Rotation taking our Z-up world into the file's axes: Y-up maps world +Z to +Y and the subject's
// forward (-Y) to +Z, as BVH characters face.
Eigen::Matrix3d FileFromWorld(const ModelClipOptions& o) {
  if (!o.y_up) return Eigen::Matrix3d::Identity();
  return AxisRotation(0, -90.0 * kDeg);
}

}  // namespace

const char* ModelJointName(int part) { return body::PartName(part); }

MotionClip ModelMotionToClip(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s,
                             const ModelClipOptions& options) {
  using namespace body;
  if (!(options.units_per_metre > 0) || !std::isfinite(options.units_per_metre)) {
    throw Error("the BVH's length unit (units per metre) must be a positive number, not " + FormatDouble(options.units_per_metre));
  }
  if (!(frame_time_s > 0) || !std::isfinite(frame_time_s))
    throw Error("the BVH's frame time must be a positive number of seconds, not " + FormatDouble(frame_time_s));
  const Eigen::Matrix3d s = FileFromWorld(options);
  const double u = options.units_per_metre;

  MotionClip clip;
  clip.format = "mmt";
  clip.frame_time_s = frame_time_s;
  clip.metres_per_unit = 1.0 / u;

  SkeletonJoint root;
  root.name = ModelJointName(kTorso);
  root.offset = u * (s * model.root_in_rest);
  root.channels = {Channel::kXposition, Channel::kYposition, Channel::kZposition, Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
  std::array<int, kNumParts> joint_of_part{};
  joint_of_part[kTorso] = clip.AddJoint(root);
  const int wrist_l = model.FindSite("wrist_l"), wrist_r = model.FindSite("wrist_r");
  const int ankle_l = model.FindSite("ankle_l"), ankle_r = model.FindSite("ankle_r");
  for (int p = 1; p < kNumParts; ++p) {
    const int j = PartJoint(p);
    const int parent = PartParent(p);
    const int parent_joint = PartJoint(parent);
    const Eigen::Vector3d parent_point = parent_joint < 0 ? model.root_in_rest : model.joint_in_rest[parent_joint];
    SkeletonJoint sj;
    sj.name = ModelJointName(p);
    sj.parent = joint_of_part[parent];
    sj.offset = u * (s * (model.joint_in_rest[j] - parent_point));
    sj.channels = {Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    int end_site = -1;
    if (p == kLowerArmL) end_site = wrist_l;
    if (p == kLowerArmR) end_site = wrist_r;
    if (p == kLowerLegL) end_site = ankle_l;
    if (p == kLowerLegR) end_site = ankle_r;
    if (end_site >= 0) {
      sj.has_end_site = true;
      sj.end_site = u * (s * (model.sites[end_site].point_in_rest - model.joint_in_rest[j]));
    }
    joint_of_part[p] = clip.AddJoint(sj);
  }
  // The head, rigid with the torso: a neck joint that never turns, its End Site at the top of the
  // head, so that the armature reads as a person (and measures the subject's height) in Blender.
  const int neck = model.FindSite("neck"), head_top = model.FindSite("head_top");
  if (neck >= 0 && head_top >= 0) {
    SkeletonJoint sj;
    sj.name = kNeckJointName;
    sj.parent = joint_of_part[kTorso];
    sj.offset = u * (s * (model.sites[neck].point_in_rest - model.root_in_rest));
    sj.channels = {Channel::kZrotation, Channel::kXrotation, Channel::kYrotation};
    sj.has_end_site = true;
    sj.end_site = u * (s * (model.sites[head_top].point_in_rest - model.sites[neck].point_in_rest));
    clip.AddJoint(sj);
  }

  clip.frames.reserve(poses.size());
  for (const Pose& pose : poses) {
    std::vector<double> f(clip.num_channels, 0.0);
    const Eigen::Vector3d root_pos = u * (s * pose.head<3>());
    for (int k = 0; k < 3; ++k) f[k] = root_pos[k];
    const Eigen::Matrix3d r0 = AngleAxisToRotation<double>(pose.segment<3>(3));
    SetJointLocalRotation(clip, joint_of_part[kTorso], s * r0 * s.transpose(), f.data());
    for (int j = 0; j < kNumJoints; ++j) {
      const JointInfo& info = JointTable(j);
      const Eigen::Matrix3d r = JointRotation<double>(model, j, pose.data() + info.pose_offset);
      SetJointLocalRotation(clip, joint_of_part[info.child_part], s * r * s.transpose(), f.data());
    }
    clip.frames.push_back(std::move(f));
  }
  return clip;
}

}  // namespace mmt::motion
