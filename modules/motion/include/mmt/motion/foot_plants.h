#pragma once
// Foot skate and its removal (docs/transfer.md).
//
// A motion captured from one person and played on another slides its feet: the joint angles are
// the performer's, the bone lengths the target's, so a foot the performer kept still travels on
// the floor. We measure it and offer a retargeting that keeps planted feet planted:
//
//  - contacts: a foot is planted in a frame when its lowest site (heel, toe or ankle) is within
//    `contact_height_m` of the floor (the lowest any foot site comes in the sequence) and its
//    horizontal speed is below `contact_speed_m_s`; runs shorter than `min_contact_frames` are
//    dropped. Contacts are found on the performer's motion (its own model) when it is known, so
//    both the skating and the retargeted motion are measured on the same frames;
//  - skate: the horizontal travel of the foot's centre (mean of heel and toe) between consecutive
//    planted frames, over the planted time, in mm/s;
//  - retargeting: each contact run gets one target for the foot's heel and toe (their mean
//    positions over the run in the motion given); each frame with a planted foot is solved by
//    damped Gauss-Newton for the root position, both hips and both knees, pulling the planted
//    feet's heel and toe to their targets and every DOF to its original value, within the joint
//    limits; the correction fades out linearly over `blend_frames` on either side of a run.

#include <array>
#include <vector>

#include "mmt/body/body_model.h"

namespace mmt::motion {

struct FootContactOptions {
  double contact_height_m = 0.03;
  double contact_speed_m_s = 0.5;
  int min_contact_frames = 3;
};

// contact[foot][frame], foot 0 left, 1 right.
using FootContacts = std::array<std::vector<bool>, 2>;

// Throws mmt::Error when the model lacks heel_l/r, toe_l/r or ankle_l/r sites.
FootContacts DetectFootContacts(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s,
                                const FootContactOptions& options = {});

// Per foot (0 left, 1 right) and frame: the foot's centre, the mean of its heel and toe sites.
std::array<std::vector<Eigen::Vector3d>, 2> FootCentres(const body::BodyModel& model, const std::vector<body::Pose>& poses);

struct FootSkate {
  double mm_per_s = 0;  // both feet: planted travel over planted time
  std::array<double, 2> foot_mm_per_s{};
  double planted_s = 0;  // planted time, both feet summed
  int planted_frames = 0;
};

FootSkate MeasureFootSkate(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s, const FootContacts& contacts);

struct FootPlantOptions {
  int iterations = 12;
  double dof_weight = 0.005;  // pull of each DOF to its original value (per radian, per metre)
  int blend_frames = 4;
};

struct FootPlantReport {
  int solved_frames = 0;
  double residual_mm_max = 0;  // largest distance of a planted heel or toe from its target after solving
};

std::vector<body::Pose> RetargetFootPlants(const body::BodyModel& model, const std::vector<body::Pose>& poses, const FootContacts& contacts,
                                           const FootPlantOptions& options = {}, FootPlantReport* report = nullptr);

}  // namespace mmt::motion
