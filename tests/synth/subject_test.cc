#include "mmt/synth/subject.h"

#include <gtest/gtest.h>

#include <map>

namespace mmt::synth {
namespace {

// Coarser than the defaults so the suite stays fast; the structure is the same.
Subject Coarse(const std::string& name) {
  SubjectSpec s = BuiltinSubject(name);
  s.cell_m = 0.014;
  s.target_edge_m = 0.022;
  return MakeSubject(s);
}

class Subjects : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    for (const auto& n : BuiltinSubjectNames()) subjects_[n] = new Subject(Coarse(n));
  }
  static void TearDownTestSuite() {
    for (auto& [n, s] : subjects_) delete s;
  }
  static std::map<std::string, Subject*> subjects_;
};
std::map<std::string, Subject*> Subjects::subjects_;

TEST_F(Subjects, AreClosedOrientedManifolds) {
  for (const auto& [name, s] : subjects_) {
    const raster::ManifoldReport r = raster::CheckManifold(s->rest);
    EXPECT_TRUE(r.closed) << name;
    EXPECT_TRUE(r.manifold) << name;
    EXPECT_TRUE(r.oriented) << name;
    EXPECT_EQ(r.components, 1) << name;
    EXPECT_GT(raster::SignedVolume(s->rest), 0.0) << name << ": faces point outwards";
  }
}

TEST_F(Subjects, DifferInHeightBuildAndVolume) {
  std::map<std::string, double> height, volume;
  for (const auto& [name, s] : subjects_) {
    float lo = 1e9f, hi = -1e9f;
    for (const auto& v : s->rest.vertices) {
      lo = std::min(lo, v.z());
      hi = std::max(hi, v.z());
    }
    height[name] = hi - lo;
    volume[name] = raster::SignedVolume(s->rest);
    EXPECT_NEAR(lo, 0.0, 0.01) << name << ": soles on the floor";
  }
  EXPECT_NEAR(height["subject1"], 1.78, 0.03);
  EXPECT_NEAR(height["subject2"], 1.60, 0.03);
  EXPECT_NEAR(height["subject3"], 1.93, 0.03);
  // Plausible body volumes (density ~1 kg/l): 45-110 litres, heavier for the tall broad subject.
  for (const auto& [name, v] : volume) {
    EXPECT_GT(v, 0.030) << name;
    EXPECT_LT(v, 0.120) << name;
  }
  EXPECT_GT(volume["subject3"], 1.3 * volume["subject1"]);
  EXPECT_LT(volume["subject2"], volume["subject1"]);
}

TEST_F(Subjects, JointsSitInsideTheSurface) {
  for (const auto& [name, s] : subjects_) {
    for (int j = 0; j < body::kNumJoints; ++j) {
      EXPECT_LT(s->Implicit(s->model.joint_in_rest[j]), -0.01) << name << " " << body::JointTable(j).name;
    }
    EXPECT_LT(s->Implicit(s->model.root_in_rest), -0.05) << name;
  }
}

TEST_F(Subjects, SkinWeightsAreRigidAwayFromJointsAndBlendAcrossThem) {
  for (const auto& [name, s] : subjects_) {
    int blended = 0;
    std::array<int, body::kNumJoints> blended_at{};
    for (size_t v = 0; v < s->skin.size(); ++v) {
      const raster::SkinInfluence& w = s->skin[v];
      EXPECT_NEAR(w.weight[0] + w.weight[1], 1.0f, 1e-6f);
      EXPECT_GE(w.weight[0], w.weight[1]);
      if (w.weight[1] > 0.1f) {
        ++blended;
        // Blending only between a part and its parent or child, near the joint between them.
        const int a = w.part[0], b = w.part[1];
        const int child = body::PartParent(a) == b ? a : b;
        ASSERT_TRUE(body::PartParent(a) == b || body::PartParent(b) == a) << name;
        const int j = body::PartJoint(child);
        const double d = (s->rest.vertices[v].cast<double>() - s->model.joint_in_rest[j]).norm();
        EXPECT_LT(d, 0.2) << name << ": blended vertex far from " << body::JointTable(j).name;
        ++blended_at[j];
      }
    }
    EXPECT_GT(blended, 0) << name;
    EXPECT_LT(blended, static_cast<int>(s->skin.size()) / 2) << name << ": most vertices are rigid";
    for (int j = 0; j < body::kNumJoints; ++j) EXPECT_GT(blended_at[j], 5) << name << " " << body::JointTable(j).name;
  }
}

