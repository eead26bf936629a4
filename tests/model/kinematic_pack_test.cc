// A model build's steps as bytes (model/kinematic.h, for the ranks of a job): the turntable's
// refined hull and one joint's exercise come back exactly, field by field, and bytes that are
// not what Pack wrote are refused.

#include <gtest/gtest.h>

#include "mmt/core/error.h"
#include "mmt/model/kinematic.h"

namespace mmt {
namespace {

TEST(KinematicPack, ATurntableComesBackExactly) {
  model::ModelTurntable tt;
  tt.surface.points = {{0.1f, 0.2f, 0.3f}, {-1.0f, 1e-7f, 2.5f}};
  tt.surface.normals = {{0, 0, 1}, {1, 0, 0}};
  tt.surface.colors = {{1, 2, 3}, {250, 128, 0}};
  tt.surface.seen_by = {3, 0};
  tt.surface.voxels = {{1, 2, 3}, {-4, 5, 6}};
  tt.refined = hull::OccupancyGrid(Eigen::Vector3d(-1, -1.25, 0.001), 0.0075, 7, 5, 3);
  tt.refined.Set(1, 2, 1);
  tt.refined.Set(6, 4, 2);
  tt.ms = 1234.5678;
  const model::ModelTurntable b = model::UnpackTurntable(model::PackTurntable(tt));
  EXPECT_EQ(b.surface.points, tt.surface.points);
  EXPECT_EQ(b.surface.normals, tt.surface.normals);
  EXPECT_EQ(b.surface.colors, tt.surface.colors);
  EXPECT_EQ(b.surface.seen_by, tt.surface.seen_by);
  EXPECT_EQ(b.surface.voxels, tt.surface.voxels);
  EXPECT_EQ(b.refined.origin, tt.refined.origin);
  EXPECT_EQ(b.refined.voxel, tt.refined.voxel);
  EXPECT_EQ(b.refined.nx, 7);
  EXPECT_EQ(b.refined.nz, 3);
  EXPECT_EQ(b.refined.bits, tt.refined.bits);
  EXPECT_TRUE(b.refined.Get(6, 4, 2));
  EXPECT_EQ(b.ms, tt.ms);
}

TEST(KinematicPack, AnExerciseComesBackExactlyAndOtherBytesAreRefused) {
  model::ExerciseResult e;
  e.sequence = "exercise_elbow_l";
  e.joint = body::kElbowL;
  e.hinge = true;
  e.frames = 3;
  e.exercise_from_model = Rigid3d(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.1, -0.2, 0.3));
  e.base_motions = {Rigid3d::Identity(), Rigid3d::Translation(Eigen::Vector3d(1e-9, 0, 0))};
  e.moving_motions = {Rigid3d::Translation(Eigen::Vector3d(0, 2, 0))};
  e.angle_deg = {0, 12.5, -3.25};
  e.centre = Eigen::Vector3d(0.18, 0.02, 1.31);
  e.centre_cov = Eigen::Matrix3d::Identity() * 1e-8;
  e.centre_std_mm = 0.7;
  e.ill_conditioned = true;
  e.axis = Eigen::Vector3d(0, 1, 0);
  e.axis_spread_deg = 0.4;
  e.moving = {0, 1, 1, 0};
  e.evidence = {0.5f, -1.5f, 2.0f, 0.0f};
  e.alternations = 2;
  e.label_changes = {17, 3};
  e.placement_cost_px = 1.25;
  e.ms = 2987.0;
  e.timings_ms = {{"segment", 12}, {"solve", 34.5}};
  e.message = "fine";
  const std::string bytes = model::PackExercise(e);
  const model::ExerciseResult b = model::UnpackExercise(bytes);
  EXPECT_EQ(b.sequence, e.sequence);
  EXPECT_EQ(b.joint, e.joint);
  EXPECT_EQ(b.hinge, e.hinge);
  EXPECT_EQ(b.frames, e.frames);
  EXPECT_EQ(b.exercise_from_model.translation, e.exercise_from_model.translation);
  ASSERT_EQ(b.base_motions.size(), 2u);
  EXPECT_EQ(b.base_motions[1].translation, e.base_motions[1].translation);
  ASSERT_EQ(b.moving_motions.size(), 1u);
  EXPECT_EQ(b.moving_motions[0].rotation, e.moving_motions[0].rotation);
  EXPECT_EQ(b.angle_deg, e.angle_deg);
  EXPECT_EQ(b.centre, e.centre);
  EXPECT_EQ(b.centre_cov, e.centre_cov);
  EXPECT_EQ(b.centre_std_mm, e.centre_std_mm);
  EXPECT_EQ(b.ill_conditioned, e.ill_conditioned);
  EXPECT_EQ(b.axis, e.axis);
  EXPECT_EQ(b.axis_spread_deg, e.axis_spread_deg);
  EXPECT_EQ(b.moving, e.moving);
  EXPECT_EQ(b.evidence, e.evidence);
  EXPECT_EQ(b.alternations, e.alternations);
  EXPECT_EQ(b.label_changes, e.label_changes);
  EXPECT_EQ(b.placement_cost_px, e.placement_cost_px);
  EXPECT_EQ(b.ms, e.ms);
  EXPECT_EQ(b.timings_ms, e.timings_ms);
  EXPECT_EQ(b.message, e.message);
  EXPECT_THROW(model::UnpackExercise(bytes.substr(0, bytes.size() - 2)), std::exception);  // cut short
  EXPECT_THROW(model::UnpackExercise(bytes + "x"), Error);  // bytes left over
}

}  // namespace
}  // namespace mmt
