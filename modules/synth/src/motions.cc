#include "mmt/synth/motions.h"

#include <algorithm>
#include <cmath>

#include "mmt/body/exercise.h"
#include "mmt/core/error.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"

namespace mmt::synth {
namespace {

using body::Pose;
constexpr double kDeg = M_PI / 180.0;

void PlaceOnFloor(const body::BodyModel& m, Pose* p, double floor_z = 0.0) { (*p)[2] += floor_z - LowestSoleZ(m, *p); }

// Key poses written in degrees, by DOF name; ab/adduction by a side-independent "outward" angle.
class KeyBuilder {
 public:
  explicit KeyBuilder(const body::BodyModel& m) : m_(m), p_(body::RestPose(m)) {}
  KeyBuilder& Dof(const char* name, double deg) {
    for (int d = 0; d < body::kNumDof; ++d) {
      if (std::string(body::DofName(d)) == name) {
        p_[d] = deg * kDeg;
        return *this;
      }
    }
    throw Error(std::string("key pose: unknown DOF ") + name);
  }
  // Ball joint of side 'l'/'r': flexion, outward (abduction), twist, in degrees.
  KeyBuilder& Ball(const char* joint, char side, double flex, double out, double twist) {
    const std::string j = std::string(joint) + "_" + side;
    const double y = side == 'l' ? -out : out;  // y = z x x: abduction is -y on the left
    Dof((j + "_x").c_str(), flex);
    Dof((j + "_y").c_str(), y);
    Dof((j + "_z").c_str(), twist);
    return *this;
  }
  KeyBuilder& Torso(double yaw_deg, double pitch_deg = 0, double roll_deg = 0) {
    // Yaw about world Z, forward pitch about X (positive leans forward), roll about Y.
    const Eigen::Matrix3d r = AxisRotation(2, yaw_deg * kDeg) * AxisRotation(0, -pitch_deg * kDeg) * AxisRotation(1, roll_deg * kDeg);
    p_.segment<3>(3) = RotationToAngleAxis(r);
    return *this;
  }
  KeyBuilder& Root(double x, double y) {
    p_[0] = m_.root_in_rest.x() + x;
    p_[1] = m_.root_in_rest.y() + y;
    return *this;
  }
  Pose pose() const { return p_; }

 private:
  const body::BodyModel& m_;
  Pose p_;
};

struct Key {
  double t;  // fraction of the duration
  Pose pose;
};

// Catmull-Rom through the keys, per DOF (rotation vectors componentwise: these key poses stay
// well away from |w| = pi), clamped at the ends; then feet back on the floor.
class KeyframeCurve : public MotionCurve {
 public:
  KeyframeCurve(const body::BodyModel& m, std::vector<Key> keys, double duration, bool cyclic_root_y_speed = false, double speed = 0)
      : m_(m), keys_(std::move(keys)), duration_(duration), walk_(cyclic_root_y_speed), speed_(speed) {}
  Pose At(double t) const override {
    const double u = std::clamp(duration_ > 0 ? t / duration_ : 0.0, 0.0, 1.0);
    size_t i = 0;
    while (i + 2 < keys_.size() && keys_[i + 1].t <= u) ++i;
    const size_t i0 = i == 0 ? 0 : i - 1, i1 = i, i2 = std::min(i + 1, keys_.size() - 1), i3 = std::min(i + 2, keys_.size() - 1);
    const double span = keys_[i2].t - keys_[i1].t;
    const double s = span > 0 ? std::clamp((u - keys_[i1].t) / span, 0.0, 1.0) : 0.0;
    const double s2 = s * s, s3 = s2 * s;
    Pose p = 0.5 * ((2 * keys_[i1].pose) + (-keys_[i0].pose + keys_[i2].pose) * s +
                    (2 * keys_[i0].pose - 5 * keys_[i1].pose + 4 * keys_[i2].pose - keys_[i3].pose) * s2 +
                    (-keys_[i0].pose + 3 * keys_[i1].pose - 3 * keys_[i2].pose + keys_[i3].pose) * s3);
    if (walk_) p[1] = m_.root_in_rest.y() + 0.5 * speed_ * duration_ - speed_ * u * duration_;
    PlaceOnFloor(m_, &p);
    return p;
  }
  double duration() const override { return duration_; }

