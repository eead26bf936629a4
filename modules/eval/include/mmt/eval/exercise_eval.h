#pragma once
// Accuracy of one joint's exercise estimate (model::EstimateJoint, `mmt model joint`) against the
// synthetic world's truth (<capture>/truth/model.yaml, truth/<sequence>/poses.csv and the
// turntable's): the joint's angle and the motions of the moving part and of the rest per frame,
// the centre and hinge axis, and the moving set against the joint's true subtree.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/rigid.h"
#include "mmt/model/articulated.h"

namespace mmt::eval {

// The true motions of the joint's moving part and of the rest (its parent part) per frame of the
// exercise, relative to frame 0, as ExerciseResult's base_motions and moving_motions are.
struct ExerciseMotions {
  std::vector<Rigid3d> base, moving;
  std::vector<double> angle_deg;  // the joint's rotation: a hinge's signed angle, a ball joint's magnitude
};
ExerciseMotions TrueExerciseMotions(const capture::CaptureFolder& capture, const std::string& sequence, int joint);

struct ExerciseFrameAccuracy {
  double true_angle_deg = NAN;
  double relative_err_deg = NAN;  // the moving part's rotation relative to the rest, against the truth's
  double base_err_deg = NAN;  // the rest's rotation against the truth's
  double centre_moved_mm = NAN;  // how far the relative motion's error moves the true centre
};

struct ExerciseAccuracy {
  std::vector<ExerciseFrameAccuracy> frames;
  Eigen::Vector3d true_centre = Eigen::Vector3d::Zero();  // model frame (the turntable's frame 0)
  double centre_err_mm = NAN;
  double axis_err_deg = NAN;  // hinges only
  // The moving set against the joint's true subtree (points of the model surface).
  int moving_right = 0, moving_wrong = 0, still_wrong = 0;
  // Points near the joint (within options.joint_plane_radius_m of the estimated centre) whose
  // evidence is below options.segment_px: how many, their labels right, their evidence's sign
  // right, and how many have none at all.
  int unclear = 0, unclear_label_right = 0, unclear_sign_right = 0, unclear_zero = 0;
  Eigen::Vector3d moving_centroid = Eigen::Vector3d::Zero(), still_wrong_centroid = Eigen::Vector3d::Zero();
  std::array<int, body::kNumParts> moving_by_true_part{};  // moving points by their true part
  std::array<double, body::kNumParts> evidence_mean{};  // per true part: mean evidence, pixels
  std::array<int, body::kNumParts> evidence_moves{}, evidence_stays{};  // ... points beyond +1 / -1 px
};

ExerciseAccuracy EvaluateExercise(const capture::CaptureFolder& capture, const std::string& sequence, int joint, const model::ModelSurface& model,
                                  const model::ExerciseResult& result, const model::ExerciseOptions& options,
                                  const std::string& turntable_sequence = "turntable");

}  // namespace mmt::eval
