#include "mmt/viz/capture_view.h"

#include <algorithm>
#include <cmath>

#include "mmt/body/model_io.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/raster/skinned_mesh.h"

namespace mmt::viz {
namespace fs = std::filesystem;
namespace {

// The image with its mask over it: the background dimmed and tinted blue, the mask's outline in
// magenta (2 px at 640 px of width).
void OverlayMask(const Image8& mask, Image8* rgb) {
  if (mask.width != rgb->width || mask.height != rgb->height) return;
  const int w = rgb->width, h = rgb->height;
  const int r = std::max(1, w / 320);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const bool in = mask.at(x, y) != 0;
      bool edge = false;
      for (int dy = -r; dy <= r && !edge; ++dy)
        for (int dx = -r; dx <= r && !edge; ++dx)
          if (rgb->Contains(x + dx, y + dy) && (mask.at(x + dx, y + dy) != 0) != in) edge = true;
      uint8_t* p = &rgb->at(x, y, 0);
      if (edge) {
        p[0] = 255, p[1] = 0, p[2] = 255;
      } else if (!in) {
        p[0] = static_cast<uint8_t>(p[0] * 0.35), p[1] = static_cast<uint8_t>(p[1] * 0.35), p[2] = static_cast<uint8_t>(40 + p[2] * 0.35);
      }
    }
  }
}

}  // namespace

RigFraming FrameRig(const capture::Rig& rig) {
  RigFraming f;
  if (rig.cameras.empty()) return f;
  // The capture area's centre: where the optical axes meet, else the cameras' mean.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& c : rig.cameras) mean += c.CenterInWorld();
  mean /= static_cast<double>(rig.cameras.size());
  Eigen::Vector3d centre = mean;
  if (!capture::WhereAxesMeet(rig.cameras, &centre)) centre = mean;
  double extent = 0;  // how far the cameras stand from the centre
  for (const auto& c : rig.cameras) extent = std::max(extent, (c.CenterInWorld() - centre).norm());
  if (!(extent > 0) || !std::isfinite(extent)) extent = 1.0;
  if (!centre.allFinite() || (centre - mean).norm() > 10 * extent) centre = mean;
  f.target = centre;
  f.extent = extent;
  // From outside the rig, above it, on the side of camera 0 turned a little (the paper rig's view).
  const Eigen::Vector3d to0 = rig.cameras[0].CenterInWorld() - centre;
  Eigen::Vector3d side(to0.x(), to0.y(), 0);
  if (side.norm() < 1e-9) side = Eigen::Vector3d(0, -1, 0);
  side.normalize();
  const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(side);
  const Eigen::Vector3d dir = (0.8 * side - 0.55 * across + 0.35 * Eigen::Vector3d::UnitZ()).normalized();
  f.eye = centre + dir * 2.4 * extent;
  f.frustum_depth = 0.26 * extent;
  // A floor grid a little wider than the rig (half-size `grid_size`) with a round step.
  const double span = 1.2 * extent;
  const double raw = span / 8;
  const double p10 = std::pow(10.0, std::floor(std::log10(raw)));
  f.grid_step = raw / p10 < 2 ? p10 : raw / p10 < 5 ? 2 * p10 : 5 * p10;
  f.grid_size = std::ceil(span / f.grid_step) * f.grid_step;
  return f;
}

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
      ThrowInputError(o.capture.string(), 0, "--frame",
                      std::to_string(o.frame) + " is not a frame of '" + seq + "', which has " + std::to_string(frames));
    }
  } else if (o.frame != 0) {
    ThrowInputError(o.capture.string(), 0, "--frame", "the capture has no sequences");
  }
  std::error_code ec;
  v.title = o.capture.filename().string() + (seq.empty() ? "" : " " + seq) + " frame " + std::to_string(o.frame);
  const RigFraming framing = FrameRig(rig);
  const double depth = o.image_depth_m > 0 ? o.image_depth_m : framing.frustum_depth;
  AddFloorGrid(framing.grid_size, framing.grid_step, &v.scene);
  AddRig(rig, depth, &v.scene);

  if (o.images && !seq.empty()) {
    for (const capture::Camera& cam : rig.cameras) {
      Image8 rgb = capture::ReadColorImage(capture::ColorPath(o.capture, seq, cam.name, o.frame));
      if (o.masks) {
        const fs::path mask = capture::MaskPath(o.capture, seq, cam.name, o.frame);
        if (fs::exists(mask, ec)) OverlayMask(capture::ReadMaskImage(mask), &rgb);
      }
      v.scene.images.push_back(CameraImageQuad(cam, depth, rgb.width, rgb.height, std::move(rgb.data)));
    }
  }

  const fs::path truth = capture::TruthDir(o.capture);
  body::Pose pose;
  if (o.truth && !seq.empty() && fs::exists(truth / "model.yaml", ec) && fs::exists(truth / "subject.ply", ec) &&
      body::ReadPoseRow(truth / seq / "poses.csv", o.frame, &pose)) {
    const body::BodyModel model = body::ReadBodyModel(truth / "model.yaml");
    const raster::SkinnedMesh subject = raster::ReadSkinnedMesh(truth / "subject.ply");
    MeshSet mesh;
    mesh.faces = subject.rest.faces;
    mesh.colors = subject.colors;
    mesh.vertices = subject.Posed(body::WorldFromParts(model, pose));
    mesh.opacity = 0.6;  // see the skeleton through the surface
    v.scene.meshes.push_back(std::move(mesh));
    AddSkeleton(model, pose, Eigen::Vector3d(0.85, 0.15, 0.15), &v.scene);
  }
  v.scene.labels.push_back({v.title, 10, 10, 16});
  v.camera.eye = framing.eye;
  v.camera.target = framing.target;
  v.camera.view_angle_deg = 36;
  return v;
}

}  // namespace mmt::viz
