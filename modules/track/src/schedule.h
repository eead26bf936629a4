#pragma once
// The tracker's schedule (schedule.cc): the stages a strategy fits in order and the fit of one
// start through them, correspondences renewed between solves.

#include <array>
#include <cstdint>
#include <vector>

#include "objective.h"

namespace mmt::track {

// The stages of the settings' schedule. Hierarchical: the torso's 6 DOFs; then per limb (left arm,
// right arm, left leg, right leg) the ball joint from the whole limb, the hinge from the lower
// part, and both together when `limb_refine` (else an empty stage); then all 22 DOFs when
// `polish`. Otherwise one stage of all 22. Parts in `frozen` (no camera sees them) lose their DOFs
// and points in every stage.
std::vector<Stage> ScheduleStages(const Settings& settings, const std::array<bool, kNumParts>& frozen);

// Fits *q from where it is through the schedule's stages, o.iterations x `iterations_scale`
// solver iterations a stage split over o.correspondence_updates renewals of the hull
// correspondences; the four limbs side by side once the torso is placed. Visibility is computed
// once, at the start (`visible_at_start` when the caller has it). Returns the iterations taken.
int FitSchedule(const Objective& objective, body::Pose* q, int iterations_scale, const std::array<bool, kNumParts>& frozen,
                const std::vector<uint32_t>* visible_at_start);

}  // namespace mmt::track
