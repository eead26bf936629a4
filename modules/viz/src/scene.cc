#include "mmt/viz/scene.h"

#include <array>

namespace mmt::viz {

Eigen::Vector3d CategoryColor(int index) {
  // Tableau 10, which stays distinguishable when printed in grey.
  static const std::array<Eigen::Vector3d, 10> palette = {Eigen::Vector3d(0.122, 0.467, 0.706), Eigen::Vector3d(1.000, 0.498, 0.055),
                                                          Eigen::Vector3d(0.173, 0.627, 0.173), Eigen::Vector3d(0.839, 0.153, 0.157),
                                                          Eigen::Vector3d(0.580, 0.404, 0.741), Eigen::Vector3d(0.549, 0.337, 0.294),
                                                          Eigen::Vector3d(0.890, 0.467, 0.761), Eigen::Vector3d(0.498, 0.498, 0.498),
                                                          Eigen::Vector3d(0.737, 0.741, 0.133), Eigen::Vector3d(0.090, 0.745, 0.812)};
  return palette[static_cast<size_t>(index) % palette.size()];
}

void AddFloorGrid(double extent_m, double spacing_m, Scene* scene) {
  LineSet grid;
  grid.color = Eigen::Vector3d(0.75, 0.75, 0.75);
  grid.width_px = 1.0;
  const int n = static_cast<int>(extent_m / spacing_m);
  for (int i = -n; i <= n; ++i) {
    const double c = i * spacing_m;
    const int base = static_cast<int>(grid.points.size());
    grid.points.push_back({c, -extent_m, 0});
    grid.points.push_back({c, extent_m, 0});
    grid.points.push_back({-extent_m, c, 0});
    grid.points.push_back({extent_m, c, 0});
    grid.segments.push_back({base, base + 1});
    grid.segments.push_back({base + 2, base + 3});
  }
  scene->lines.push_back(std::move(grid));
}

void AddRig(const capture::Rig& rig, double depth_m, Scene* scene) {
  for (int k = 0; k < rig.size(); ++k) {
    const capture::Camera& cam = rig[k];
    LineSet f;
    f.color = CategoryColor(k);
    f.width_px = 2.0;
    f.points.push_back(cam.CenterInWorld());
    const std::array<Eigen::Vector2d, 4> corners = {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(cam.width - 0.5, -0.5),
                                                    Eigen::Vector2d(cam.width - 0.5, cam.height - 0.5), Eigen::Vector2d(-0.5, cam.height - 0.5)};
    for (const auto& c : corners) f.points.push_back(cam.Unproject(c, depth_m));
    for (int i = 1; i <= 4; ++i) {
      f.segments.push_back({0, i});
      f.segments.push_back({i, i % 4 + 1});
    }
    // A tick on the top edge shows which way is up in the image.
    const Eigen::Vector3d top_mid = 0.5 * (f.points[1] + f.points[2]);
    const Eigen::Vector3d up = cam.Unproject(Eigen::Vector2d(0.5 * (cam.width - 1), -0.3 * cam.height), depth_m);
    f.points.push_back(top_mid);
    f.points.push_back(up);
    f.segments.push_back({5, 6});
    scene->lines.push_back(std::move(f));
  }
}

ImageQuad CameraImageQuad(const capture::Camera& cam, double depth_m, int width, int height, std::vector<uint8_t> rgb) {
  ImageQuad q;
  q.corners = {cam.Unproject(Eigen::Vector2d(-0.5, -0.5), depth_m), cam.Unproject(Eigen::Vector2d(cam.width - 0.5, -0.5), depth_m),
               cam.Unproject(Eigen::Vector2d(cam.width - 0.5, cam.height - 0.5), depth_m),
               cam.Unproject(Eigen::Vector2d(-0.5, cam.height - 0.5), depth_m)};
  q.width = width;
  q.height = height;
  q.rgb = std::move(rgb);
  return q;
}

void AddSkeleton(const body::BodyModel& model, const body::Pose& pose, const Eigen::Vector3d& color, Scene* scene) {
  using namespace body;
  const auto parts = WorldFromParts(model, pose);
  const auto joints = JointPositions(model, pose);
  const auto sites = SitePositions(model, pose);
  LineSet bones;
  bones.color = color;
  bones.width_px = 5.0;
  SphereSet spheres;
  spheres.color = color * 0.6;
  spheres.radius_m = 0.03;
  auto add = [&](const Eigen::Vector3d& p) {
    bones.points.push_back(p);
    return static_cast<int>(bones.points.size()) - 1;
  };
  const int root = add(parts[kTorso] * model.root_in_rest);
  std::array<int, kNumJoints> jp{};
  for (int j = 0; j < kNumJoints; ++j) jp[j] = add(joints[j]);
  for (int j = 0; j < kNumJoints; ++j) {
    const int parent_joint = PartJoint(JointTable(j).parent_part);
    bones.segments.push_back({parent_joint < 0 ? root : jp[parent_joint], jp[j]});
  }
  // Sites hang from their part's joint (or from the neck for the head).
  int neck = -1;
  for (size_t s = 0; s < model.sites.size(); ++s) {
    if (model.sites[s].name == "neck") neck = add(sites[s]);
  }
  if (neck >= 0) bones.segments.push_back({root, neck});
  for (size_t s = 0; s < model.sites.size(); ++s) {
    const Site& site = model.sites[s];
    if (site.name == "neck") continue;
    const int j = PartJoint(site.part);
    const int from = site.part == kTorso ? (neck >= 0 ? neck : root) : jp[j];
    bones.segments.push_back({from, add(sites[s])});
  }
  spheres.centers.push_back(parts[kTorso] * model.root_in_rest);
  for (const auto& p : joints) spheres.centers.push_back(p);
  scene->lines.push_back(std::move(bones));
  scene->spheres.push_back(std::move(spheres));
}

}  // namespace mmt::viz
