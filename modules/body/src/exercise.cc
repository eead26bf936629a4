#include "mmt/body/exercise.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mmt::body {

double ExerciseAmplitude(const BodyModel& model, int dof) {
  const DofLimit& l = model.limits.at(dof);
  const double toward = std::abs(l.upper) >= std::abs(l.lower) ? l.upper : l.lower;
  const double a = 0.5 * toward;
  return std::clamp(a, -M_PI / 2, M_PI / 2);
}

std::vector<Pose> ExerciseMotion(const BodyModel& model, int joint, int num_frames) {
  if (joint < 0 || joint >= kNumJoints) throw std::out_of_range("ExerciseMotion: joint index");
  if (num_frames < 2) throw std::invalid_argument("ExerciseMotion: needs at least 2 frames");
  const JointInfo& info = JointTable(joint);
  std::vector<Pose> poses(num_frames, RestPose(model));
  for (int f = 0; f < num_frames; ++f) {
    // Phase in [0, dof): DOF k is active on [k, k + 1).
    const double s = static_cast<double>(f) / (num_frames - 1) * info.dof;
    const int k = std::min(static_cast<int>(s), info.dof - 1);
    const double u = s - k;
    const int d = info.pose_offset + k;
    poses[f][d] = ExerciseAmplitude(model, d) * std::sin(M_PI * u);
  }
  return poses;
}

}  // namespace mmt::body
