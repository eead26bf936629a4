#include "mmt/eval/exercise_eval.h"

#include <Eigen/Cholesky>
#include <algorithm>

#include "mmt/body/model_io.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/eval/model_eval.h"

namespace mmt::eval {

namespace {

double AngleBetweenDeg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) { return RotationToAngleAxis(a * b.transpose()).norm() * 180 / M_PI; }

// Whether `part` lies in the subtree the joint moves.
bool MovesWith(int part, int joint) {
  for (int q = part; q > 0; q = body::PartParent(q))
    if (q == body::JointTable(joint).child_part) return true;
  return false;
}

}  // namespace

ExerciseMotions TrueExerciseMotions(const capture::CaptureFolder& cap, const std::string& sequence, int joint) {
  const auto truth = cap.dir() / "truth";
  const body::BodyModel model = body::ReadBodyModel(truth / "model.yaml");
  const auto csv = truth / sequence / "poses.csv";
  const body::JointInfo& info = body::JointTable(joint);
  ExerciseMotions m;
  body::Pose p0, p;
  if (!body::ReadPoseRow(csv, 0, &p0)) throw InputError(csv.string(), 0, "frame", "no row for frame 0 (no truth to compare with)");
  const auto w0 = body::WorldFromParts(model, p0);
  for (int f = 0; body::ReadPoseRow(csv, f, &p); ++f) {
    const auto w = body::WorldFromParts(model, p);
    m.base.push_back(w[info.parent_part] * w0[info.parent_part].Inverse());
    m.moving.push_back(w[info.child_part] * w0[info.child_part].Inverse());
    m.angle_deg.push_back((info.dof == 1 ? p[info.pose_offset] : p.segment<3>(info.pose_offset).norm()) * 180 / M_PI);
  }
  return m;
}

ExerciseAccuracy EvaluateExercise(const capture::CaptureFolder& cap, const std::string& sequence, int joint, const model::ModelSurface& surface,
                                  const model::ExerciseResult& r, const model::ExerciseOptions& options, const std::string& turntable) {
  ExerciseAccuracy a;
  const ExerciseMotions truth = TrueExerciseMotions(cap, sequence, joint);
  const int F = std::min<int>(r.frames, static_cast<int>(truth.base.size()));
  // The true centre in exercise coordinates: the point the true relative motions all keep
  // (least squares of (I - R_f) c = t_f).
  std::vector<Rigid3d> gt(F);
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Eigen::Vector3d Atb = Eigen::Vector3d::Zero();
  for (int f = 0; f < F; ++f) {
    gt[f] = truth.base[f].Inverse() * truth.moving[f];
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - gt[f].rotation;
    AtA += A.transpose() * A;
    Atb += A.transpose() * gt[f].translation;
  }
  const Eigen::Vector3d ct = AtA.ldlt().solve(Atb);
  a.frames.resize(r.frames);
  for (int f = 0; f < F; ++f) {
    ExerciseFrameAccuracy& e = a.frames[f];
    e.true_angle_deg = truth.angle_deg[f];
    if (f >= static_cast<int>(r.base_motions.size()) || f >= static_cast<int>(r.moving_motions.size())) continue;
    const Rigid3d rel = r.base_motions[f].Inverse() * r.moving_motions[f];
    e.relative_err_deg = AngleBetweenDeg(gt[f].rotation, rel.rotation);
    e.base_err_deg = AngleBetweenDeg(truth.base[f].rotation, r.base_motions[f].rotation);
    const Rigid3d err = gt[f].Inverse() * rel;
    e.centre_moved_mm = (err * ct - ct).norm() * 1000;
  }

  std::array<Eigen::Vector3d, body::kNumJoints> centres, axes;
  TrueJoints(cap, turntable, &centres, &axes);
  a.true_centre = centres[joint];
  a.centre_err_mm = (centres[joint] - r.centre).norm() * 1000;
  if (body::JointTable(joint).dof == 1) a.axis_err_deg = std::acos(std::clamp(axes[joint].dot(r.axis), -1.0, 1.0)) * 180 / M_PI;

  const std::vector<int> part = TrueLabels(cap, turntable, surface.points);
  if (r.moving.size() != part.size() || r.evidence.size() != part.size()) {
    throw Error("evaluate exercise: the result's labels (" + std::to_string(r.moving.size()) + ") are not the model surface's points (" +
                std::to_string(part.size()) + ")");
  }
  int n_moving = 0, n_still_wrong = 0;
  std::array<int, body::kNumParts> count{};
  for (size_t i = 0; i < part.size(); ++i) {
    const bool in = part[i] >= 0 && MovesWith(part[i], joint);
    const bool moving = r.moving[i] != 0;
    const Eigen::Vector3d p = surface.points[i].cast<double>();
    a.moving_right += in && moving;
    a.moving_wrong += !in && moving;
    a.still_wrong += in && !moving;
    if (moving) a.moving_centroid += p, ++n_moving;
    if (in && !moving) a.still_wrong_centroid += p, ++n_still_wrong;
    if (std::abs(r.evidence[i]) <= options.segment_px && (p - r.centre).norm() <= options.joint_plane_radius_m) {
      ++a.unclear;
      a.unclear_label_right += moving == in;
      a.unclear_sign_right += (r.evidence[i] > 0) == in;
      a.unclear_zero += r.evidence[i] == 0;
    }
    if (part[i] < 0) continue;
    if (moving) ++a.moving_by_true_part[part[i]];
    a.evidence_mean[part[i]] += r.evidence[i];
    ++count[part[i]];
    a.evidence_moves[part[i]] += r.evidence[i] > 1;
    a.evidence_stays[part[i]] += r.evidence[i] < -1;
  }
  if (n_moving > 0) a.moving_centroid /= n_moving;
  if (n_still_wrong > 0) a.still_wrong_centroid /= n_still_wrong;
  for (int q = 0; q < body::kNumParts; ++q)
    if (count[q] > 0) a.evidence_mean[q] /= count[q];
  return a;
}

}  // namespace mmt::eval