 private:
  const body::BodyModel m_;
  std::vector<Key> keys_;
  double duration_;
  bool walk_;
  double speed_;
};

std::vector<Key> ThrowKeys(const body::BodyModel& m) {
  // Right-handed overarm throw: set, wind-up with a step, release, follow-through.
  return {
      {0.00, KeyBuilder(m).Ball("shoulder", 'l', 0, 10, 0).Ball("shoulder", 'r', 0, 10, 0).pose()},
      {0.20,
       KeyBuilder(m).Torso(-10).Ball("shoulder", 'l', 30, 20, 0).Ball("shoulder", 'r', -20, 40, 20).Dof("elbow_r", 60).Dof("elbow_l", 30).pose()},
      {0.45, KeyBuilder(m)
                 .Torso(-35, 5)
                 .Ball("shoulder", 'l', 70, 30, 0)
                 .Ball("shoulder", 'r', -30, 85, 60)
                 .Dof("elbow_r", 100)
                 .Dof("elbow_l", 20)
                 .Ball("hip", 'l', 35, 5, 0)
                 .Dof("knee_l", 40)
                 .Ball("hip", 'r', -10, 5, 0)
                 .Root(0, -0.08)
                 .pose()},
      {0.62, KeyBuilder(m)
                 .Torso(20, 15)
                 .Ball("shoulder", 'l', 20, 20, 0)
                 .Ball("shoulder", 'r', 120, 60, -10)
                 .Dof("elbow_r", 40)
                 .Dof("elbow_l", 60)
                 .Ball("hip", 'l', 30, 5, 0)
                 .Dof("knee_l", 30)
                 .Ball("hip", 'r', -20, 5, 0)
                 .Dof("knee_r", 20)
                 .Root(0, -0.2)
                 .pose()},
      {0.80, KeyBuilder(m)
                 .Torso(35, 25)
                 .Ball("shoulder", 'l', 0, 15, 0)
                 .Ball("shoulder", 'r', 70, -10, -30)
                 .Dof("elbow_r", 20)
                 .Dof("elbow_l", 70)
                 .Ball("hip", 'l', 25, 5, 0)
                 .Dof("knee_l", 25)
                 .Ball("hip", 'r', -15, 5, 0)
                 .Dof("knee_r", 35)
                 .Root(0, -0.25)
                 .pose()},
      {1.00, KeyBuilder(m)
                 .Torso(15, 5)
                 .Ball("shoulder", 'l', 0, 10, 0)
                 .Ball("shoulder", 'r', 10, 10, 0)
                 .Dof("elbow_r", 20)
                 .Dof("elbow_l", 20)
                 .Ball("hip", 'l', 10, 5, 0)
                 .Dof("knee_l", 10)
                 .Root(0, -0.25)
                 .pose()},
  };
}

std::vector<Key> KungFuKeys(const body::BodyModel& m) {
  // Horse stance, alternate straight punches from the hip, a front kick, back to guard.
  auto stance = [&]() {
    KeyBuilder k(m);
    k.Ball("hip", 'l', 40, 35, 0).Ball("hip", 'r', 40, 35, 0).Dof("knee_l", 70).Dof("knee_r", 70).Torso(0, 5);
    return k;
  };
  auto guard = [&](KeyBuilder k) {
    return k.Ball("shoulder", 'l', 40, 20, 0).Ball("shoulder", 'r', 40, 20, 0).Dof("elbow_l", 110).Dof("elbow_r", 110);
  };
  return {
      {0.00, KeyBuilder(m).Ball("shoulder", 'l', 0, 10, 0).Ball("shoulder", 'r', 0, 10, 0).pose()},
      {0.12, guard(stance()).pose()},
      {0.24, guard(stance()).Ball("shoulder", 'r', 90, 0, 0).Dof("elbow_r", 5).Torso(-15, 5).pose()},
      {0.36, guard(stance()).Ball("shoulder", 'l', 90, 0, 0).Dof("elbow_l", 5).Torso(15, 5).pose()},
      {0.48, guard(stance()).Ball("shoulder", 'r', 90, 0, 0).Dof("elbow_r", 5).Torso(-15, 5).pose()},
      {0.60, guard(KeyBuilder(m)).Ball("hip", 'r', 60, 10, 0).Dof("knee_r", 100).Ball("hip", 'l', 5, 5, 0).Dof("knee_l", 15).Torso(0, -5).pose()},
      {0.72, guard(KeyBuilder(m)).Ball("hip", 'r', 95, 10, 0).Dof("knee_r", 5).Ball("hip", 'l', 5, 5, 0).Dof("knee_l", 15).Torso(0, -15).pose()},
      {0.84, guard(KeyBuilder(m)).Ball("hip", 'r', 50, 10, 0).Dof("knee_r", 90).Ball("hip", 'l', 5, 5, 0).Dof("knee_l", 15).pose()},
      {1.00, guard(stance()).pose()},
  };
}

std::vector<Key> WalkKeys(const body::BodyModel& m, int cycles) {
  // Gait cycle: right heel strike, left toe off, mid-swing, left heel strike... Sagittal angles
  // after Winter's normative gait data (hip -10..+30, knee 0..60 degrees).
  std::vector<Key> keys;
  const int per_cycle = 8;
  for (int c = 0; c <= cycles * per_cycle; ++c) {
    const double ph = 2 * M_PI * c / per_cycle;
    const double hip_r = 10 + 20 * std::cos(ph), hip_l = 10 + 20 * std::cos(ph + M_PI);
    auto knee = [](double phase) {
      const double u = std::fmod(phase / (2 * M_PI) + 10.0, 1.0);  // 0 at heel strike
      return u < 0.6 ? 15 * std::sin(M_PI * u / 0.6) : 60 * std::sin(M_PI * (u - 0.6) / 0.4);
    };
    KeyBuilder k(m);
    k.Ball("hip", 'r', hip_r, 3, 0).Ball("hip", 'l', hip_l, 3, 0).Dof("knee_r", knee(ph)).Dof("knee_l", knee(ph + M_PI));
    k.Ball("shoulder", 'r', -15 * std::cos(ph), 5, 0).Ball("shoulder", 'l', -15 * std::cos(ph + M_PI), 5, 0);
    k.Dof("elbow_r", 20 + 10 * std::sin(ph)).Dof("elbow_l", 20 - 10 * std::sin(ph)).Torso(5 * std::cos(ph), 3);
    keys.push_back({static_cast<double>(c) / (cycles * per_cycle), k.pose()});
  }
  return keys;
}

class TurntableCurve : public MotionCurve {
 public:
  TurntableCurve(const body::BodyModel& m, const TurntableOptions& o, double duration) : m_(m), o_(o), duration_(duration) {
    base_ = body::RestPose(m);
    base_[0] += o.offset.x() + o.axis.x();
    base_[1] += o.offset.y() + o.axis.y();
    PlaceOnFloor(m, &base_, o.platform_height_m);
  }
  Pose At(double t) const override {
    const double a = TurntableAngle(o_, std::clamp(t, 0.0, duration_), duration_);
    const Eigen::Matrix3d r = AxisRotation(2, a);
    Pose p = base_;
    const Eigen::Vector3d axis(o_.axis.x(), o_.axis.y(), 0.0);
    p.head<3>() = axis + r * (base_.head<3>() - axis);
    p.segment<3>(3) = RotationToAngleAxis(r * AngleAxisToRotation<double>(base_.segment<3>(3)));
    return p;
  }
  double duration() const override { return duration_; }

