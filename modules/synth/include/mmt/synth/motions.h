#pragma once
// The synthetic world's sequences as continuous functions of time, so cameras can sample them at
// jittered times and over a shutter interval (motion blur):
//   turntable  - the subject stands still on a platform turning about the vertical axis;
//   exercise   - one joint through its range, the rest still;
//   throw, kungfu, walk - procedural key-frame motions (Catmull-Rom through key poses);
//   file       - any BVH or ASF/AMC clip retargeted onto the subject (mmt::motion::RetargetToModel).
// Feet are kept on the floor: the root height is corrected so the lowest sole site touches it.

#include <memory>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"

namespace mmt::synth {

class MotionCurve {
 public:
  virtual ~MotionCurve() = default;
  // Pose at time t (seconds from the sequence start); times outside [0, duration] clamp.
  virtual body::Pose At(double t) const = 0;
  virtual double duration() const = 0;
};

struct TurntableOptions {
  double revolutions = 1.0;  // over the sequence
  double speed_wobble = 0.03;  // relative amplitude of a slow variation of the turning speed
  double platform_height_m = 0.04;
  Eigen::Vector2d axis = Eigen::Vector2d(0.0, 0.0);  // platform centre in the floor plane
  Eigen::Vector2d offset = Eigen::Vector2d(0.02, -0.01);  // subject's root from the axis at t = 0
};

// Rotation angle (radians) of the platform at time t of a turntable of `duration` seconds.
double TurntableAngle(const TurntableOptions& o, double t, double duration);

std::unique_ptr<MotionCurve> MakeTurntable(const body::BodyModel& model, const TurntableOptions& options, double duration);
std::unique_ptr<MotionCurve> MakeExercise(const body::BodyModel& model, int joint, double duration);
// name: throw | kungfu | walk. Throws mmt::Error for other names.
std::unique_ptr<MotionCurve> MakeProceduralMotion(const body::BodyModel& model, const std::string& name, double duration);
// Retargeted clip, `start_s` seconds into the file; duration capped at the clip's end.
std::unique_ptr<MotionCurve> MakeFileMotion(const body::BodyModel& model, const std::string& path, double start_s, double duration);

const std::vector<std::string>& ProceduralMotionNames();

// Lowest z of the model's sole sites (heel_*, toe_*) in a pose.
double LowestSoleZ(const body::BodyModel& model, const body::Pose& pose);

}  // namespace mmt::synth
