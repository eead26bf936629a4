#include "mmt/motion/retarget.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cctype>
#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"

namespace mmt::motion {
namespace {

using body::BodyModel;
using body::Pose;

constexpr double kDeg = M_PI / 180.0;

std::string Normalize(std::string_view name) {
  std::string out;
  for (char c : name) {
    if (std::isalnum(static_cast<unsigned char>(c))) out.push_back(static_cast<char>(std::tolower(static_cast<unsigned char>(c))));
  }
  if (out.rfind("mixamorig", 0) == 0) out.erase(0, 9);
  return out;
}

const std::map<std::string, std::vector<std::string>>& AliasTable() {
  static const std::map<std::string, std::vector<std::string>> table = [] {
    // Left-side names; the right side replaces Left/l by Right/r.
    const std::vector<std::pair<std::string, std::vector<std::string>>> left = {
        {"upper_arm", {"upper_arm_l", "LeftArm", "lhumerus", "LeftUpperArm", "LeftUpArm", "l_upperarm", "L_UpperArm", "upperarm_l"}},
        {"lower_arm", {"lower_arm_l", "LeftForeArm", "lradius", "LeftLowerArm", "LeftLowArm", "l_forearm", "L_Forearm", "lowerarm_l", "LeftElbow"}},
        {"hand", {"hand_l", "LeftHand", "lwrist", "l_hand", "L_Hand", "LeftWrist"}},
        {"upper_leg", {"upper_leg_l", "LeftUpLeg", "lfemur", "LeftUpperLeg", "LeftThigh", "l_thigh", "L_Thigh", "thigh_l", "LeftHip"}},
        {"lower_leg", {"lower_leg_l", "LeftLeg", "ltibia", "LeftLowerLeg", "LeftShin", "l_calf", "L_Calf", "calf_l", "LeftKnee"}},
        {"foot", {"foot_l", "LeftFoot", "lfoot", "l_foot", "L_Foot", "LeftAnkle"}},
    };
    auto to_right = [](std::string n) {
      if (n.size() >= 2 && n.substr(n.size() - 2) == "_l") return n.substr(0, n.size() - 2) + "_r";
      if (n.rfind("Left", 0) == 0) return "Right" + n.substr(4);
      if (n.rfind("l_", 0) == 0) return "r_" + n.substr(2);
      if (n.rfind("L_", 0) == 0) return "R_" + n.substr(2);
      if (!n.empty() && n[0] == 'l') return "r" + n.substr(1);
      return n;
    };
    std::map<std::string, std::vector<std::string>> t;
    for (const auto& [key, names] : left) {
      t[key + "_l"] = names;
      std::vector<std::string> right;
      for (const auto& n : names) right.push_back(to_right(n));
      t[key + "_r"] = right;
    }
    return t;
  }();
  return table;
}

// Where a landmark's position comes from: a joint, or the End Site of a joint.
struct Landmark {
  int joint = -1;
  bool end_site = false;
};

Eigen::Vector3d LandmarkPosition(const MotionClip& clip, const std::vector<Rigid3d>& g, const Landmark& l) {
  if (l.end_site) return g[l.joint] * clip.joints[l.joint].end_site;
  return g[l.joint].translation;
}

// Rotation taking world axes so that `up` (a signed source axis) becomes +Z.
Eigen::Matrix3d WorldFromSource(const std::string& up) {
  if (up == "z") return Eigen::Matrix3d::Identity();
  if (up == "-z") return AxisRotation(0, M_PI);
  if (up == "y") return AxisRotation(0, 90 * kDeg);
  if (up == "-y") return AxisRotation(0, -90 * kDeg);
  if (up == "x") return AxisRotation(1, -90 * kDeg);
  if (up == "-x") return AxisRotation(1, 90 * kDeg);
  throw Error("retarget: up axis must be one of auto, x, y, z, -x, -y, -z; found '" + up + "'");
}

Eigen::Matrix3d MinimalRotation(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d a = from.normalized(), b = to.normalized();
  const Eigen::Vector3d c = a.cross(b);
  const double s = c.norm(), d = a.dot(b);
  if (s < 1e-12) {
    if (d > 0) return Eigen::Matrix3d::Identity();
    Eigen::Vector3d perp = a.unitOrthogonal();
    return AngleAxisToRotation<double>(perp * M_PI);
  }
  return AngleAxisToRotation<double>(c / s * std::atan2(s, d));
}

// Torso frame from hip and shoulder joints: columns (lateral to the left, up x lateral, up).
Eigen::Matrix3d TorsoFrame(const Eigen::Vector3d& hip_l, const Eigen::Vector3d& hip_r, const Eigen::Vector3d& sh_l, const Eigen::Vector3d& sh_r) {
  const Eigen::Vector3d up = (0.5 * (sh_l + sh_r) - 0.5 * (hip_l + hip_r)).normalized();
  Eigen::Vector3d lat = (hip_l - hip_r) + (sh_l - sh_r);
  lat = (lat - lat.dot(up) * up).normalized();
  Eigen::Matrix3d f;
  f.col(0) = lat;
  f.col(1) = up.cross(lat);
  f.col(2) = up;
  return f;
}

// Rotation taking our rest bone `a` with hinge axis `h` onto the source's bone `b` with hinge `hs`
// (hinges made perpendicular to their bones): frames (a, h, a x h) -> (b, hs, b x hs).
Eigen::Matrix3d HingeAlignment(const Eigen::Vector3d& a, const Eigen::Vector3d& h, const Eigen::Vector3d& b, const Eigen::Vector3d& hs) {
  auto frame = [](const Eigen::Vector3d& bone, const Eigen::Vector3d& hinge) {
    const Eigen::Vector3d z = bone.normalized();
    const Eigen::Vector3d x = (hinge - hinge.dot(z) * z).normalized();
    Eigen::Matrix3d f;
    f.col(0) = z;
    f.col(1) = x;
    f.col(2) = z.cross(x);
    return f;
  };
  return frame(b, hs) * frame(a, h).transpose();
}

// Principal axis of a set of rotation vectors (weighted by angle^2), signed so that the mean
// rotation about it is positive. Returns false when the rotations are too small to tell (RMS angle
// under 5 degrees) or the axis is not clearly dominant.
bool PrincipalHingeAxis(const std::vector<Eigen::Vector3d>& w, Eigen::Vector3d* axis) {
  if (w.empty()) return false;
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  for (const auto& v : w) m += v * v.transpose();
  m /= static_cast<double>(w.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
  const double l1 = es.eigenvalues()[2], l2 = es.eigenvalues()[1];
  if (!(l1 > 0) || std::sqrt(l1) < 5.0 * kDeg || l2 > 0.25 * l1) return false;
  Eigen::Vector3d e = es.eigenvectors().col(2);
  double along = 0;
  for (const auto& v : w) along += v.dot(e);
  if (along < 0) e = -e;
  *axis = e.normalized();
  return true;
}

}  // namespace

const std::vector<std::string>& RetargetKeys() {
  static const std::vector<std::string> keys = {"upper_arm_l", "lower_arm_l", "hand_l", "upper_arm_r", "lower_arm_r", "hand_r",
                                                "upper_leg_l", "lower_leg_l", "foot_l", "upper_leg_r", "lower_leg_r", "foot_r"};
  return keys;
}

const std::vector<std::string>& RetargetAliases(const std::string& key) {
  const auto& t = AliasTable();
  auto it = t.find(key);
  if (it == t.end()) throw Error("retarget: unknown landmark key '" + key + "'");
  return it->second;
}

const std::array<const char*, 4>& HingeNames() {
  static const std::array<const char*, 4> names = {"elbow_l", "elbow_r", "knee_l", "knee_r"};
  return names;
}

std::vector<Pose> RetargetToModel(const MotionClip& clip, const BodyModel& model, const RetargetOptions& options, RetargetReport* report) {
  using namespace body;
  clip.Check();
  RetargetReport rep;

  // 1. Map landmarks onto source joints.
  std::map<std::string, Landmark> lm;
  std::vector<std::string> missing;
  for (const auto& [key, name] : options.joint_map) {
    if (!AliasTable().count(key)) throw Error("retarget: unknown landmark key '" + key + "' in the joint map");
    const int j = clip.FindJoint(name);
    if (j < 0) throw Error("retarget: joint map " + key + "=" + name + ": no such joint in the skeleton");
    lm[key] = {j, false};
  }
  for (const std::string& key : RetargetKeys()) {
    if (lm.count(key)) continue;
    for (const std::string& alias : RetargetAliases(key)) {
      const std::string n = Normalize(alias);
      for (size_t j = 0; j < clip.joints.size() && !lm.count(key); ++j) {
        if (Normalize(clip.joints[j].name) == n) lm[key] = {static_cast<int>(j), false};
      }
      if (lm.count(key)) break;
    }
  }
  for (const char* side : {"_l", "_r"}) {
    for (const auto& [end, lower] : {std::pair<std::string, std::string>{"hand", "lower_arm"}, {"foot", "lower_leg"}}) {
      const std::string ek = end + side, lk = lower + side;
      if (lm.count(ek) || !lm.count(lk)) continue;
      const int lj = lm[lk].joint;
      const auto children = clip.Children(lj);
      if (!children.empty()) {
        lm[ek] = {children.front(), false};
      } else if (clip.joints[lj].has_end_site) {
        lm[ek] = {lj, true};
      }
    }
  }
  for (const std::string& key : RetargetKeys()) {
    if (!lm.count(key)) missing.push_back(key);
  }
  if (!missing.empty()) {
    std::string msg = "retarget: the skeleton does not map onto the body model; no joint for";
    for (const auto& k : missing) msg += " " + k + " (tried " + RetargetAliases(k).front() + ", " + RetargetAliases(k)[1] + ", ...)";
    msg += "; joints in the file:";
    for (const auto& j : clip.joints) msg += " " + j.name;
    msg += ". Give the mapping with --map key=JointName.";
    if (!clip.source.empty()) ThrowInputError(clip.source, 0, "skeleton", msg.substr(std::string("retarget: ").size()));
    throw Error(msg);
  }
  for (const auto& [key, l] : lm) rep.mapping[key] = clip.joints[l.joint].name + (l.end_site ? "/End Site" : "");

  // 2. Rest skeleton: up axis and scale.
  const std::vector<Rigid3d> rest = GlobalTransforms(clip, -1);
  auto rest_pos = [&](const std::string& key) { return LandmarkPosition(clip, rest, lm.at(key)); };
  std::string up = options.up_axis;
  if (up == "auto") {
    const Eigen::Vector3d v = 0.5 * (rest_pos("upper_arm_l") + rest_pos("upper_arm_r")) - 0.5 * (rest_pos("foot_l") + rest_pos("foot_r"));
    int axis = 0;
    v.cwiseAbs().maxCoeff(&axis);
    up = std::string(v[axis] < 0 ? "-" : "") + "xyz"[axis];
  }
  const Eigen::Matrix3d s_in = WorldFromSource(up);
  rep.up_axis = up;

  const int ankle_l = model.FindSite("ankle_l"), ankle_r = model.FindSite("ankle_r");
  if (ankle_l < 0 || ankle_r < 0) throw Error("retarget: the body model has no ankle_l/ankle_r sites");
  const double model_leg =
      0.5 *
      ((model.joint_in_rest[kHipL] - model.joint_in_rest[kKneeL]).norm() + (model.joint_in_rest[kKneeL] - model.sites[ankle_l].point_in_rest).norm() +
       (model.joint_in_rest[kHipR] - model.joint_in_rest[kKneeR]).norm() + (model.joint_in_rest[kKneeR] - model.sites[ankle_r].point_in_rest).norm());
  const double src_leg = 0.5 * ((rest_pos("upper_leg_l") - rest_pos("lower_leg_l")).norm() + (rest_pos("lower_leg_l") - rest_pos("foot_l")).norm() +
                                (rest_pos("upper_leg_r") - rest_pos("lower_leg_r")).norm() + (rest_pos("lower_leg_r") - rest_pos("foot_r")).norm());
  if (!(src_leg > 0)) throw Error("retarget: the source skeleton's legs have zero length");
  const double scale = model_leg / src_leg;
  rep.scale = scale;

  // 3. Rest alignment of every limb: minimal rotation from our bone to the source's bone.
  struct Limb {
    int part;
    std::string key, distal_key;
    Eigen::Vector3d model_from, model_to;
  };
  const auto site = [&](const char* n) { return model.sites[model.FindSite(n)].point_in_rest; };
  for (const char* n : {"wrist_l", "wrist_r"}) {
    if (model.FindSite(n) < 0) throw Error(std::string("retarget: the body model has no ") + n + " site");
  }
  const std::vector<Limb> limbs = {
      {kUpperArmL, "upper_arm_l", "lower_arm_l", model.joint_in_rest[kShoulderL], model.joint_in_rest[kElbowL]},
      {kLowerArmL, "lower_arm_l", "hand_l", model.joint_in_rest[kElbowL], site("wrist_l")},
      {kUpperArmR, "upper_arm_r", "lower_arm_r", model.joint_in_rest[kShoulderR], model.joint_in_rest[kElbowR]},
      {kLowerArmR, "lower_arm_r", "hand_r", model.joint_in_rest[kElbowR], site("wrist_r")},
      {kUpperLegL, "upper_leg_l", "lower_leg_l", model.joint_in_rest[kHipL], model.joint_in_rest[kKneeL]},
      {kLowerLegL, "lower_leg_l", "foot_l", model.joint_in_rest[kKneeL], site("ankle_l")},
      {kUpperLegR, "upper_leg_r", "lower_leg_r", model.joint_in_rest[kHipR], model.joint_in_rest[kKneeR]},
      {kLowerLegR, "lower_leg_r", "foot_r", model.joint_in_rest[kKneeR], site("ankle_r")},
  };
  std::vector<Eigen::Matrix3d> align;
  for (const Limb& l : limbs) {
    const Eigen::Vector3d src_dir = s_in * (rest_pos(l.distal_key) - rest_pos(l.key));
    if (src_dir.norm() < 1e-12) throw Error("retarget: source bone " + rep.mapping[l.key] + " has zero length");
    align.push_back(MinimalRotation(l.model_to - l.model_from, src_dir));
  }
  // Hinge axes measured from the motion: relative rotations across each elbow and knee.
  const int step = std::max(1, clip.num_frames() / 2000);
  std::vector<std::vector<Rigid3d>> sampled;
  for (int f = 0; f < clip.num_frames(); f += step) sampled.push_back(GlobalTransforms(clip, f));
  const std::array<std::pair<int, int>, 4> hinge_limbs = {{{0, 1}, {2, 3}, {4, 5}, {6, 7}}};  // (upper, lower)
  const std::array<int, 4> hinge_joint = {kElbowL, kElbowR, kKneeL, kKneeR};
  for (int h = 0; h < 4; ++h) {
    const Limb& up = limbs[hinge_limbs[h].first];
    const Limb& lo = limbs[hinge_limbs[h].second];
    const int ju = lm.at(up.key).joint, jl = lm.at(lo.key).joint;
    std::vector<Eigen::Vector3d> w;
    for (const auto& g : sampled) {
      // In the world axes of the rest pose, where the source's joint frames are aligned.
      w.push_back(s_in * RotationToAngleAxis(g[ju].rotation.transpose() * g[jl].rotation));
    }
    Eigen::Vector3d hs;
    if (!PrincipalHingeAxis(w, &hs)) continue;
    rep.hinge_axis_measured[h] = true;
    const Eigen::Vector3d hm = model.HingeAxis(hinge_joint[h]);
    align[hinge_limbs[h].first] = HingeAlignment(up.model_to - up.model_from, hm, s_in * (rest_pos(up.distal_key) - rest_pos(up.key)), hs);
    align[hinge_limbs[h].second] = HingeAlignment(lo.model_to - lo.model_from, hm, s_in * (rest_pos(lo.distal_key) - rest_pos(lo.key)), hs);
  }
  const Eigen::Matrix3d model_torso =
      TorsoFrame(model.joint_in_rest[kHipL], model.joint_in_rest[kHipR], model.joint_in_rest[kShoulderL], model.joint_in_rest[kShoulderR]);
  const Eigen::Vector3d model_hip_mid = 0.5 * (model.joint_in_rest[kHipL] + model.joint_in_rest[kHipR]);

  // 4. Every frame.
  std::vector<Pose> poses;
  poses.reserve(clip.frames.size());
  std::array<double, 4> sum{};
  for (int f = 0; f < clip.num_frames(); ++f) {
    const std::vector<Rigid3d> g = GlobalTransforms(clip, f);
    auto pos = [&](const std::string& key) -> Eigen::Vector3d { return scale * (s_in * LandmarkPosition(clip, g, lm.at(key))); };
    std::array<Eigen::Matrix3d, kNumParts> rot;
    const Eigen::Vector3d hl = pos("upper_leg_l"), hr = pos("upper_leg_r");
    rot[kTorso] = TorsoFrame(hl, hr, pos("upper_arm_l"), pos("upper_arm_r")) * model_torso.transpose();
    for (size_t i = 0; i < limbs.size(); ++i) {
      const Eigen::Matrix3d q = s_in * g[lm.at(limbs[i].key).joint].rotation * s_in.transpose();
      rot[limbs[i].part] = q * align[i];
    }
    const Eigen::Vector3d root = 0.5 * (hl + hr) + rot[kTorso] * (model.root_in_rest - model_hip_mid);
    PoseFromRotationsReport fit;
    poses.push_back(PoseFromPartRotations(model, root, rot, &fit));
    for (int h = 0; h < 4; ++h) {
      const double deg = fit.hinge_residual_rad[h] / kDeg;
      sum[h] += deg;
      rep.hinge_residual_deg_max[h] = std::max(rep.hinge_residual_deg_max[h], deg);
    }
    bool outside = false;
    for (int d = 0; d < kNumDof; ++d) {
      const double v = poses.back()[d];
      if (v < model.limits[d].lower - 1e-6 || v > model.limits[d].upper + 1e-6) {
        ++rep.dof_frames_outside_limits[d];
        outside = true;
      }
    }
    if (outside) ++rep.frames_outside_limits;
  }
  rep.frames = clip.num_frames();
  for (int h = 0; h < 4; ++h) rep.hinge_residual_deg_mean[h] = rep.frames > 0 ? sum[h] / rep.frames : 0.0;
  if (report) *report = rep;
  return poses;
}

}  // namespace mmt::motion