 private:
  const body::BodyModel m_;
  TurntableOptions o_;
  double duration_;
  Pose base_;
};

class ExerciseCurve : public MotionCurve {
 public:
  ExerciseCurve(const body::BodyModel& m, int joint, double duration) : m_(m), joint_(joint), duration_(duration) {}
  Pose At(double t) const override {
    // The continuous form of body::ExerciseMotion: each DOF in turn, half a sine wave.
    const body::JointInfo& info = body::JointTable(joint_);
    Pose p = body::RestPose(m_);
    const double s = std::clamp(duration_ > 0 ? t / duration_ : 0.0, 0.0, 1.0) * info.dof;
    const int k = std::min(static_cast<int>(s), info.dof - 1);
    const int d = info.pose_offset + k;
    p[d] = body::ExerciseAmplitude(m_, d) * std::sin(M_PI * (s - k));
    PlaceOnFloor(m_, &p);
    return p;
  }
  double duration() const override { return duration_; }

 private:
  const body::BodyModel m_;
  int joint_;
  double duration_;
};

class ClipCurve : public MotionCurve {
 public:
  ClipCurve(const body::BodyModel& m, std::vector<Pose> poses, double frame_time, double start, double duration)
      : m_(m), poses_(std::move(poses)), dt_(frame_time), start_(start), duration_(duration) {}
  Pose At(double t) const override {
    const double f = (std::clamp(t, 0.0, duration_) + start_) / dt_;
    const size_t i = std::min(static_cast<size_t>(std::max(0.0, std::floor(f))), poses_.size() - 1);
    const size_t j = std::min(i + 1, poses_.size() - 1);
    const double u = std::clamp(f - static_cast<double>(i), 0.0, 1.0);
    Pose p = (1 - u) * poses_[i] + u * poses_[j];
    // Rotation vectors near pi may wrap between frames: take the nearer neighbour then.
    if ((poses_[j].segment<3>(3) - poses_[i].segment<3>(3)).norm() > 1.0) p = u < 0.5 ? poses_[i] : poses_[j];
    return p;
  }
  double duration() const override { return duration_; }

