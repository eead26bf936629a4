#pragma once
// The tracker's two solvers of one stage at fixed correspondences (solvers.cc): each moves the
// stage's DOFs of *q from where they are, keeps them within the joint limits, and returns the
// iterations it took.

#include "objective.h"

namespace mmt::track {

// Levenberg-Marquardt on the normal equations of Objective::Evaluate (robust weights by iteratively
// reweighted least squares), the damping scaled by the diagonal; it stops after `iterations` or
// once a step is shorter than the options' step_tolerance.
int SolveLm(const Objective& objective, const Stage& st, const Correspondences& c, int iterations, body::Pose* q);

// Ceres: one residual block per silhouette, colour and hull observation and one for the priors,
// the stage's DOFs as one parameter block with the joint limits as bounds, Huber and Cauchy losses;
// Ceres' own tolerances, not step_tolerance, stop it early.
int SolveCeres(const Objective& objective, const Stage& st, const Correspondences& c, int iterations, body::Pose* q);

}  // namespace mmt::track
