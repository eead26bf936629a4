// Our BVH files as Blender's BVH importer reads them with its default settings (io_import_scene_bvh:
// scale 1.0, forward -Z, up Y): one file unit is one Blender unit (a metre), and a point (X, Y, Z)
// of the file lands at (X, -Z, Y) in Blender's Z-up scene. The armature must stand at the
// subject's true size, upright, facing -Y as Blender's characters do.

#include <gtest/gtest.h>

#include "mmt/body/body_model.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"

namespace mmt::motion {
namespace {

// Where Blender's default import puts every joint and End Site of one frame (-1: the rest pose).
std::vector<Eigen::Vector3d> BlenderPositions(const MotionClip& clip, int frame) {
  const double global_scale = 1.0;  // the importer's default
  const std::vector<Rigid3d> g = GlobalTransforms(clip, frame);
  std::vector<Eigen::Vector3d> out;
  auto to_blender = [&](const Eigen::Vector3d& p) -> Eigen::Vector3d { return Eigen::Vector3d(p.x(), -p.z(), p.y()) * global_scale; };
  for (size_t j = 0; j < clip.joints.size(); ++j) {
    out.push_back(to_blender(g[j].translation));
    if (clip.joints[j].has_end_site) out.push_back(to_blender(g[j] * clip.joints[j].end_site));
  }
  return out;
}

TEST(BlenderImport, ArmatureStandsAtTheSubjectsHeight) {
  for (double height : {1.55, 1.75, 1.92}) {
    body::BodyDimensions dims;
    dims.height_m = height;
    const body::BodyModel m = body::MakeBodyModel(dims, "h");
    // Written as every mmt command writes a BVH (default options), read back as text.
    const MotionClip clip = ParseBvh(FormatBvh(ModelMotionToClip(m, {body::RestPose(m)}, 1.0 / 30)), "rest.bvh");
    double top = -1e9, bottom = 1e9;
    for (const Eigen::Vector3d& p : BlenderPositions(clip, 0)) {
      top = std::max(top, p.z());
      bottom = std::min(bottom, p.z());
    }
    // The head's End Site is the top of the head (the subject's height within its 0.1 % of model
    // geometry); the lowest point is an ankle, 3.9 % of the height above the floor.
    EXPECT_NEAR(top, height, 0.01) << "height " << height << " m";
    EXPECT_NEAR(bottom, 0.039 * height, 0.01) << "height " << height << " m";
  }
}

TEST(BlenderImport, EveryJointLandsWhereOurWorldHasIt) {
  const body::BodyModel m = body::DefaultBodyModel();
  body::Pose p = body::RestPose(m);
  p.head<3>() += Eigen::Vector3d(0.4, -0.7, 0.05);
  p[5] = 0.8;  // turned about Z
  p[6] = -0.6;  // shoulder_l
  p[17] = 1.1;  // knee_l
  const MotionClip clip = ParseBvh(FormatBvh(ModelMotionToClip(m, {p}, 1.0 / 30)), "pose.bvh");
  const std::vector<Rigid3d> g = GlobalTransforms(clip, 0);
  const auto joints = body::JointPositions(m, p);
  for (int part = 1; part < body::kNumParts; ++part) {
    const Eigen::Vector3d file = g[clip.FindJoint(body::PartName(part))].translation;
    const Eigen::Vector3d blender(file.x(), -file.z(), file.y());
    EXPECT_LT((blender - joints[body::PartJoint(part)]).norm(), 1e-9) << body::PartName(part);
  }
  // Facing -Y (Blender's front view looks along +Y at the face): the subject's left (+X in our
  // world) is Blender's +X at rest.
  const MotionClip rest = ParseBvh(FormatBvh(ModelMotionToClip(m, {body::RestPose(m)}, 1.0 / 30)), "rest.bvh");
  const auto r = GlobalTransforms(rest, 0);
  EXPECT_GT(r[rest.FindJoint("upper_arm_l")].translation.x(), 0.1);
  EXPECT_LT(r[rest.FindJoint("upper_arm_r")].translation.x(), -0.1);
}

}  // namespace
}  // namespace mmt::motion
