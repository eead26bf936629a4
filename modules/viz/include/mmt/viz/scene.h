#pragma once
// What the VTK views draw, described with std and Eigen types only, so that building a scene
// never pulls VTK headers into a caller.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "mmt/body/body_model.h"
#include "mmt/capture/rig.h"

namespace mmt::viz {

struct LineSet {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::pair<int, int>> segments;  // indices into points
  Eigen::Vector3d color = Eigen::Vector3d(0.2, 0.2, 0.2);  // RGB in [0, 1]
  double width_px = 2.0;
};

struct SphereSet {
  std::vector<Eigen::Vector3d> centers;
  double radius_m = 0.02;
  Eigen::Vector3d color = Eigen::Vector3d(0.8, 0.2, 0.2);
};

struct TextLabel {
  std::string text;
  int x_px = 10, y_px = 10;  // from the bottom-left corner of the view
  int size_pt = 16;
  Eigen::Vector3d color = Eigen::Vector3d(0.1, 0.1, 0.1);
};

struct MeshSet {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;  // per vertex, or empty for `color`
  Eigen::Vector3d color = Eigen::Vector3d(0.8, 0.8, 0.8);
  double opacity = 1.0;
};

// An image shown as a textured quad: corners in the world, top-left, top-right, bottom-right,
// bottom-left; pixels RGB8 row-major from the top.
struct ImageQuad {
  std::array<Eigen::Vector3d, 4> corners;
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

struct Scene {
  std::vector<LineSet> lines;
  std::vector<SphereSet> spheres;
  std::vector<MeshSet> meshes;
  std::vector<ImageQuad> images;
  std::vector<TextLabel> labels;
  Eigen::Vector3d background = Eigen::Vector3d(1.0, 1.0, 1.0);
};

// Camera of a view: where it is, what it looks at, which way is up.
struct ViewCamera {
  Eigen::Vector3d eye = Eigen::Vector3d(4.5, -6.0, 3.5);
  Eigen::Vector3d target = Eigen::Vector3d(0.0, 0.0, 0.9);
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  double view_angle_deg = 40.0;
};

// A square grid on the floor (z = 0), `extent_m` from the centre each way.
void AddFloorGrid(double extent_m, double spacing_m, Scene* scene);
// Every camera as a frustum (centre to the image corners at `depth_m`) with its name's colour.
void AddRig(const capture::Rig& rig, double depth_m, Scene* scene);
// Bones as lines, joints as spheres.
void AddSkeleton(const body::BodyModel& model, const body::Pose& pose, const Eigen::Vector3d& color, Scene* scene);
// A camera's image on the plane at `depth_m` in front of it (the frustum's base).
ImageQuad CameraImageQuad(const capture::Camera& camera, double depth_m, int width, int height, std::vector<uint8_t> rgb);

// A distinct colour per index (camera, part).
Eigen::Vector3d CategoryColor(int index);

}  // namespace mmt::viz
