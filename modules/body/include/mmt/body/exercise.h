#pragma once
// Joint exercises: one joint moves through its range while the rest of the body stays still, as the
// paper's subjects do for joint estimation (section 3).

#include <vector>

#include "mmt/body/body_model.h"

namespace mmt::body {

// Amplitude (radians) used for DOF `dof` of an exercise: half of the larger-magnitude limit, signed
// like it, capped at 90 degrees; e.g. elbow flexion to 75 degrees, left shoulder abduction to -75.
double ExerciseAmplitude(const BodyModel& model, int dof);

// `num_frames` poses of joint `joint` exercised from the rest pose: each of its DOFs in turn rises to
// its amplitude and returns (half a sine wave per DOF), so the first and last frames are the rest.
std::vector<Pose> ExerciseMotion(const BodyModel& model, int joint, int num_frames);

}  // namespace mmt::body
