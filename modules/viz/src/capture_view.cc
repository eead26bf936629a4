#include "mmt/viz/capture_view.h"

#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::viz {
namespace fs = std::filesystem;

CaptureView BuildCaptureView(const CaptureViewOptions& o) {
  CaptureView v;
  // The capture folder read as every stage reads it: a sequence or frame it does not have is an
  // error naming what there is, not an empty view.
  const capture::CaptureFolder cap(o.capture);
  const capture::Rig& rig = cap.rig();
  std::string seq = o.sequence;
  if (seq.empty() && !cap.sequences().empty()) {
    seq = cap.sequences().front().name;
    for (const auto& s : cap.sequences())
      if (s.name == "turntable") seq = s.name;  // the subject standing
  }
  if (!seq.empty()) {
    const int frames = cap.Sequence(seq).frames;
    if (o.frame < 0 || o.frame >= frames) {
      ThrowInputError(o.capture.string(), 0, "--frame", std::to_string(o.frame) + " is not a frame of '" + seq + "', which has " + std::to_string(frames));
    }
  } else if (o.frame != 0) {
    ThrowInputError(o.capture.string(), 0, "--frame", "the capture has no sequences");
  }
  v.title = o.capture.filename().string() + (seq.empty() ? "" : " " + seq) + " frame " + std::to_string(o.frame);
  AddFloorGrid(4.0, 0.5, &v.scene);
  AddRig(rig, o.image_depth_m, &v.scene);

  if (o.images && !seq.empty()) {
    for (const capture::Camera& cam : rig.cameras) {
      Image8 rgb = capture::ReadColorImage(capture::ColorPath(o.capture, seq, cam.name, o.frame));
      v.scene.images.push_back(CameraImageQuad(cam, o.image_depth_m, rgb.width, rgb.height, std::move(rgb.data)));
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
