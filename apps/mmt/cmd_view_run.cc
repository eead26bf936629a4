// mmt view of a run folder (mmt demo): the rig and the first subject's capture, a model, the
// target's mesh playing the transferred motion, the performer's image and the renderings from
// both virtual cameras, frame by frame.

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/report.h"
#include "mmt/core/text.h"
#include "mmt/model/kinematic.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"
#include "view_scenes.h"

namespace mmt::cli {
namespace fs = std::filesystem;

bool IsRunFolder(const fs::path& dir) {
  return fs::exists(dir / "config.json") && fs::exists(dir / "captures") && (fs::exists(dir / "model") || fs::exists(dir / "transfer"));
}

namespace {

constexpr int kTileW = 640, kTileH = 480;

Image8 ToImage(const viz::RgbImage& img) {
  Image8 out(img.width, img.height, 3);
  out.data = img.pixels;
  return out;
}

// A colour image scaled (nearest) into a tile, or a dark tile when missing.
Image8 FitTile(const fs::path& png) {
  Image8 tile(kTileW, kTileH, 3, 30);
  if (!fs::exists(png)) return tile;
  const Image8 im = capture::ReadColorImage(png);
  for (int y = 0; y < kTileH; ++y)
    for (int x = 0; x < kTileW; ++x) {
      const int sx = std::min(im.width - 1, x * im.width / kTileW), sy = std::min(im.height - 1, y * im.height / kTileH);
      for (int c = 0; c < 3; ++c)
        tile.data[(static_cast<size_t>(y) * kTileW + x) * 3 + c] = im.data[(static_cast<size_t>(sy) * im.width + sx) * 3 + c];
    }
  return tile;
}

struct RunFolder {
  fs::path dir, capture, model_dir, transfer;
  std::string transfer_name;
  fs::path performance;
  std::string performance_sequence, performance_camera = "cam00";
  int frames = 0;
};

RunFolder OpenRun(const fs::path& dir, const std::string& wanted) {
  RunFolder r;
  r.dir = dir;
  std::vector<fs::path> caps, transfers;
  if (fs::exists(dir / "captures"))
    for (const auto& e : fs::directory_iterator(dir / "captures"))
      if (fs::exists(e.path() / "rig.yaml")) caps.push_back(e.path());
  if (fs::exists(dir / "transfer"))
    for (const auto& e : fs::directory_iterator(dir / "transfer"))
      if (fs::exists(e.path() / "transfer.json")) transfers.push_back(e.path());
  std::sort(caps.begin(), caps.end());
  std::sort(transfers.begin(), transfers.end());
  if (caps.empty()) throw InputError((dir / "captures").string(), 0, "", "no capture folder in the run");
  r.capture = caps.front();
  if (!wanted.empty()) {
    for (const auto& t : transfers)
      if (t.filename() == wanted) r.transfer = t;
    if (r.transfer.empty()) {
      std::string known;
      for (const auto& t : transfers) known += " " + t.filename().string();
      throw InputError((dir / "transfer").string(), 0, "--sequence", "no transfer '" + wanted + "' (there are:" + known + ")");
    }
  } else if (!transfers.empty()) {
    r.transfer = transfers.front();
  }
  if (!r.transfer.empty()) {
    r.transfer_name = r.transfer.filename().string();
    const BenchReport t = ReadReport(r.transfer / "transfer.json");
    r.model_dir = t.ConfigText("model");
    r.performance = t.ConfigText("performance");
    const double frames = t.Metric("frames");
    if (!(frames >= 0 && frames <= 1e7))
      throw InputError((r.transfer / "transfer.json").string(), 0, "metrics.frames", "missing, or not a number of frames");
    r.frames = static_cast<int>(frames);
    // The performance sequence is the tracked motion's: <performer>_<sequence>.bvh.
    const std::string motion = fs::path(t.ConfigText("motion")).stem().string();
    const size_t us = motion.find('_');
    r.performance_sequence = us == std::string::npos ? motion : motion.substr(us + 1);
  } else if (fs::exists(dir / "model")) {
    for (const auto& e : fs::directory_iterator(dir / "model"))
      if (fs::exists(e.path() / "model.yaml")) r.model_dir = e.path();
  }
  return r;
}

struct StaticTiles {
  Image8 rig, model;
};

StaticTiles MakeStaticTiles(const RunFolder& r) {
  StaticTiles t;
  viz::CaptureViewOptions co;
  co.capture = r.capture;
  const viz::CaptureView cv = viz::BuildCaptureView(co);
  viz::OffscreenRenderer ren(kTileW, kTileH);
  t.rig = ToImage(ren.Render(cv.scene, cv.camera));
  if (!r.model_dir.empty() && fs::exists(r.model_dir / "parts.ply")) {
    const model::KinematicModel m = model::ReadKinematicModel(r.model_dir);
    std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;
    for (uint8_t l : m.labels) colors.push_back(model::PartColor(l));
    const viz::HullView v = viz::BuildModelView(m.voxels, m.surface, colors, m.body);
    t.model = ToImage(ren.Render(v.scene, v.camera));
  } else {
    t.model = Image8(kTileW, kTileH, 3, 30);
  }
  return t;
}

Image8 MeshTile(const RunFolder& r, int frame) {
  const fs::path mesh = r.model_dir / "mesh.ply", motion = r.transfer / "motion_retargeted.bvh";
  if (r.transfer.empty() || !fs::exists(mesh) || !fs::exists(motion)) return Image8(kTileW, kTileH, 3, 30);
  std::string title;
  const viz::HullView v = MeshViewOfFrame(mesh, motion.string(), frame, &title);
  viz::OffscreenRenderer ren(kTileW, kTileH);
  return ToImage(ren.Render(v.scene, v.camera));
}

viz::Scene RunScene(const RunFolder& r, const StaticTiles& st, const Image8& mesh, int frame) {
  const std::string f = capture::FrameName(frame) + ".png";
  const Image8 perf = r.performance.empty() ? Image8(kTileW, kTileH, 3, 30)
                                            : FitTile(capture::ColorPath(r.performance, r.performance_sequence, r.performance_camera, frame));
  const Image8 rig0 = FitTile(r.transfer / "render_rig0" / "frames" / f), orbit = FitTile(r.transfer / "render_orbit" / "frames" / f);
  char line[512];
  std::snprintf(line, sizeof(line), "run %s, transfer %s, frame %d of %d", r.dir.filename().string().c_str(),
                r.transfer_name.empty() ? "(none)" : r.transfer_name.c_str(), frame, r.frames);
  return ImageGridScene({&st.rig, &st.model, &mesh, &perf, &rig0, &orbit}, line,
                        "top: rig and " + r.capture.filename().string() +
                            "'s capture | model (parts, joints) | mesh playing the retargeted motion;  "
                            "bottom: performer | rendered from rig camera 0 | rendered from the orbiting camera");
}

}  // namespace

void ViewRunFolder(const fs::path& dir, const std::string& transfer, int frame, const std::string& snapshot, int width, int height) {
  const RunFolder r = OpenRun(dir, transfer);
  if (r.frames > 0 && (frame < 0 || frame >= r.frames)) {
    throw InputError((r.transfer / "transfer.json").string(), 0, "--frame",
                     std::to_string(frame) + " is outside its " + std::to_string(r.frames) + " frames");
  }
  const StaticTiles st = MakeStaticTiles(r);
  if (!snapshot.empty()) {
    viz::RenderSnapshot(RunScene(r, st, MeshTile(r, frame), frame), GridCamera(), width, height, snapshot);
    Wrote(snapshot);
    return;
  }
  // Every frame's mesh tile before the window opens (no offscreen window while it is open).
  const int n = std::max(1, r.frames);
  std::vector<Image8> meshes(n);
  Progress progress("mesh views", n);
  for (int i = 0; i < n; ++i) {
    meshes[i] = MeshTile(r, i);
    progress.Advance();
  }
  progress.Finish();
  viz::PlayInteractive([&](int i) { return RunScene(r, st, meshes[i], i); }, n, 10.0, GridCamera(), width, height, "mmt view: " + dir.string());
}

}  // namespace mmt::cli
