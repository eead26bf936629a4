#include "mmt/viz/hull_view.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "mmt/core/error.h"
#include "mmt/hull/coverage.h"

namespace mmt::viz {

MeshSet VoxelFaces(const hull::OccupancyGrid& g, const hull::SurfaceCloud* surface, const Eigen::Vector3d& color) {
  MeshSet mesh;
  mesh.color = color;
  // Only surface voxels have exposed faces.
  const hull::SurfaceCloud own = surface ? hull::SurfaceCloud{} : hull::ExtractSurface(g);
  const hull::SurfaceCloud& s = surface ? *surface : own;
  const bool coloured = s.colors.size() == s.voxels.size() && s.seen_by.size() == s.voxels.size() && !s.voxels.empty() && surface;
  const Eigen::Matrix<uint8_t, 3, 1> fallback((color * 255).cast<uint8_t>());
  // The six face directions and, for each, the quad's corners in voxel units (counter-clockwise
  // seen from outside).
  static const int dirs[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  static const int quads[6][4][3] = {{{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}, {{0, 0, 0}, {0, 0, 1}, {0, 1, 1}, {0, 1, 0}},
                                     {{0, 1, 0}, {0, 1, 1}, {1, 1, 1}, {1, 1, 0}}, {{0, 0, 0}, {1, 0, 0}, {1, 0, 1}, {0, 0, 1}},
                                     {{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, {{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}}};
  auto occupied = [&](int i, int j, int k) { return g.Inside(i, j, k) && g.Get(i, j, k); };
  for (size_t v = 0; v < s.voxels.size(); ++v) {
    const int i = s.voxels[v].x(), j = s.voxels[v].y(), k = s.voxels[v].z();
    const Eigen::Matrix<uint8_t, 3, 1> c = coloured && s.seen_by[v] > 0 ? s.colors[v] : fallback;
    for (int f = 0; f < 6; ++f) {
      if (occupied(i + dirs[f][0], j + dirs[f][1], k + dirs[f][2])) continue;
      const int base = static_cast<int>(mesh.vertices.size());
      for (const auto& q : quads[f]) {
        mesh.vertices.push_back((g.origin + g.voxel * Eigen::Vector3d(i + q[0], j + q[1], k + q[2])).cast<float>());
        if (coloured) mesh.colors.push_back(c);
      }
      mesh.faces.emplace_back(base, base + 1, base + 2);
      mesh.faces.emplace_back(base, base + 2, base + 3);
    }
  }
  return mesh;
}

HullView BuildHullView(const hull::OccupancyGrid& g, const hull::SurfaceCloud* surface, const capture::Rig& rig, int from_camera,
                       double frusta_depth_m) {
  HullView v;
  v.scene.meshes.push_back(VoxelFaces(g, surface));
  if (v.scene.meshes.back().faces.empty()) throw Error("hull view: the hull is empty");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : v.scene.meshes.back().vertices) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  if (frusta_depth_m > 0) AddRig(rig, frusta_depth_m, &v.scene);
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  Eigen::Vector3d dir = Eigen::Vector3d(1, -1, 0.6).normalized();
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  if (from_camera >= 0 && from_camera < rig.size()) {
    const capture::Camera& c = rig[from_camera];
    dir = (c.CenterInWorld() - centre).normalized();
    // The camera's own up (image -y), so the view looks like its image.
    up = -(c.cam_from_world.rotation.transpose() * Eigen::Vector3d::UnitY());
    dir = (dir + 0.35 * up).normalized();
  }
  v.camera.target = centre;
  v.camera.up = up;
  v.camera.view_angle_deg = 30.0;
  // Far enough that the bounding sphere fits the view angle.
  v.camera.eye = centre + dir * (radius / std::sin(0.5 * v.camera.view_angle_deg * M_PI / 180.0)) * 1.05;
  char label[128];
  std::snprintf(label, sizeof(label), "visual hull: %zu voxels of %.3g mm", g.Count(), g.voxel * 1000);
  v.scene.labels.push_back({label, 10, 10, 14});
  return v;
}

RgbImage CoverageMosaic(const std::vector<Image8>& colors, const std::vector<Image8>& labels, const std::vector<std::string>& names, int columns,
                        int tile_width) {
  if (colors.size() != labels.size() || colors.empty()) throw Error("coverage mosaic: one label image per colour image");
  columns = std::max(1, std::min<int>(columns, static_cast<int>(colors.size())));
  const int rows = (static_cast<int>(colors.size()) + columns - 1) / columns;
  const int tile_h = tile_width * colors[0].height / colors[0].width;
  cv::Mat mosaic(rows * tile_h, columns * tile_width, CV_8UC3, cv::Scalar(255, 255, 255));
  for (size_t k = 0; k < colors.size(); ++k) {
    const Image8& c = colors[k];
    const Image8& l = labels[k];
    if (c.width != l.width || c.height != l.height || c.channels != 3)
      throw Error("coverage mosaic: image " + std::to_string(k) + " does not match its labels");
    cv::Mat tile(c.height, c.width, CV_8UC3);
    // Stripes 3 px wide in the tile, whatever the image's size (finer ones would average to grey).
    const int period = std::max(2, static_cast<int>(std::lround(3.0 * c.width / tile_width)));
    for (int y = 0; y < c.height; ++y) {
      for (int x = 0; x < c.width; ++x) {
        cv::Vec3b& o = tile.at<cv::Vec3b>(y, x);
        const uint8_t* p = &c.data[(static_cast<size_t>(y) * c.width + x) * 3];
        switch (l.at(x, y)) {
          case hull::kCovered:
            o = cv::Vec3b(p[0], p[1], p[2]);
            break;
          // Stripes of two complementary colours: no image hides both (a red shirt hides red).
          case hull::kUncovered:
            o = ((x + y) / period) % 2 ? cv::Vec3b(255, 0, 255) : cv::Vec3b(0, 255, 0);
            break;
          case hull::kSpill:
            o = cv::Vec3b(30, 90, 240);
            break;
          default:
            o = cv::Vec3b(p[0] * 0.3, p[1] * 0.3, p[2] * 0.3);
        }
      }
    }
    cv::Mat small;
    cv::resize(tile, small, cv::Size(tile_width, tile_h), 0, 0, cv::INTER_AREA);
    if (k < names.size()) cv::putText(small, names[k], cv::Point(6, 18), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 0), 1, cv::LINE_AA);
    small.copyTo(mosaic(cv::Rect(static_cast<int>(k % columns) * tile_width, static_cast<int>(k / columns) * tile_h, tile_width, tile_h)));
  }
  RgbImage out;
  out.width = mosaic.cols;
  out.height = mosaic.rows;
  out.pixels.assign(mosaic.data, mosaic.data + mosaic.total() * 3);
  return out;
}

HullView BuildModelView(const hull::OccupancyGrid& grid, const hull::SurfaceCloud& surface,
                        const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& part_colors, const body::BodyModel& model) {
  if (part_colors.size() != surface.points.size()) throw Error("model view: one colour per surface point is needed");
  hull::SurfaceCloud s = surface;
  s.colors = part_colors;
  s.seen_by.assign(s.points.size(), 1);
  if (s.voxels.size() != s.points.size()) {
    s.voxels.clear();
    for (const auto& p : s.points) {
      const Eigen::Vector3d q = (p.cast<double>() - grid.origin) / grid.voxel;
      s.voxels.emplace_back(static_cast<int>(std::floor(q.x())), static_cast<int>(std::floor(q.y())), static_cast<int>(std::floor(q.z())));
    }
  }
  HullView v;
  v.scene.meshes.push_back(VoxelFaces(grid, &s));
  v.scene.meshes.back().opacity = 0.55;  // the skeleton shows through
  AddSkeleton(model, body::RestPose(model), Eigen::Vector3d(0.1, 0.1, 0.1), &v.scene);
  SphereSet joints;
  joints.radius_m = 0.025;
  joints.color = Eigen::Vector3d(0.85, 0.1, 0.1);
  LineSet axes;
  axes.color = Eigen::Vector3d(0.0, 0.0, 0.0);
  axes.width_px = 4.0;
  for (int j = 0; j < body::kNumJoints; ++j) {
    joints.centers.push_back(model.joint_in_rest[j]);
    if (body::JointTable(j).dof != 1) continue;
    const Eigen::Vector3d a = model.HingeAxis(j).normalized();
    axes.points.push_back(model.joint_in_rest[j] - 0.15 * a);
    axes.points.push_back(model.joint_in_rest[j] + 0.15 * a);
    axes.segments.emplace_back(static_cast<int>(axes.points.size()) - 2, static_cast<int>(axes.points.size()) - 1);
  }
  v.scene.spheres.push_back(joints);
  v.scene.lines.push_back(axes);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : s.points) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  // The subject faces -Y in the rest frame: look from the front, a little to its left and above.
  const Eigen::Vector3d dir = Eigen::Vector3d(0.45, -1.0, 0.25).normalized();
  v.camera.target = centre;
  v.camera.eye = centre + dir * radius / std::tan(0.5 * v.camera.view_angle_deg * M_PI / 180.0) * 1.1;
  v.camera.up = Eigen::Vector3d::UnitZ();
  TextLabel t;
  t.text = "parts (left / right): torso grey, upper arms red / blue, forearms orange / cyan, thighs green / purple, shanks yellow / pink";
  t.size_pt = 14;
  v.scene.labels.push_back(t);
  return v;
}

Eigen::Matrix<uint8_t, 3, 1> WeightColor(double value) {
  // Five stops of viridis, linearly interpolated.
  static const double kStops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double t = std::clamp(std::isfinite(value) ? value : 0.0, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  const double f = t - i;
  Eigen::Matrix<uint8_t, 3, 1> c;
  for (int k = 0; k < 3; ++k) c[k] = static_cast<uint8_t>(std::lround(kStops[i][k] + f * (kStops[i + 1][k] - kStops[i][k])));
  return c;
}

HullView BuildMeshView(const std::vector<Eigen::Vector3f>& vertices, const std::vector<Eigen::Vector3i>& faces,
                       const std::vector<Eigen::Matrix<uint8_t, 3, 1>>& colors, const body::BodyModel& model, const body::Pose& pose,
                       const std::string& legend) {
  if (vertices.empty() || faces.empty()) throw Error("mesh view: the mesh is empty");
  if (colors.size() != vertices.size()) throw Error("mesh view: one colour per vertex is needed");
  HullView v;
  MeshSet m;
  m.vertices = vertices;
  m.faces = faces;
  m.colors = colors;
  m.opacity = 0.8;  // the skeleton shows through
  v.scene.meshes.push_back(std::move(m));
  AddSkeleton(model, pose, Eigen::Vector3d(0.1, 0.1, 0.1), &v.scene);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : vertices) {
    lo = lo.cwiseMin(p.cast<double>());
    hi = hi.cwiseMax(p.cast<double>());
  }
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = 0.5 * (hi - lo).norm();
  // Face the subject as its torso faces (-Y of the torso in the rest frame), a little from its left and above.
  const Eigen::Matrix3d torso = body::WorldFromParts(model, pose)[body::kTorso].rotation;
  const Eigen::Vector3d dir = (torso * Eigen::Vector3d(0.45, -1.0, 0.0) + Eigen::Vector3d(0, 0, 0.3)).normalized();
  v.camera.target = centre;
  v.camera.eye = centre + dir * radius / std::tan(0.5 * v.camera.view_angle_deg * M_PI / 180.0) * 0.85;
  v.camera.up = Eigen::Vector3d::UnitZ();
  TextLabel t;
  t.size_pt = 14;
  // One label a line, from the bottom up.
  std::vector<std::string> lines;
  for (size_t at = 0; at <= legend.size();) {
    const size_t nl = std::min(legend.find('\n', at), legend.size());
    lines.push_back(legend.substr(at, nl - at));
    at = nl + 1;
  }
  for (size_t i = 0; i < lines.size(); ++i) {
    t.text = lines[lines.size() - 1 - i];
    t.y_px = 10 + 22 * static_cast<int>(i);
    v.scene.labels.push_back(t);
  }
  return v;
}

}  // namespace mmt::viz
