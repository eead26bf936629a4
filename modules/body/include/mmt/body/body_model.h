#pragma once
// The paper's articulated body: 9 rigid parts, 8 joints, 22 degrees of freedom.
//
//   part 0 torso (head rigid with it)        torso base: 6 DOF (root position + rotation vector)
//   part 1/3 upper arm l/r  <- shoulder l/r  3 DOF each
//   part 2/4 lower arm l/r  <- elbow l/r     1 DOF each (hand rigid with the lower arm)
//   part 5/7 upper leg l/r  <- hip l/r       3 DOF each
//   part 6/8 lower leg l/r  <- knee l/r      1 DOF each (foot rigid with the lower leg)
//
// World frame: metres, right-handed, Z up. In the rest pose the subject faces -Y, its left is +X.
// All geometry of a model (joints, surface, sites) is given in the rest pose, "the rest frame";
// world_from_part[p] maps a point of part p from the rest frame to the world for a given pose.
//
// Pose vector (22): [0..2] root (torso base) position in the world, [3..5] rotation vector of the
// torso relative to its rest orientation, then per joint in Joint order its DOF: a rotation vector
// in the joint's frame for shoulders and hips, an angle about the hinge axis for elbows and knees.
// No Euler angles: they exist only at BVH/ASF input and output.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "mmt/core/rigid.h"
#include "mmt/core/rotation.h"

namespace mmt::body {

inline constexpr int kNumParts = 9;
inline constexpr int kNumJoints = 8;
inline constexpr int kNumDof = 22;

enum Part : int {
  kTorso = 0,
  kUpperArmL,
  kLowerArmL,
  kUpperArmR,
  kLowerArmR,
  kUpperLegL,
  kLowerLegL,
  kUpperLegR,
  kLowerLegR,
};

// Joint j moves part j + 1 relative to its parent part.
enum Joint : int { kShoulderL = 0, kElbowL, kShoulderR, kElbowR, kHipL, kKneeL, kHipR, kKneeR };

struct JointInfo {
  const char* name;
  int parent_part;
  int child_part;
  int dof;  // 3 (ball) or 1 (hinge)
  int pose_offset;  // index of its first DOF in the pose vector
};

// Static description of the kinematic tree.
const JointInfo& JointTable(int joint);
const char* PartName(int part);  // "torso", "upper_arm_l", ...
const char* DofName(int dof);  // "root_x", "torso_rx", "shoulder_l_x", "elbow_l", ...
int PartParent(int part);  // -1 for the torso
int PartJoint(int part);  // joint that moves the part, -1 for the torso
int PartFromName(const std::string& name);  // -1 when unknown
int JointFromName(const std::string& name);  // -1 when unknown

using Pose = Eigen::Matrix<double, kNumDof, 1>;

struct DofLimit {
  double lower = -1e300;  // radians for angles, metres for the root position
  double upper = 1e300;
};

// A named point rigidly attached to a part, e.g. "head_top", "wrist_l", "toe_r": used to draw
// skeletons, measure foot contact and anchor retargeting.
struct Site {
  std::string name;
  int part = kTorso;
  Eigen::Vector3d point_in_rest = Eigen::Vector3d::Zero();
};

// One subject's kinematic model: geometry in the rest pose (every joint angle zero).
struct BodyModel {
  std::string name = "default";
  // Torso base (centre of the pelvis) in the rest pose: the BVH root.
  Eigen::Vector3d root_in_rest = Eigen::Vector3d::Zero();
  // Joint centres in the rest pose.
  std::array<Eigen::Vector3d, kNumJoints> joint_in_rest;
  // Joint frames, columns (x, y, z) in rest coordinates: z along the bone towards the child's distal
  // end, x the flexion axis (for elbows and knees the hinge axis, positive angle = flexion),
  // y = z cross x. A ball joint's rotation vector is expressed in this frame.
  std::array<Eigen::Matrix3d, kNumJoints> rest_from_joint;
  // Joint limits per DOF (docs/formats.md lists the defaults).
  std::array<DofLimit, kNumDof> limits;
  std::vector<Site> sites;

