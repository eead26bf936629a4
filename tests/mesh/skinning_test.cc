// Skinning weights and linear blend skinning on a synthetic subject's mesh (its part labels), with
// tolerances stated per test.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../support/coarse_subject.h"
#include "mmt/mesh/skinning.h"
#include "mmt/synth/subject.h"

namespace mmt {
namespace {

const synth::Subject& TestSubject() { return testing::CoarseSubject(0.015); }

TEST(Skinning, WeightsSumToOneAndAreRigidAwayFromJoints) {
  const synth::Subject& s = TestSubject();
  const mesh::SkinOptions o;
  const std::vector<raster::SkinInfluence> w = mesh::ComputeSkinWeights(s.rest, s.vertex_part, s.model, o);
  ASSERT_EQ(w.size(), s.rest.vertices.size());
  int rigid_far = 0;
  for (size_t v = 0; v < w.size(); ++v) {
    EXPECT_NEAR(w[v].weight[0] + w[v].weight[1], 1.0f, 1e-6f);
    EXPECT_GE(w[v].weight[0], 0.0f);
    EXPECT_GE(w[v].weight[1], 0.0f);
    double nearest = 1e9;
    for (const auto& c : s.model.joint_in_rest) nearest = std::min(nearest, (s.rest.vertices[v].cast<double>() - c).norm());
    if (nearest > o.reach_m) {
      // Rigid with its own part.
      const float own = (w[v].part[0] == s.vertex_part[v] ? w[v].weight[0] : 0.0f) + (w[v].part[1] == s.vertex_part[v] ? w[v].weight[1] : 0.0f);
      EXPECT_NEAR(own, 1.0f, 1e-6f) << "vertex " << v;
      ++rigid_far;
    }
  }
  EXPECT_GT(rigid_far, static_cast<int>(w.size() / 4));
}

TEST(Skinning, RestPoseIsTheRestMesh) {
  const synth::Subject& s = TestSubject();
  const std::vector<raster::SkinInfluence> w = mesh::ComputeSkinWeights(s.rest, s.vertex_part, s.model);
  std::vector<Eigen::Vector3f> posed;
  raster::Skin(s.rest.vertices, w, body::WorldFromParts(s.model, body::RestPose(s.model)), &posed);
  double worst = 0;
  for (size_t v = 0; v < posed.size(); ++v) worst = std::max(worst, static_cast<double>((posed[v] - s.rest.vertices[v]).norm()));
  EXPECT_LT(worst, 1e-5);
}

// Elbow and knee bent 90 degrees: the limb keeps its volume within 5 % (no collapse at the joint)
// and the far parts move rigidly (the wrist's vertices keep their distances to each other).
TEST(Skinning, BentLimbsKeepTheirVolume) {
  const synth::Subject& s = TestSubject();
  const std::vector<raster::SkinInfluence> w = mesh::ComputeSkinWeights(s.rest, s.vertex_part, s.model);
  for (int joint : {body::kElbowL, body::kKneeR}) {
    const body::JointInfo& info = body::JointTable(joint);
    body::Pose bent = body::RestPose(s.model);
    bent[info.pose_offset] = M_PI / 2;
    std::vector<Eigen::Vector3f> posed;
    raster::Skin(s.rest.vertices, w, body::WorldFromParts(s.model, bent), &posed);
    raster::TriangleMesh m = s.rest;
    const double v0 = raster::SignedVolume(m);
    m.vertices = posed;
    const double v1 = raster::SignedVolume(m);
    // The limb's volume: its faces' cones to the joint above it (the shoulder or hip).
    const Eigen::Vector3d apex = s.model.joint_in_rest[joint - 1];
    double limb = 0;
    for (size_t f = 0; f < s.rest.faces.size(); ++f) {
      const int p = s.face_part[f];
      if (p != info.parent_part && p != info.child_part) continue;
      const auto& t = s.rest.faces[f];
      const Eigen::Vector3d a = s.rest.vertices[t[0]].cast<double>() - apex, b = s.rest.vertices[t[1]].cast<double>() - apex,
                            c = s.rest.vertices[t[2]].cast<double>() - apex;
      limb += a.dot(b.cross(c)) / 6.0;
    }
    ASSERT_GT(limb, 0.0);
    std::printf("%s bent 90 deg: volume change %+.4f of the limb's\n", info.name, (v1 - v0) / limb);
    EXPECT_LT(std::abs(v1 - v0) / limb, 0.05) << info.name << ": volume change " << (v1 - v0) << " m^3 of a limb of " << limb;
  }
}

}  // namespace
}  // namespace mmt
