#include "mmt/viz/capture_view.h"

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::viz {
namespace fs = std::filesystem;

namespace {

std::string FirstSequence(const fs::path& capture) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(capture / "sequences", ec)) {
    if (e.is_directory()) names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  // Prefer the turntable, which shows the subject standing.
  for (const auto& n : names) {
    if (n == "turntable") return n;
  }
  return names.empty() ? std::string() : names.front();
}

}  // namespace

CaptureView BuildCaptureView(const CaptureViewOptions& o) {
  CaptureView v;
  const capture::Rig rig = capture::ReadRig(capture::RigPath(o.capture));
  const std::string seq = o.sequence.empty() ? FirstSequence(o.capture) : o.sequence;
  v.title = o.capture.filename().string() + (seq.empty() ? "" : " " + seq) + " frame " + std::to_string(o.frame);
  AddFloorGrid(4.0, 0.5, &v.scene);
  AddRig(rig, o.image_depth_m, &v.scene);

  if (o.images && !seq.empty()) {
    for (const capture::Camera& cam : rig.cameras) {
      const fs::path p = capture::ColorPath(o.capture, seq, cam.name, o.frame);
      std::error_code ec;
      if (!fs::exists(p, ec)) continue;
      cv::Mat bgr = cv::imread(p.string(), cv::IMREAD_COLOR);
      if (bgr.empty()) ThrowInputError(p.string(), 0, "", "cannot be read as an image");
      cv::Mat rgb;
      cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
      std::vector<uint8_t> px(rgb.data, rgb.data + rgb.total() * 3);
      v.scene.images.push_back(CameraImageQuad(cam, o.image_depth_m, rgb.cols, rgb.rows, std::move(px)));
    }
  }

  const fs::path truth = capture::TruthDir(o.capture);
  std::error_code ec;
  body::Pose pose;
  if (o.truth && !seq.empty() && fs::exists(truth / "model.yaml", ec) && fs::exists(truth / "subject.ply", ec) &&
      body::ReadPoseRow(truth / seq / "poses.csv", o.frame, &pose)) {
    const body::BodyModel model = body::ReadBodyModel(truth / "model.yaml");
    raster::MeshAttributes a;
    const raster::TriangleMesh rest = raster::ReadPly(truth / "subject.ply", &a);
    const auto& p0 = a.vertex_uchar["skin_part0"];
    const auto& p1 = a.vertex_uchar["skin_part1"];
    const auto& w0 = a.vertex_float["skin_weight0"];
    const auto& w1 = a.vertex_float["skin_weight1"];
    if (p0.size() != rest.vertices.size() || w0.size() != rest.vertices.size() || p1.size() != p0.size() || w1.size() != w0.size()) {
      ThrowInputError((truth / "subject.ply").string(), 0, "skin_part0", "missing skinning weights");
    }
    // Linear blend skinning with the file's two influences per vertex.
    const auto parts = body::WorldFromParts(model, pose);
    MeshSet mesh;
    mesh.faces = rest.faces;
    mesh.colors = a.colors;
    mesh.vertices.resize(rest.vertices.size());
    for (size_t i = 0; i < rest.vertices.size(); ++i) {
      if (p0[i] >= body::kNumParts || p1[i] >= body::kNumParts) ThrowInputError((truth / "subject.ply").string(), 0, "skin_part0", "part index out of range");
      const Eigen::Vector3d x = rest.vertices[i].cast<double>();
      mesh.vertices[i] = (w0[i] * (parts[p0[i]] * x) + w1[i] * (parts[p1[i]] * x)).cast<float>();
    }
    mesh.opacity = 0.6;  // see the skeleton through the surface
    v.scene.meshes.push_back(std::move(mesh));
    AddSkeleton(model, pose, Eigen::Vector3d(0.85, 0.15, 0.15), &v.scene);
  }
  v.scene.labels.push_back({v.title, 10, 10, 16});
  v.camera.eye = Eigen::Vector3d(4.6, -6.4, 3.0);
  v.camera.target = Eigen::Vector3d(0.0, 0.0, 0.75);
  v.camera.view_angle_deg = 36;
  return v;
}

}  // namespace mmt::viz
