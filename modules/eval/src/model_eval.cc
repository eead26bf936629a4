#include "mmt/eval/model_eval.h"

#include <algorithm>
#include <cmath>

#include "mmt/align/nearest.h"
#include "mmt/body/model_io.h"
#include "mmt/core/error.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::eval {

void TrueJoints(const capture::CaptureFolder& cap, const std::string& seq, std::array<Eigen::Vector3d, body::kNumJoints>* centres,
                std::array<Eigen::Vector3d, body::kNumJoints>* axes) {
  const auto truth = cap.dir() / "truth";
  const body::BodyModel model = body::ReadBodyModel(truth / "model.yaml");
  body::Pose pose;
  if (!body::ReadPoseRow(truth / seq / "poses.csv", 0, &pose)) {
    throw InputError((truth / seq / "poses.csv").string(), 0, "frame", "no row for frame 0 (no truth to compare with)");
  }
  const auto parts = body::WorldFromParts(model, pose);
  for (int j = 0; j < body::kNumJoints; ++j) {
    const Rigid3d& parent = parts[body::JointTable(j).parent_part];
    (*centres)[j] = parent * model.joint_in_rest[j];
    (*axes)[j] = parent.rotation * model.HingeAxis(j);
  }
}

std::vector<int> TrueLabels(const capture::CaptureFolder& cap, const std::string& seq, const std::vector<Eigen::Vector3f>& points) {
  // The posed true surface's faces, sampled on a barycentric grid.
  const auto ply = cap.dir() / "truth" / seq / "surface_000000.ply";
  raster::MeshAttributes attr;
  const raster::TriangleMesh mesh = raster::ReadPly(ply, &attr);
  const auto it = attr.face_uchar.find("part");
  if (it == attr.face_uchar.end()) throw InputError(ply.string(), 0, "part", "no face property 'part'");
  std::vector<Eigen::Vector3f> samples;
  std::vector<uint8_t> sample_part;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto& t = mesh.faces[f];
    const Eigen::Vector3f A = mesh.vertices[t[0]], B = mesh.vertices[t[1]], C = mesh.vertices[t[2]];
    for (int u = 0; u <= 3; ++u) {
      for (int v = 0; u + v <= 3; ++v) {
        const float s = (u + 0.5f) / 4.5f, r = (v + 0.5f) / 4.5f;
        samples.push_back(A + s * (B - A) + r * (C - A));
        sample_part.push_back(it->second[f]);
      }
    }
  }
  const align::NearestIndex index(samples);
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(points, &nn, &d2);
  std::vector<int> out(points.size(), -1);
  for (size_t i = 0; i < nn.size(); ++i) {
    if (nn[i] >= 0) out[i] = sample_part[nn[i]];
  }
  return out;
}

ModelAccuracy EvaluateKinematicModel(const capture::CaptureFolder& cap, const model::KinematicModel& m, const std::string& seq) {
  ModelAccuracy a;
  std::array<Eigen::Vector3d, body::kNumJoints> centres, axes;
  TrueJoints(cap, seq, &centres, &axes);
  int hinges = 0;
  for (int j = 0; j < body::kNumJoints; ++j) {
    a.joint_err_mm[j] = (m.body.joint_in_rest[j] - centres[j]).norm() * 1000.0;
    a.joint_err_mm_mean += a.joint_err_mm[j] / body::kNumJoints;
    a.joint_err_mm_max = std::max(a.joint_err_mm_max, a.joint_err_mm[j]);
    if (body::JointTable(j).dof != 1) continue;
    const double c = std::clamp(m.body.HingeAxis(j).normalized().dot(axes[j].normalized()), -1.0, 1.0);
    a.hinge_err_deg[j] = std::acos(c) * 180.0 / M_PI;
    a.hinge_err_deg_mean += a.hinge_err_deg[j];
    a.hinge_err_deg_max = std::max(a.hinge_err_deg_max, a.hinge_err_deg[j]);
    ++hinges;
  }
  a.hinge_err_deg_mean /= std::max(1, hinges);

  const std::vector<int> truth_label = TrueLabels(cap, seq, m.surface.points);
  std::array<int, body::kNumParts> total{}, right{};
  int correct = 0;
  for (size_t i = 0; i < truth_label.size(); ++i) {
    const int truth = truth_label[i];
    if (truth < 0) continue;
    ++total[truth];
    ++a.confusion[truth][m.labels[i]];
    if (m.labels[i] == truth) ++right[truth], ++correct;
  }
  a.label_accuracy = truth_label.empty() ? 0.0 : static_cast<double>(correct) / truth_label.size();
  for (int p = 0; p < body::kNumParts; ++p) a.part_accuracy[p] = total[p] ? static_cast<double>(right[p]) / total[p] : 0.0;
  return a;
}

}  // namespace mmt::eval
