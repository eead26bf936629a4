#pragma once
// Accuracy of a kinematic model against the synthetic world's truth (<capture>/truth/model.yaml,
// truth/<turntable>/poses.csv and surface_000000.ply): the model's rest frame is the turntable's
// frame 0, where the truth is posed by its first row.

#include <array>
#include <string>

#include "mmt/body/body_model.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/model/kinematic.h"

namespace mmt::eval {

struct ModelAccuracy {
  std::array<double, body::kNumJoints> joint_err_mm{};
  std::array<double, body::kNumJoints> hinge_err_deg{};  // hinges only (0 for ball joints)
  double joint_err_mm_mean = 0, joint_err_mm_max = 0;
  double hinge_err_deg_mean = 0, hinge_err_deg_max = 0;
  double label_accuracy = 0;  // share of surface points labelled as the truth
  std::array<double, body::kNumParts> part_accuracy{};  // per true part: share of its points labelled so
  std::array<std::array<int, body::kNumParts>, body::kNumParts> confusion{};  // [true][estimated] points
};

ModelAccuracy EvaluateKinematicModel(const capture::CaptureFolder& capture, const model::KinematicModel& model,
                                     const std::string& turntable_sequence = "turntable");

// The true part of each point (model frame): that of the nearest point of the true surface at the
// turntable's frame 0; -1 where there is none.
std::vector<int> TrueLabels(const capture::CaptureFolder& capture, const std::string& turntable_sequence, const std::vector<Eigen::Vector3f>& points);

// The true joint centres and hinge axes at the turntable's frame 0 (world = model frame).
void TrueJoints(const capture::CaptureFolder& capture, const std::string& turntable_sequence, std::array<Eigen::Vector3d, body::kNumJoints>* centres,
                std::array<Eigen::Vector3d, body::kNumJoints>* axes);

}  // namespace mmt::eval