  const Eigen::Vector3d HingeAxis(int joint) const { return rest_from_joint[joint].col(0); }
  // Index into `sites`, or -1.
  int FindSite(const std::string& site_name) const;
  // Throws mmt::Error naming the first field that is not finite or not consistent.
  void Check() const;
};

// Proportions of a generated subject (fractions of the height follow Winter's anthropometric
// tables; Biomechanics and Motor Control of Human Movement, 4th ed., fig. 4.1).
struct BodyDimensions {
  double height_m = 1.75;  // standing height
  double shoulder_half_width = 0.105;  // glenohumeral centre from the midline, fraction of height
  double hip_half_width = 0.052;  // hip joint centre from the midline, fraction of height
  double arm_length_scale = 1.0;  // multiplies upper and lower arm lengths
  double leg_length_scale = 1.0;  // multiplies thigh and shank lengths
  double arm_abduction_deg = 30.0;  // rest pose: arms away from the body in the frontal plane
  double leg_abduction_deg = 3.0;  // rest pose: legs slightly apart
};

BodyModel MakeBodyModel(const BodyDimensions& dims, const std::string& name = "default");
// The default subject: 1.75 m, Winter proportions.
BodyModel DefaultBodyModel();

// Root at its rest position, every angle zero.
Pose RestPose(const BodyModel& model);

// Local rotation of joint j (child relative to parent, in rest axes, about the joint centre) from
// its DOF values: Exp(A w) for a ball joint with frame A (= A Exp(w) A^T), Exp(theta h) for a hinge.
template <typename T>
Eigen::Matrix<T, 3, 3> JointRotation(const BodyModel& model, int joint, const T* dofs) {
  if (JointTable(joint).dof == 3) {
    const Eigen::Matrix<T, 3, 1> w(dofs[0], dofs[1], dofs[2]);
    const Eigen::Matrix<T, 3, 1> w_rest = model.rest_from_joint[joint].cast<T>() * w;
    return AngleAxisToRotation<T>(w_rest);
  }
  return AxisAngleToRotation<T>(model.HingeAxis(joint), dofs[0]);
}

// Forward kinematics: world_from_part for every part. Templated on the scalar so that Ceres Jets
// can differentiate through it.
//   world_from_torso(x) = R0 (x - root_rest) + root_world
//   world_from_child    = world_from_parent * T(joint_rest) * R_joint * T(-joint_rest)
template <typename T>
void WorldFromParts(const BodyModel& model, const T* pose, std::array<Rigid3<T>, kNumParts>* out) {
  using Vec3 = Eigen::Matrix<T, 3, 1>;
  auto& parts = *out;
  const Vec3 root_world(pose[0], pose[1], pose[2]);
  const Vec3 w0(pose[3], pose[4], pose[5]);
  parts[kTorso].rotation = AngleAxisToRotation<T>(w0);
  parts[kTorso].translation = root_world - parts[kTorso].rotation * model.root_in_rest.cast<T>();
  for (int j = 0; j < kNumJoints; ++j) {
    const JointInfo& info = JointTable(j);
    const Vec3 c = model.joint_in_rest[j].cast<T>();
    const Eigen::Matrix<T, 3, 3> r = JointRotation<T>(model, j, pose + info.pose_offset);
    const Rigid3<T> local(r, c - r * c);
    parts[info.child_part] = parts[info.parent_part] * local;
  }
}

std::array<Rigid3d, kNumParts> WorldFromParts(const BodyModel& model, const Pose& pose);

// Joint centres in the world for a pose.
std::array<Eigen::Vector3d, kNumJoints> JointPositions(const BodyModel& model, const Pose& pose);

// Positions of every site of the model in the world, in the order of model.sites.
std::vector<Eigen::Vector3d> SitePositions(const BodyModel& model, const Pose& pose);

// Largest distance between corresponding joints and sites of two poses of one model (metres).
double MaxJointSiteDistance(const BodyModel& model, const Pose& a, const Pose& b);

// Result of fitting DOFs to given part rotations (inverse kinematics from orientations).
struct PoseFromRotationsReport {
  // Per hinge joint (elbow l, elbow r, knee l, knee r): angle of the part of the requested local
  // rotation that is not about the hinge axis (radians), i.e. the residual of the projection.
  std::array<double, 4> hinge_residual_rad{};
};

// Inverse of WorldFromParts for rotations: given the world rotation of every part (relative to the
// rest pose) and the root position, returns the pose. Ball joints recover their rotation exactly
// (|w| <= pi); hinge joints keep the twist about their axis (swing-twist decomposition) and report
// the swing they cannot represent.
Pose PoseFromPartRotations(const BodyModel& model, const Eigen::Vector3d& root_in_world,
                           const std::array<Eigen::Matrix3d, kNumParts>& world_rotation_of_part, PoseFromRotationsReport* report = nullptr);

// Number of DOFs outside their limits (with a tolerance in the DOF's unit).
int CountLimitViolations(const BodyModel& model, const Pose& pose, double tolerance = 1e-9);
// Clamps every DOF into its limits.
void ClampToLimits(const BodyModel& model, Pose* pose);

}  // namespace mmt::body
