#pragma once
// A motion clip as BVH and ASF/AMC files describe one: a skeleton of joints with offsets and
// channels, and per frame one value per channel (positions in file units, rotations in degrees).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "mmt/core/rigid.h"

namespace mmt::motion {

enum class Channel : uint8_t { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

const char* ChannelName(Channel c);  // "Xposition", ..., "Zrotation"
// Case-insensitive; false for an unknown name.
bool ParseChannelName(std::string_view name, Channel* c);
inline bool IsRotation(Channel c) { return c >= Channel::kXrotation; }
inline int ChannelAxis(Channel c) { return static_cast<int>(c) % 3; }

// The deepest joint nesting a motion file may have (a root is at depth 1). Human skeletons are a few
// dozen joints deep at most (CMU's are 9): the readers refuse deeper files in one line, so nothing
// that walks a skeleton can run out of stack.
constexpr int kMaxJointDepth = 256;

struct SkeletonJoint {
  std::string name;
  int parent = -1;  // index into MotionClip::joints; -1 for a root
  // Position of the joint relative to its parent in the parent's frame, in the rest pose.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<Channel> channels;
  int first_channel = 0;  // index of channels[0] within a frame
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();  // End Site offset, when present
};

struct MotionClip {
  std::vector<SkeletonJoint> joints;  // parents before children
  int num_channels = 0;
  double frame_time_s = 0.0;
  std::vector<std::vector<double>> frames;  // frames[f].size() == num_channels
  double metres_per_unit = 0.0;  // 0 when the file does not say (BVH)
  std::string format;  // "BVH", "ASF/AMC", "mmt" (our model's skeleton)
  std::string source;  // the file it was read from (LoadMotion), for errors; may be empty

  int num_frames() const { return static_cast<int>(frames.size()); }
  double fps() const { return frame_time_s > 0 ? 1.0 / frame_time_s : 0.0; }
  double duration_s() const { return num_frames() * frame_time_s; }
  int FindJoint(std::string_view name) const;  // -1 when absent
  std::vector<int> Children(int joint) const;
  // Appends a joint, assigning its first_channel; returns its index.
  int AddJoint(SkeletonJoint joint);
  // Throws mmt::Error when parents, channel indices or frame sizes are inconsistent.
  void Check() const;
};

// Local transform of `joint` for one frame's channel values:
//   T(offset, with each position channel replacing its component) * R_c0 * R_c1 * ...
// over the rotation channels in file order (the first listed is the outermost). Position channels
// replace rather than add to the offset, as Blender and MotionBuilder read them.
Rigid3d LocalTransform(const MotionClip& clip, int joint, const double* frame_values);

// Rotation of a joint from its rotation channels only.
Eigen::Matrix3d JointLocalRotation(const MotionClip& clip, int joint, const double* frame_values);

// Writes a local rotation into a joint's rotation channels (Euler decomposition in the joint's
// channel order, which must be three distinct axes).
void SetJointLocalRotation(const MotionClip& clip, int joint, const Eigen::Matrix3d& rotation, double* frame_values);

// world_from_joint for every joint of a frame; frame -1 is the rest pose (offsets, no rotation).
std::vector<Rigid3d> GlobalTransforms(const MotionClip& clip, int frame);

// Joint positions (file units) of a frame; frame -1 is the rest pose.
std::vector<Eigen::Vector3d> JointPositions(const MotionClip& clip, int frame);

}  // namespace mmt::motion
