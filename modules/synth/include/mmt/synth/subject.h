#pragma once
// Synthetic subjects: a person as a smooth implicit surface (blended round cones and ellipsoids
// around the 22-DOF skeleton) polygonised into a closed 2-manifold mesh, with per-vertex skinning
// weights on the nine parts and an albedo that is a function of the rest-pose surface point, so
// that any subject in any pose is rendered exactly (docs/synthetic_world.md).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/raster/mesh.h"
#include "mmt/raster/skinned_mesh.h"

namespace mmt::synth {

// Girths (metres, for a 1.75 m subject; scaled with height) of the body's pieces.
struct BodyShape {
  double chest_half_width = 0.155, chest_half_depth = 0.105;
  double waist_half_width = 0.135, waist_half_depth = 0.095;
  double hip_half_width = 0.165, hip_half_depth = 0.11;
  double head_half_width = 0.075, head_half_depth = 0.092, head_half_height = 0.112;
  double neck_radius = 0.055;
  double upper_arm_radius = 0.048, elbow_radius = 0.038, wrist_radius = 0.028;
  double hand_half_width = 0.044, hand_half_thickness = 0.018;
  double thigh_radius = 0.085, knee_radius = 0.055, ankle_radius = 0.036;
  double foot_half_width = 0.045, foot_half_height = 0.035;
  double girth_scale = 1.0;  // multiplies every radius of the trunk and limbs
};

enum class Pattern { kPlain, kStripes, kChecks, kLogo };

// What a subject wears; every colour is linear RGB in [0, 1].
struct Clothing {
  Eigen::Vector3f skin = Eigen::Vector3f(0.80f, 0.62f, 0.50f);
  Eigen::Vector3f hair = Eigen::Vector3f(0.15f, 0.10f, 0.06f);
  Eigen::Vector3f shirt = Eigen::Vector3f(0.10f, 0.18f, 0.45f);
  Eigen::Vector3f shirt_second = Eigen::Vector3f(0.92f, 0.92f, 0.90f);  // stripes, checks, logo
  Pattern shirt_pattern = Pattern::kStripes;
  double pattern_period_m = 0.02;  // stripe or check period (1-2 cm)
  double sleeve_length = 0.45;  // fraction of the upper arm (0: sleeveless) up to 1 + fraction of the forearm
  Eigen::Vector3f trousers = Eigen::Vector3f(0.12f, 0.20f, 0.40f);
  bool denim = true;  // a diagonal twill in the trousers
  double trouser_length = 1.0;  // fraction of the shank (0: shorts at the knee)
  Eigen::Vector3f shoes = Eigen::Vector3f(0.25f, 0.15f, 0.08f);
  double hair_line = 0.35;  // height of the hair line on the forehead, fraction of head half height
  double hair_length = 0.0;  // hair below the ears at the back, fraction of head half height
};

struct SubjectSpec {
  std::string name = "subject1";
  body::BodyDimensions dims;
  BodyShape shape;
  Clothing clothing;
  double cell_m = 0.008;  // polygonisation grid
  double target_edge_m = 0.011;  // the polygonised mesh is decimated to edges of about this length
                                 // (0: keep every triangle): ~2 px triangles at 640x480 and 3.5 m
};

// The built-in subjects, differing as the paper's subjects #1, #2 and #3 do:
//   subject1: 1.78 m, medium build, navy/white striped shirt with short sleeves, jeans;
//   subject2: 1.60 m, slight build with narrow shoulders and wide hips, red/black checked
//             long-sleeved shirt, khaki trousers, longer hair;
//   subject3: 1.93 m, broad and heavy, green T-shirt with a yellow logo, black trousers with a
//             side stripe, white shoes.
SubjectSpec BuiltinSubject(const std::string& name);
const std::vector<std::string>& BuiltinSubjectNames();

struct BodySurface;  // the implicit function (src/subject.cc)

// Places the albedo needs, precomputed from the model (rest frame).
struct AlbedoLandmarks {
  float scale = 1.0f;  // height / 1.75 m
  Eigen::Vector3f head = Eigen::Vector3f::Zero();
  float neck_z = 0, shoulder_z = 0, belt_z = 0, chest_z = 0, head_half_height = 0;
  // Per part: the bone from its joint to its distal end (torso: unused).
  std::array<Eigen::Vector3f, body::kNumParts> bone_from{}, bone_to{};
  float ankle_z = 0;
};

struct Subject {
  SubjectSpec spec;
  std::shared_ptr<const BodySurface> surface;
  AlbedoLandmarks landmarks;
  body::BodyModel model;
  raster::TriangleMesh rest;  // the surface in the rest pose
  std::vector<Eigen::Vector3f> rest_normals;  // from the implicit function's gradient
  std::vector<raster::SkinInfluence> skin;  // per vertex: rigid away from the joints, blended across them
  std::vector<uint8_t> vertex_part;  // per vertex: the part of largest weight
  std::vector<uint8_t> face_part;  // per face: the part of most of its vertices

  // Albedo (linear RGB) at a rest-pose surface point of the given part.
  Eigen::Vector3f Albedo(const Eigen::Vector3f& point_in_rest, int part) const;
  // Signed distance-like value of the implicit surface (negative inside), rest frame.
  double Implicit(const Eigen::Vector3d& point_in_rest) const;
};

// Builds the subject: skeleton, implicit surface, mesh (marching tetrahedra on a grid of
// spec.cell_m, then CGAL edge collapse to spec.target_edge_m), normals, skinning weights, labels.
Subject MakeSubject(const SubjectSpec& spec);

// Linear blend skinning of the rest mesh to a pose: v = sum_k w_k world_from_part_k * v_rest.
void PoseSurface(const Subject& subject, const body::Pose& pose, std::vector<Eigen::Vector3f>* vertices,
                 std::vector<Eigen::Vector3f>* normals = nullptr);

}  // namespace mmt::synth
