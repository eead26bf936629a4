#include "mmt/motion/clip.h"

#include <array>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"

namespace mmt::motion {
namespace {

constexpr std::array<const char*, 6> kChannelNames = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
constexpr double kDeg = M_PI / 180.0;

}  // namespace

const char* ChannelName(Channel c) { return kChannelNames[static_cast<int>(c)]; }

bool ParseChannelName(std::string_view name, Channel* c) {
  for (int i = 0; i < 6; ++i) {
    if (EqualsIgnoreCase(name, kChannelNames[i])) {
      *c = static_cast<Channel>(i);
      return true;
    }
  }
  return false;
}

int MotionClip::FindJoint(std::string_view name) const {
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::vector<int> MotionClip::Children(int joint) const {
  std::vector<int> out;
  for (size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].parent == joint) out.push_back(static_cast<int>(i));
  }
  return out;
}

int MotionClip::AddJoint(SkeletonJoint joint) {
  joint.first_channel = num_channels;
  num_channels += static_cast<int>(joint.channels.size());
  joints.push_back(std::move(joint));
  return static_cast<int>(joints.size()) - 1;
}

void MotionClip::Check() const {
  int expected_first = 0;
  for (size_t i = 0; i < joints.size(); ++i) {
    const SkeletonJoint& j = joints[i];
    if (j.parent >= static_cast<int>(i)) throw Error("motion clip: joint " + j.name + ": parent after child");
    if (j.first_channel != expected_first) throw Error("motion clip: joint " + j.name + ": channel index");
    expected_first += static_cast<int>(j.channels.size());
  }
  if (expected_first != num_channels) throw Error("motion clip: channel count does not add up");
  for (size_t f = 0; f < frames.size(); ++f) {
    if (static_cast<int>(frames[f].size()) != num_channels) {
      throw Error("motion clip: frame " + std::to_string(f) + " has " + std::to_string(frames[f].size()) + " values, expected " +
                  std::to_string(num_channels));
    }
  }
}

Eigen::Matrix3d JointLocalRotation(const MotionClip& clip, int joint, const double* values) {
  const SkeletonJoint& j = clip.joints[joint];
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  if (!values) return r;
  for (size_t c = 0; c < j.channels.size(); ++c) {
    if (IsRotation(j.channels[c])) {
      r = r * AxisRotation(ChannelAxis(j.channels[c]), values[j.first_channel + c] * kDeg);
    }
  }
  return r;
}

Rigid3d LocalTransform(const MotionClip& clip, int joint, const double* values) {
  const SkeletonJoint& j = clip.joints[joint];
  Eigen::Vector3d t = j.offset;
  if (values) {
    for (size_t c = 0; c < j.channels.size(); ++c) {
      if (!IsRotation(j.channels[c])) t[ChannelAxis(j.channels[c])] = values[j.first_channel + c];
    }
  }
  return Rigid3d(JointLocalRotation(clip, joint, values), t);
}

void SetJointLocalRotation(const MotionClip& clip, int joint, const Eigen::Matrix3d& rotation, double* values) {
  const SkeletonJoint& j = clip.joints[joint];
  std::string order;
  std::array<int, 3> slot{};
  for (size_t c = 0; c < j.channels.size(); ++c) {
    if (IsRotation(j.channels[c])) {
      if (order.size() == 3) throw Error("joint " + j.name + ": more than three rotation channels");
      slot[order.size()] = j.first_channel + static_cast<int>(c);
      order.push_back("XYZ"[ChannelAxis(j.channels[c])]);
    }
  }
  if (!IsTaitBryanOrder(order)) {
    throw Error("joint " + j.name + ": rotation channels '" + order + "' cannot hold an arbitrary rotation");
  }
  const Eigen::Vector3d e = EulerFromRotation(order, rotation);
  for (int k = 0; k < 3; ++k) values[slot[k]] = e[k] / kDeg;
}

std::vector<Rigid3d> GlobalTransforms(const MotionClip& clip, int frame) {
  const double* values = frame >= 0 ? clip.frames.at(frame).data() : nullptr;
  std::vector<Rigid3d> g(clip.joints.size());
  for (size_t i = 0; i < clip.joints.size(); ++i) {
    const Rigid3d local = LocalTransform(clip, static_cast<int>(i), values);
    const int p = clip.joints[i].parent;
    g[i] = p < 0 ? local : g[p] * local;
  }
  return g;
}

std::vector<Eigen::Vector3d> JointPositions(const MotionClip& clip, int frame) {
  const auto g = GlobalTransforms(clip, frame);
  std::vector<Eigen::Vector3d> p(g.size());
  for (size_t i = 0; i < g.size(); ++i) p[i] = g[i].translation;
  return p;
}

}  // namespace mmt::motion