 private:
  const body::BodyModel m_;
  std::vector<Pose> poses_;
  double dt_, start_, duration_;
};

}  // namespace

double LowestSoleZ(const body::BodyModel& m, const Pose& pose) {
  const auto sites = body::SitePositions(m, pose);
  double z = 1e9;
  for (size_t s = 0; s < m.sites.size(); ++s) {
    const std::string& n = m.sites[s].name;
    if (n.rfind("heel", 0) == 0 || n.rfind("toe", 0) == 0) z = std::min(z, sites[s].z());
  }
  if (z > 1e8) throw Error("body model has no heel/toe sites");
  return z;
}

double TurntableAngle(const TurntableOptions& o, double t, double duration) {
  if (!(duration > 0)) return 0;
  const double u = t / duration;
  // Mean speed 2 pi revolutions / duration; the wobble integrates to zero over the sequence.
  return 2 * M_PI * o.revolutions * (u + o.speed_wobble / (2 * M_PI) * std::sin(2 * M_PI * u));
}

const std::vector<std::string>& ProceduralMotionNames() {
  static const std::vector<std::string> names = {"throw", "kungfu", "walk"};
  return names;
}

std::unique_ptr<MotionCurve> MakeTurntable(const body::BodyModel& model, const TurntableOptions& options, double duration) {
  return std::make_unique<TurntableCurve>(model, options, duration);
}

std::unique_ptr<MotionCurve> MakeExercise(const body::BodyModel& model, int joint, double duration) {
  if (joint < 0 || joint >= body::kNumJoints) throw Error("exercise: joint index out of range");
  return std::make_unique<ExerciseCurve>(model, joint, duration);
}

std::unique_ptr<MotionCurve> MakeProceduralMotion(const body::BodyModel& model, const std::string& name, double duration) {
  if (name == "throw") return std::make_unique<KeyframeCurve>(model, ThrowKeys(model), duration);
  if (name == "kungfu") return std::make_unique<KeyframeCurve>(model, KungFuKeys(model), duration);
  if (name == "walk") {
    const int cycles = std::max(1, static_cast<int>(std::round(duration / 1.1)));
    return std::make_unique<KeyframeCurve>(model, WalkKeys(model, cycles), duration, true, 1.2);
  }
  throw Error("unknown procedural motion '" + name + "' (known: throw, kungfu, walk)");
}

std::unique_ptr<MotionCurve> MakeFileMotion(const body::BodyModel& model, const std::string& path, double start_s, double duration) {
  const motion::MotionClip clip = motion::LoadMotion(path);
  std::vector<Pose> poses = motion::RetargetToModel(clip, model);
  if (poses.empty()) throw Error(path + ": no frames");
  const double length = clip.frame_time_s * (poses.size() - 1);
  if (start_s < 0 || start_s >= length) throw Error(path + ": start beyond the end of the clip");
  // Centre the clip's first frame over the capture area.
  const Eigen::Vector2d shift = -poses[static_cast<size_t>(start_s / clip.frame_time_s)].head<2>() + model.root_in_rest.head<2>();
  // One height correction for the whole clip, so jumps stay jumps: its lowest sole touches the floor.
  double lowest = 1e9;
  for (const Pose& p : poses) lowest = std::min(lowest, LowestSoleZ(model, p));
  for (Pose& p : poses) {
    p.head<2>() += shift;
    p[2] -= lowest;
  }
  return std::make_unique<ClipCurve>(model, std::move(poses), clip.frame_time_s, start_s, std::min(duration, length - start_s));
}

}  // namespace mmt::synth
