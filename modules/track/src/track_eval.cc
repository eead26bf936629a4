// Tracked motions against the synthetic world's truth.

#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/core/rotation.h"
#include "mmt/track/track.h"

namespace mmt::track {

namespace fs = std::filesystem;

bool EvaluateAgainstTruth(const TrackModel& model, const TrackSummary& summary, const fs::path& capture_dir, const std::string& sequence,
                          TrackAccuracy* out) {
  const fs::path truth = capture::TruthDir(capture_dir);
  const fs::path poses = truth / sequence / "poses.csv";
  if (!fs::exists(truth / "model.yaml") || !fs::exists(poses)) return false;
  const body::BodyModel true_model = body::ReadBodyModel(truth / "model.yaml");
  TrackAccuracy acc;
  double angle_sum = 0;
  int angle_n = 0;
  for (const FrameFit& f : summary.frames) {
    body::Pose tq;
    if (!body::ReadPoseRow(poses, f.frame, &tq)) return false;
    const auto tj = body::JointPositions(true_model, tq);
    const auto ej = body::JointPositions(model.body, f.pose);
    const auto tp = body::WorldFromParts(true_model, tq);
    const auto ep = body::WorldFromParts(model.body, f.pose);
    const Eigen::Vector3d troot = tp[body::kTorso] * true_model.root_in_rest;
    const Eigen::Vector3d eroot = ep[body::kTorso] * model.body.root_in_rest;
    double e = (troot - eroot).norm();
    for (int j = 0; j < body::kNumJoints; ++j) {
      const double d = (tj[j] - ej[j]).norm();
      acc.joint_err_mm[j] += 1000 * d;
      e += d;
    }
    e = 1000 * e / (body::kNumJoints + 1);
    acc.frame_mpjpe_mm.push_back(e);
    acc.mpjpe_mm += e;
    acc.mpjpe_mm_max = std::max(acc.mpjpe_mm_max, e);
    angle_sum += RotationAngleBetween(tp[body::kTorso].rotation, ep[body::kTorso].rotation);
    ++angle_n;
    for (int j = 0; j < body::kNumJoints; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      const Eigen::Matrix3d tl = tp[info.parent_part].rotation.transpose() * tp[info.child_part].rotation;
      const Eigen::Matrix3d el = ep[info.parent_part].rotation.transpose() * ep[info.child_part].rotation;
      angle_sum += RotationAngleBetween(tl, el);
      ++angle_n;
    }
    ++acc.frames;
  }
  if (acc.frames) {
    acc.mpjpe_mm /= acc.frames;
    for (double& j : acc.joint_err_mm) j /= acc.frames;
  }
  acc.angle_err_deg = angle_n ? angle_sum / angle_n * 180.0 / M_PI : 0.0;
  *out = acc;
  return true;
}

}  // namespace mmt::track
