#include "mmt/body/body_model.h"

#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"

namespace mmt::body {
namespace {

constexpr std::array<JointInfo, kNumJoints> kJoints = {{
    {"shoulder_l", kTorso, kUpperArmL, 3, 6},
    {"elbow_l", kUpperArmL, kLowerArmL, 1, 9},
    {"shoulder_r", kTorso, kUpperArmR, 3, 10},
    {"elbow_r", kUpperArmR, kLowerArmR, 1, 13},
    {"hip_l", kTorso, kUpperLegL, 3, 14},
    {"knee_l", kUpperLegL, kLowerLegL, 1, 17},
    {"hip_r", kTorso, kUpperLegR, 3, 18},
    {"knee_r", kUpperLegR, kLowerLegR, 1, 21},
}};

constexpr std::array<const char*, kNumParts> kPartNames = {"torso",       "upper_arm_l", "lower_arm_l", "upper_arm_r", "lower_arm_r",
                                                           "upper_leg_l", "lower_leg_l", "upper_leg_r", "lower_leg_r"};

constexpr std::array<const char*, kNumDof> kDofNames = {"root_x",       "root_y",       "root_z",       "torso_rx", "torso_ry",     "torso_rz",
                                                        "shoulder_l_x", "shoulder_l_y", "shoulder_l_z", "elbow_l",  "shoulder_r_x", "shoulder_r_y",
                                                        "shoulder_r_z", "elbow_r",      "hip_l_x",      "hip_l_y",  "hip_l_z",      "knee_l",
                                                        "hip_r_x",      "hip_r_y",      "hip_r_z",      "knee_r"};

constexpr double kDeg = M_PI / 180.0;

// Joint frame: z along the bone, x = z cross `motion` the flexion axis (a positive rotation about x
// swings the bone towards `motion`, e.g. forwards), y = z cross x. Defined for any bone direction
// not parallel to `motion`, so T-poses (arms along X) and A-poses alike.
Eigen::Matrix3d JointFrame(const Eigen::Vector3d& bone, const Eigen::Vector3d& motion) {
  const Eigen::Vector3d z = bone.normalized();
  const Eigen::Vector3d x = z.cross(motion).normalized();
  Eigen::Matrix3d a;
  a.col(0) = x;
  a.col(1) = z.cross(x);
  a.col(2) = z;
  return a;
}

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

}  // namespace

const JointInfo& JointTable(int joint) { return kJoints.at(joint); }
const char* PartName(int part) { return kPartNames.at(part); }
const char* DofName(int dof) { return kDofNames.at(dof); }
int PartParent(int part) { return part == kTorso ? -1 : kJoints.at(part - 1).parent_part; }
int PartJoint(int part) { return part == kTorso ? -1 : part - 1; }

int PartFromName(const std::string& name) {
  for (int p = 0; p < kNumParts; ++p) {
    if (name == kPartNames[p]) return p;
  }
  return -1;
}

int JointFromName(const std::string& name) {
  for (int j = 0; j < kNumJoints; ++j) {
    if (name == kJoints[j].name) return j;
  }
  return -1;
}

int BodyModel::FindSite(const std::string& site_name) const {
  for (size_t i = 0; i < sites.size(); ++i) {
    if (sites[i].name == site_name) return static_cast<int>(i);
  }
  return -1;
}

void BodyModel::Check() const {
  auto fail = [&](const std::string& field, const std::string& what) { throw Error("body model '" + name + "': " + field + ": " + what); };
  if (!AllFinite(root_in_rest)) fail("root_in_rest", "not finite");
  for (int j = 0; j < kNumJoints; ++j) {
    const std::string jn = kJoints[j].name;
    if (!AllFinite(joint_in_rest[j])) fail("joints." + jn + ".position", "not finite");
    const Eigen::Matrix3d& a = rest_from_joint[j];
    if (!AllFinite(a)) fail("joints." + jn + ".frame", "not finite");
    if ((a.transpose() * a - Eigen::Matrix3d::Identity()).norm() > 1e-6 || a.determinant() < 0) {
      fail("joints." + jn + ".frame", "not a rotation (orthonormal, determinant +1)");
    }
    const int parent_joint = PartJoint(kJoints[j].parent_part);
    const Eigen::Vector3d parent_point = parent_joint < 0 ? root_in_rest : joint_in_rest[parent_joint];
    if (parent_joint >= 0 && (joint_in_rest[j] - parent_point).norm() < 1e-3) {
      fail("joints." + jn + ".position", "coincides with its parent joint");
    }
  }
  for (int d = 0; d < kNumDof; ++d) {
    const DofLimit& l = limits[d];
    if (std::isnan(l.lower) || std::isnan(l.upper) || l.lower > l.upper) {
      fail(std::string("limits.") + kDofNames[d], "lower bound above upper bound or NaN");
    }
  }
  for (const Site& s : sites) {
    if (s.part < 0 || s.part >= kNumParts) fail("sites." + s.name + ".part", "out of range");
    if (!AllFinite(s.point_in_rest)) fail("sites." + s.name + ".position", "not finite");
  }
}

BodyModel MakeBodyModel(const BodyDimensions& dims, const std::string& name) {
  const double h = dims.height_m;
  BodyModel m;
  m.name = name;

  // Segment lengths as fractions of height (Winter): upper arm 0.186, forearm 0.146, hand 0.108,
  // thigh 0.245, shank 0.246, ankle height 0.039, hip to shoulder 0.288, shoulder to head top 0.182.
  const double upper_arm = 0.186 * h * dims.arm_length_scale;
  const double lower_arm = 0.146 * h * dims.arm_length_scale;
  const double hand = 0.108 * h;
  const double thigh = 0.245 * h * dims.leg_length_scale;
  const double shank = 0.246 * h * dims.leg_length_scale;
  const double ankle_z = 0.039 * h;
  const double la = dims.leg_abduction_deg * kDeg;
  const double aa = dims.arm_abduction_deg * kDeg;
  const double hip_z = ankle_z + (thigh + shank) * std::cos(la);
  const double shoulder_z = hip_z + 0.288 * h;
  const double hip_x = dims.hip_half_width * h;
  const double shoulder_x = dims.shoulder_half_width * h;

  m.root_in_rest = {0.0, 0.0, hip_z + 0.03 * h};

  const Eigen::Vector3d forward(0, -1, 0), backward(0, 1, 0);
  for (int side = 0; side < 2; ++side) {
    const double sx = side == 0 ? 1.0 : -1.0;  // left is +X
    const int shoulder = side == 0 ? kShoulderL : kShoulderR;
    const int elbow = shoulder + 1;
    const int hip = side == 0 ? kHipL : kHipR;
    const int knee = hip + 1;
    const std::string suffix = side == 0 ? "_l" : "_r";

    const Eigen::Vector3d arm_dir(sx * std::sin(aa), 0.0, -std::cos(aa));
    const Eigen::Vector3d leg_dir(sx * std::sin(la), 0.0, -std::cos(la));
    m.joint_in_rest[shoulder] = {sx * shoulder_x, 0.0, shoulder_z};
    m.joint_in_rest[elbow] = m.joint_in_rest[shoulder] + upper_arm * arm_dir;
    m.joint_in_rest[hip] = {sx * hip_x, 0.0, hip_z};
    m.joint_in_rest[knee] = m.joint_in_rest[hip] + thigh * leg_dir;
    const Eigen::Vector3d wrist = m.joint_in_rest[elbow] + lower_arm * arm_dir;
    const Eigen::Vector3d ankle = m.joint_in_rest[knee] + shank * leg_dir;

    // Flexion swings the arm, forearm and thigh forwards (-Y; about -X for a bone pointing down);
    // the knee flexes backwards.
    m.rest_from_joint[shoulder] = JointFrame(arm_dir, forward);
    m.rest_from_joint[elbow] = JointFrame(arm_dir, forward);
    m.rest_from_joint[hip] = JointFrame(leg_dir, forward);
    m.rest_from_joint[knee] = JointFrame(leg_dir, backward);

    // With y = z x x, a positive y rotation moves a left limb towards the midline and a right limb
    // away from it, so the ab/adduction limits mirror between sides.
    const int so = kJoints[shoulder].pose_offset, ho = kJoints[hip].pose_offset;
    m.limits[so + 0] = {-60 * kDeg, 180 * kDeg};
    m.limits[so + 1] = side == 0 ? DofLimit{-150 * kDeg, 40 * kDeg} : DofLimit{-40 * kDeg, 150 * kDeg};
    m.limits[so + 2] = {-90 * kDeg, 90 * kDeg};
    m.limits[kJoints[elbow].pose_offset] = {-5 * kDeg, 150 * kDeg};
    m.limits[ho + 0] = {-30 * kDeg, 130 * kDeg};
    m.limits[ho + 1] = side == 0 ? DofLimit{-60 * kDeg, 30 * kDeg} : DofLimit{-30 * kDeg, 60 * kDeg};
    m.limits[ho + 2] = {-60 * kDeg, 60 * kDeg};
    m.limits[kJoints[knee].pose_offset] = {-5 * kDeg, 150 * kDeg};

    const int lower_arm_part = kJoints[elbow].child_part, lower_leg_part = kJoints[knee].child_part;
    m.sites.push_back({"wrist" + suffix, lower_arm_part, wrist});
    m.sites.push_back({"hand" + suffix, lower_arm_part, wrist + hand * arm_dir});
    m.sites.push_back({"ankle" + suffix, lower_leg_part, ankle});
    m.sites.push_back({"heel" + suffix, lower_leg_part, ankle + Eigen::Vector3d(0, 0.03 * h, -ankle_z)});
    m.sites.push_back({"toe" + suffix, lower_leg_part, ankle + Eigen::Vector3d(0, -0.122 * h, -ankle_z)});
  }
  m.sites.push_back({"neck", kTorso, {0.0, 0.0, shoulder_z + 0.052 * h}});
  m.sites.push_back({"head", kTorso, {0.0, 0.0, shoulder_z + 0.115 * h}});
  m.sites.push_back({"head_top", kTorso, {0.0, 0.0, shoulder_z + 0.182 * h}});

  // The torso base is free: a rotation vector has |w| <= pi, the position is unbounded.
  for (int d = 3; d < 6; ++d) m.limits[d] = {-M_PI, M_PI};
  m.Check();
  return m;
}

BodyModel DefaultBodyModel() { return MakeBodyModel(BodyDimensions{}, "default"); }

Pose RestPose(const BodyModel& model) {
  Pose p = Pose::Zero();
  p.head<3>() = model.root_in_rest;
  return p;
}

std::array<Rigid3d, kNumParts> WorldFromParts(const BodyModel& model, const Pose& pose) {
  std::array<Rigid3d, kNumParts> parts;
  WorldFromParts<double>(model, pose.data(), &parts);
  return parts;
}

std::array<Eigen::Vector3d, kNumJoints> JointPositions(const BodyModel& model, const Pose& pose) {
  const auto parts = WorldFromParts(model, pose);
  std::array<Eigen::Vector3d, kNumJoints> out;
  for (int j = 0; j < kNumJoints; ++j) out[j] = parts[kJoints[j].parent_part] * model.joint_in_rest[j];
  return out;
}

std::vector<Eigen::Vector3d> SitePositions(const BodyModel& model, const Pose& pose) {
  const auto parts = WorldFromParts(model, pose);
  std::vector<Eigen::Vector3d> out;
  out.reserve(model.sites.size());
  for (const Site& s : model.sites) out.push_back(parts[s.part] * s.point_in_rest);
  return out;
}

double MaxJointSiteDistance(const BodyModel& model, const Pose& a, const Pose& b) {
  double d = 0;
  const auto ja = JointPositions(model, a), jb = JointPositions(model, b);
  for (int j = 0; j < kNumJoints; ++j) d = std::max(d, (ja[j] - jb[j]).norm());
  const auto sa = SitePositions(model, a), sb = SitePositions(model, b);
  for (size_t s = 0; s < sa.size(); ++s) d = std::max(d, (sa[s] - sb[s]).norm());
  return d;
}

Pose PoseFromPartRotations(const BodyModel& model, const Eigen::Vector3d& root_in_world, const std::array<Eigen::Matrix3d, kNumParts>& rot,
                           PoseFromRotationsReport* report) {
  Pose pose = Pose::Zero();
  pose.head<3>() = root_in_world;
  pose.segment<3>(3) = RotationToAngleAxis(rot[kTorso]);
  int hinge = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    const JointInfo& info = kJoints[j];
    const Eigen::Matrix3d local = rot[info.parent_part].transpose() * rot[info.child_part];
    if (info.dof == 3) {
      pose.segment<3>(info.pose_offset) = model.rest_from_joint[j].transpose() * RotationToAngleAxis(local);
    } else {
      double swing = 0.0;
      pose[info.pose_offset] = TwistAngleAbout(local, model.HingeAxis(j), &swing);
      if (report) report->hinge_residual_rad[hinge] = swing;
      ++hinge;
    }
  }
  return pose;
}

int CountLimitViolations(const BodyModel& model, const Pose& pose, double tolerance) {
  int n = 0;
  for (int d = 0; d < kNumDof; ++d) {
    if (pose[d] < model.limits[d].lower - tolerance || pose[d] > model.limits[d].upper + tolerance) ++n;
  }
  return n;
}

void ClampToLimits(const BodyModel& model, Pose* pose) {
  for (int d = 0; d < kNumDof; ++d) {
    (*pose)[d] = std::clamp((*pose)[d], model.limits[d].lower, model.limits[d].upper);
  }
}

}  // namespace mmt::body