TEST_F(Subjects, RestPoseSkinningIsTheRestMeshAndPartsMoveRigidly) {
  const Subject& s = *subjects_["subject1"];
  std::vector<Eigen::Vector3f> v;
  PoseSurface(s, body::RestPose(s.model), &v);
  for (size_t i = 0; i < v.size(); ++i) EXPECT_LT((v[i] - s.rest.vertices[i]).norm(), 1e-6f);
  body::Pose p = body::RestPose(s.model);
  p[body::JointTable(body::kElbowL).pose_offset] = 1.4;
  PoseSurface(s, p, &v);
  const Eigen::Vector3d elbow = body::JointPositions(s.model, p)[body::kElbowL];
  int rigid = 0;
  for (size_t i = 0; i < v.size(); ++i) {
    if (s.skin[i].part[0] == body::kLowerArmL && s.skin[i].weight[0] == 1.0f) {
      const double before = (s.rest.vertices[i].cast<double>() - s.model.joint_in_rest[body::kElbowL]).norm();
      EXPECT_NEAR((v[i].cast<double>() - elbow).norm(), before, 1e-5);
      ++rigid;
    }
  }
  EXPECT_GT(rigid, 50);
}

TEST_F(Subjects, AlbedoHasTheDetailThePaperReliesOn) {
  const Subject& s = *subjects_["subject1"];
  const AlbedoLandmarks& lm = s.landmarks;
  const float sc = lm.scale;
  // Face: the eyes' whites and irises, the mouth, skin between them.
  const Eigen::Vector3f face = lm.head + Eigen::Vector3f(0, -0.09f * sc, 0);
  const Eigen::Vector3f eye_white = s.Albedo(face + Eigen::Vector3f(0.032f * sc + 0.010f * sc, 0, 0.013f * sc), body::kTorso);
  const Eigen::Vector3f iris = s.Albedo(face + Eigen::Vector3f(0.032f * sc, 0, 0.013f * sc), body::kTorso);
  const Eigen::Vector3f mouth = s.Albedo(face + Eigen::Vector3f(0, 0, -0.052f * sc), body::kTorso);
  const Eigen::Vector3f cheek = s.Albedo(face + Eigen::Vector3f(0.05f * sc, 0, -0.03f * sc), body::kTorso);
  EXPECT_GT(eye_white.minCoeff(), 0.85f);
  EXPECT_LT(iris.maxCoeff(), 0.25f);
  EXPECT_GT(mouth.x(), 1.5f * mouth.y());
  EXPECT_NEAR(cheek.x() / cheek.z(), s.spec.clothing.skin.x() / s.spec.clothing.skin.z(), 0.1);
  // Hair above the hair line, at the back of the head.
  const Eigen::Vector3f hair = s.Albedo(lm.head + Eigen::Vector3f(0, 0.05f * sc, 0.09f * sc), body::kTorso);
  EXPECT_LT(hair.maxCoeff(), 0.3f);
  // Stripes: the shirt alternates with a period of pattern_period_m along the chest.
  const float period = static_cast<float>(s.spec.clothing.pattern_period_m);
  int changes = 0;
  bool last = false;
  for (int i = 0; i <= 80; ++i) {
    const Eigen::Vector3f p(0.0f, -0.1f, lm.chest_z + i * period / 8);
    const bool light = s.Albedo(p, body::kTorso).minCoeff() > 0.5f;
    if (i > 0 && light != last) ++changes;
    last = light;
  }
  EXPECT_NEAR(changes, 20, 1) << "two edges per period over 10 periods";
  // subject3 wears a logo on the chest: its second colour at the centre, the shirt colour beside.
  const Subject& t = *subjects_["subject3"];
  const Eigen::Vector3f logo = t.Albedo(Eigen::Vector3f(0, -0.12f, t.landmarks.chest_z), body::kTorso);
  const Eigen::Vector3f plain = t.Albedo(Eigen::Vector3f(0.11f, -0.12f, t.landmarks.chest_z - 0.1f), body::kTorso);
  EXPECT_GT(logo.x(), 0.6f);
  EXPECT_LT(plain.x(), 0.3f);
}

}  // namespace
}  // namespace mmt::synth
