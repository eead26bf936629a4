// mmt view: the VTK viewer; --snapshot renders the same view headless.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

#include <optional>
#include "commands.h"
#include "mmt/body/model_io.h"
#include "mmt/calib/rig_import.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/report.h"
#include "mmt/core/text.h"
#include "mmt/mesh/skinning.h"
#include "mmt/model/kinematic.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/pipeline/render_job.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"
#include "view_scenes.h"

namespace mmt::cli {
namespace {

namespace fs = std::filesystem;

struct MeshViewArgs {
  fs::path mesh;  // mesh.ply (mmt mesh), model.yaml beside it
  std::string color = "part", joint = "elbow_l", motion;
  int motion_frame = 0;
};

// The mesh of `mmt mesh`, skinned into a frame of a BVH (or the rest pose), coloured by part or by
// the weight of one joint (its child part's share of each vertex).
viz::HullView BuildMeshViewFromFiles(const MeshViewArgs& a, std::string* title) {
  const fs::path model_file = a.mesh.parent_path() / "model.yaml";
  if (!fs::exists(model_file)) throw InputError(model_file.string(), 0, "", "missing (the body model beside the mesh)");
  const body::BodyModel model = body::ReadBodyModel(model_file);
  const raster::SkinnedMesh skinned = raster::ReadSkinnedMesh(a.mesh, "make it with mmt mesh --model DIR");
  if (skinned.vertex_part.size() != skinned.rest.vertices.size())
    throw InputError(a.mesh.string(), 0, "part", "vertex property missing (write the mesh with mmt mesh)");
  const raster::TriangleMesh& rest = skinned.rest;
  body::Pose pose = body::RestPose(model);
  std::string where = "rest pose";
  if (!a.motion.empty()) {
    const std::vector<body::Pose> poses = motion::RetargetToModel(motion::LoadMotion(a.motion), model);
    if (a.motion_frame < 0 || a.motion_frame >= static_cast<int>(poses.size())) {
      throw InputError(a.motion, 0, "--frame", std::to_string(a.motion_frame) + " is outside its " + std::to_string(poses.size()) + " frames");
    }
    pose = poses[a.motion_frame];
    where = fs::path(a.motion).filename().string() + " frame " + std::to_string(a.motion_frame);
  }
  const std::vector<Eigen::Vector3f> posed = skinned.Posed(pipeline::PartsFromPose(model, pose));
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors(rest.vertices.size());
  std::string legend;
  if (a.color == "part") {
    for (size_t v = 0; v < colors.size(); ++v) colors[v] = model::PartColor(skinned.vertex_part[v]);
    legend = "parts, left / right: torso grey, upper arms red / blue, forearms orange / cyan,\nthighs green / purple, shanks yellow / pink";
  } else if (a.color == "weight") {
    const int joint = body::JointFromName(a.joint);
    if (joint < 0) throw Error("--joint '" + a.joint + "' is not a joint (shoulder_l, elbow_l, shoulder_r, elbow_r, hip_l, knee_l, hip_r, knee_r)");
    const int child = body::JointTable(joint).child_part;
    for (size_t v = 0; v < colors.size(); ++v) {
      double share = 0;
      for (int k = 0; k < 2; ++k) share += skinned.skin[v].part[k] == child ? skinned.skin[v].weight[k] : 0.0;
      colors[v] = viz::WeightColor(share);
    }
    legend = "skinning weight of " + a.joint + " (its " + body::PartName(child) + "): 0 dark blue ... 1 yellow";
  } else {
    throw Error("--color '" + a.color + "' is not one of part, weight");
  }
  *title = a.mesh.filename().string() + " of " + model.name + ", " + where;
  return viz::BuildMeshView(posed, rest.faces, colors, model, pose, *title + "\n" + legend);
}

// A render folder (mmt render): per frame, the rendered image, the exact one (synthetic captures),
// the error on the body (|render - truth| x 4, viridis), the provenance (source camera by colour, darker for
// earlier source frames), the mesh in the target pose from the same camera by part, and the holes.
struct RenderFolder {
  fs::path dir;
  int frames = 0, source_frames = 1;
  BenchReport report;  // render.json
  // For the mesh from each frame's virtual camera (when cameras.yaml and the inputs are there).
  capture::Rig cameras;
  std::optional<raster::SkinnedMesh> mesh;
  body::BodyModel model;
  std::vector<body::Pose> poses;
};

RenderFolder OpenRenderFolder(const fs::path& dir) {
  RenderFolder rf;
  rf.dir = dir;
  rf.report = ReadReport(dir / "render.json");
  const double frames = rf.report.Metric("frames");
  if (!(frames >= 1 && frames <= 1e7)) throw InputError((dir / "render.json").string(), 0, "metrics.frames", "missing, or not a number of frames");
  rf.frames = static_cast<int>(frames);
  if (const ConfigValue* j = rf.report.Config("source_frames"); j && std::holds_alternative<int64_t>(*j)) {
    rf.source_frames = static_cast<int>(std::clamp<int64_t>(std::get<int64_t>(*j), 1, 100000));
  }
  // The mesh in each frame's pose: render.json names the model ("truth": the capture's) and the
  // motion, cameras.yaml the virtual cameras.
  const std::string model = rf.report.ConfigText("model"), motion = rf.report.ConfigText("motion");
  if (fs::exists(dir / "cameras.yaml") && !model.empty() && !motion.empty()) {
    const fs::path capture = fs::path(rf.report.scene).parent_path();
    const fs::path mdir = model == "truth" ? capture::TruthDir(capture) : fs::path(model);
    const fs::path ply = model == "truth" ? mdir / "subject.ply" : mdir / "mesh.ply";
    if (fs::exists(ply) && fs::exists(mdir / "model.yaml") && fs::exists(motion)) {
      rf.cameras = capture::ReadRig(dir / "cameras.yaml");
      rf.model = body::ReadBodyModel(mdir / "model.yaml");
      rf.mesh = raster::ReadSkinnedMesh(ply, "make it with mmt mesh --model DIR");
      rf.poses = motion::RetargetToModel(motion::LoadMotion(motion), rf.model);
    }
  }
  return rf;
}

// The mesh posed for `frame`, coloured by part, rendered by VTK from that frame's virtual camera.
bool MeshFromVirtualCamera(const RenderFolder& rf, int frame, Image8* out) {
  if (!rf.mesh || frame >= rf.cameras.size() || frame >= static_cast<int>(rf.poses.size())) return false;
  const capture::Camera& cam = rf.cameras.cameras[frame];
  viz::Scene s;
  s.background = Eigen::Vector3d(0, 0, 0);
  viz::MeshSet m;
  m.vertices = rf.mesh->Posed(pipeline::PartsFromPose(rf.model, rf.poses[frame]));
  m.faces = rf.mesh->rest.faces;
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    m.colors.push_back(model::PartColor(rf.mesh->skin[v].Dominant()));
  }
  s.meshes.push_back(std::move(m));
  const Eigen::Matrix3d Rt = cam.cam_from_world.rotation.transpose();
  viz::ViewCamera vc;
  vc.eye = cam.CenterInWorld();
  vc.target = vc.eye + Rt * Eigen::Vector3d::UnitZ();
  vc.up = -(Rt * Eigen::Vector3d::UnitY());
  vc.view_angle_deg = 2 * std::atan(0.5 * cam.height / cam.fy) * 180 / M_PI;
  viz::OffscreenRenderer r(cam.width, cam.height);
  const viz::RgbImage img = r.Render(s, vc);
  *out = Image8(img.width, img.height, 3);
  out->data = img.pixels;
  return true;
}

}  // namespace

// Six images of one size in a 2 x 3 grid (seen by GridCamera), a title and a legend line below.
viz::Scene ImageGridScene(const std::vector<const Image8*>& tiles, const std::string& title, const std::string& legend) {
  viz::Scene s;
  s.background = Eigen::Vector3d(0.15, 0.15, 0.17);
  const double tw = 1.0, th = tw * tiles.front()->height / tiles.front()->width, gap = 0.05;
  for (size_t t = 0; t < tiles.size(); ++t) {
    const double x0 = (t % 3) * (tw + gap), z0 = -static_cast<double>(t / 3) * (th + gap);
    viz::ImageQuad q;
    q.corners = {Eigen::Vector3d(x0, 0, z0), Eigen::Vector3d(x0 + tw, 0, z0), Eigen::Vector3d(x0 + tw, 0, z0 - th), Eigen::Vector3d(x0, 0, z0 - th)};
    q.width = tiles[t]->width;
    q.height = tiles[t]->height;
    q.rgb = tiles[t]->data;
    s.images.push_back(std::move(q));
  }
  viz::TextLabel l;
  l.color = Eigen::Vector3d(0.95, 0.95, 0.95);
  l.size_pt = 14;
  l.text = title;
  l.y_px = 34;
  s.labels.push_back(l);
  l.text = legend;
  l.y_px = 10;
  s.labels.push_back(l);
  return s;
}

viz::ViewCamera GridCamera() {
  viz::ViewCamera c;
  c.target = Eigen::Vector3d(1.55, 0, -0.80);
  c.eye = c.target + Eigen::Vector3d(0, -3.3, 0);
  c.up = Eigen::Vector3d::UnitZ();
  c.view_angle_deg = 40;
  return c;
}

namespace {

// `mesh_tiles` (optional): the VTK mesh tiles made beforehand (an interactive window is open while
// frames play, so no offscreen window is made then).
viz::Scene RenderFrameScene(const RenderFolder& rf, int frame, const std::vector<Image8>* mesh_tiles = nullptr) {
  char name[16];
  std::snprintf(name, sizeof(name), "%06d.png", frame);
  const Image8 render = capture::ReadColorImage(rf.dir / "frames" / name);
  const int w = render.width, h = render.height;
  const bool has_truth = fs::exists(rf.dir / "truth" / name);
  const Image8 truth = has_truth ? capture::ReadColorImage(rf.dir / "truth" / name) : Image8(w, h, 3, 0);
  const Image8 prov = capture::ReadColorImage(rf.dir / "provenance" / name);
  const Image8 parts = capture::ReadColorImage(rf.dir / "parts" / name);
  Image8 mesh_tile;
  if (mesh_tiles) {
    if (frame < static_cast<int>(mesh_tiles->size())) mesh_tile = (*mesh_tiles)[frame];
  } else {
    MeshFromVirtualCamera(rf, frame, &mesh_tile);
  }
  const bool vtk_mesh = mesh_tile.width == w && mesh_tile.height == h;
  const Image8 holes = capture::ReadMaskImage(rf.dir / "holes" / name);
  Image8 error(w, h, 3, 0), prov_rgb(w, h, 3, 0), hole_rgb(w, h, 3, 0);
  for (int p = 0; p < w * h; ++p) {
    const bool on_body = parts.data[3 * p] || parts.data[3 * p + 1] || parts.data[3 * p + 2];
    if (has_truth && on_body) {  // the background is not rendered from the sources: no error there
      double e = 0;
      for (int c = 0; c < 3; ++c) e += std::abs(render.data[3 * p + c] - truth.data[3 * p + c]) / 3.0;
      const auto col = viz::WeightColor(std::min(1.0, 4.0 * e / 255.0));
      for (int c = 0; c < 3; ++c) error.data[3 * p + c] = col[c];
    }
    if (prov.data[3 * p + 2] == 255) {
      const Eigen::Vector3d col = viz::CategoryColor(prov.data[3 * p] - 1) * (0.45 + 0.55 * prov.data[3 * p + 1] / std::max(1, rf.source_frames - 1));
      for (int c = 0; c < 3; ++c) prov_rgb.data[3 * p + c] = static_cast<uint8_t>(std::clamp(255.0 * col[c], 0.0, 255.0));
    }
    if (holes.data[p])
      hole_rgb.data[3 * p + 0] = 255;
    else if (on_body)
      for (int c = 0; c < 3; ++c) hole_rgb.data[3 * p + c] = 90;
  }
  std::string psnr;
  if (const double db = rf.report.Metric("psnr_db.frame" + std::to_string(frame)); !std::isnan(db)) {
    char b[48];
    std::snprintf(b, sizeof(b), ", PSNR %.2f dB", db);
    psnr = b;
  }
  char line[256];
  std::snprintf(line, sizeof(line), "%s frame %d of %d%s", rf.dir.filename().string().c_str(), frame, rf.frames, psnr.c_str());
  const std::string legend = std::string("top: render | truth") + (has_truth ? "" : " (none: not a synthetic capture)") +
                             " | error x4 on the body (viridis);  bottom: provenance (camera colour, darker = earlier frame) | mesh by part" +
                             (vtk_mesh ? std::string(" (VTK, from the virtual camera)") : std::string(" (item buffer)")) + " | holes (red)";
  return ImageGridScene({&render, &truth, &error, &prov_rgb, vtk_mesh ? &mesh_tile : &parts, &hole_rgb}, line, legend);
}

}  // namespace

viz::HullView MeshViewOfFrame(const fs::path& mesh, const std::string& motion, int frame, std::string* title) {
  MeshViewArgs m;
  m.mesh = mesh;
  m.motion = motion;
  m.motion_frame = frame;
  return BuildMeshViewFromFiles(m, title);
}

// A rig file: the cameras' frusta over the floor grid, with what posed them (mmt calibrate rig's
// <stem>_targets.yaml beside it: the points red, each board view's corners in a colour of its own).
void ViewRigFile(const fs::path& file, const std::string& snapshot, int width, int height) {
  const capture::Rig rig = capture::ReadRig(file);
  viz::Scene scene;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const capture::Camera& c : rig.cameras) {
    lo = lo.cwiseMin(c.CenterInWorld());
    hi = hi.cwiseMax(c.CenterInWorld());
  }
  const double extent = std::max(1.0, 0.5 * (hi - lo).head<2>().maxCoeff());
  viz::AddFloorGrid(std::ceil(extent + 0.5), 0.5, &scene);
  viz::AddRig(rig, 0.25 * extent, &scene);
  const fs::path targets = file.parent_path() / (file.stem().string() + "_targets.yaml");
  int views = 0, points = 0;
  if (fs::exists(targets)) {
    const calib::PointObservations t = calib::ReadPointObservations(targets);
    std::map<std::string, viz::SphereSet> sets;
    for (const auto& [name, x] : t.points) {
      const size_t dot = name.find('.');
      const bool board = name.rfind("board", 0) == 0 && dot != std::string::npos;
      viz::SphereSet& s = sets[board ? name.substr(0, dot) : std::string("points")];
      s.centers.push_back(x);
      if (board) {
        s.radius_m = 0.008 * extent;
      } else {
        s.radius_m = 0.02 * extent;
        ++points;
      }
    }
    for (auto& [key, set] : sets) {
      if (key == "points")
        set.color = Eigen::Vector3d(0.85, 0.1, 0.1);
      else
        set.color = viz::CategoryColor(views++ + 3);
      scene.spheres.push_back(set);
    }
  }
  char line[256];
  std::snprintf(line, sizeof line, "%s: %d cameras%s", file.filename().string().c_str(), rig.size(),
                fs::exists(targets) ? (", " + std::to_string(points) + " points, " + std::to_string(views) + " board views").c_str() : "");
  scene.labels.push_back({line, 10, 10, 16});
  viz::ViewCamera cam;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  cam.target = Eigen::Vector3d(centre.x(), centre.y(), 0.3 * hi.z());
  cam.eye = cam.target + Eigen::Vector3d(1.2, -1.6, 1.1) * (extent + 1.0) * 1.6;
  if (!snapshot.empty()) {
    viz::RenderSnapshot(scene, cam, width, height, snapshot);
    Wrote(snapshot);
  } else {
    viz::ShowInteractive(scene, cam, width, height, "mmt view: " + file.string());
  }
}

void AddViewCommand(CLI::App& app) {
  struct Args {
    viz::CaptureViewOptions options;
    std::string dir, snapshot;
    int width = 1280, height = 900;
    bool no_images = false, mesh = false;
    MeshViewArgs mesh_args;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("view", "Inspect a capture, model, mesh, render or run folder in VTK");
  c->add_option("DIR", a->dir,
                "a rig file (rig.yaml: the cameras, and the targets of mmt calibrate rig), capture folder, model folder (model.yaml, parts.ply: mmt "
                "model build), a mesh.ply (mmt mesh), a render folder (mmt render), "
                "or a run folder (mmt demo: --sequence picks the transfer, e.g. subject1_throw)")
      ->required();
  c->add_option("--sequence", a->options.sequence, "sequence to show (default: the turntable, else the first)");
  c->add_option("--frame", a->options.frame, "frame to show (of the sequence, or of --motion)")->check(Bounded(0, 10000000))->capture_default_str();
  c->add_flag("--no-images", a->no_images, "leave out the images on the camera frusta");
  c->add_option("--snapshot", a->snapshot, "render headless to this PNG instead of opening a window");
  c->add_option("--size", a->width, "snapshot width in pixels (height follows at 10:7)")->check(Bounded(64, 8192))->capture_default_str();
  c->add_flag("--mesh", a->mesh, "a model folder's mesh.ply (mmt mesh) instead of its voxels; also when DIR is a .ply file");
  c->add_option("--color", a->mesh_args.color, "mesh colours: part, or weight (of --joint)")->capture_default_str();
  c->add_option("--joint", a->mesh_args.joint, "the joint whose skinning weight --color weight shows")->capture_default_str();
  c->add_option("--motion", a->mesh_args.motion, "a BVH (or ASF/AMC) whose frame --frame poses the mesh (default: rest pose)");
  c->callback([a] {
    const int h = a->width * 7 / 10;
    const fs::path dir(a->dir);
    std::error_code ec;
    if (!fs::exists(dir, ec)) ThrowInputError(a->dir, 0, "", "no such file or folder (mmt view shows a capture, model, mesh, render or run folder)");
    if (fs::is_regular_file(dir, ec) && (dir.extension() == ".yaml" || dir.extension() == ".yml")) {
      ViewRigFile(dir, a->snapshot, a->width, h);
      return;
    }
    if (IsRunFolder(dir)) {
      ViewRunFolder(dir, a->options.sequence, a->options.frame, a->snapshot, a->width, h);
      return;
    }
    if (fs::exists(dir / "render.json")) {
      const RenderFolder rf = OpenRenderFolder(dir);
      if (rf.frames <= 0) throw InputError((dir / "render.json").string(), 0, "metrics.frames", "no frames");
      if (!a->snapshot.empty()) {
        if (a->options.frame < 0 || a->options.frame >= rf.frames) {
          throw InputError((dir / "render.json").string(), 0, "--frame",
                           std::to_string(a->options.frame) + " is outside its " + std::to_string(rf.frames) + " frames");
        }
        viz::RenderSnapshot(RenderFrameScene(rf, a->options.frame), GridCamera(), a->width, h, a->snapshot);
        Wrote(a->snapshot);
      } else {
        std::vector<Image8> tiles(rf.frames);
        Progress progress("mesh views", rf.frames);
        for (int i = 0; i < rf.frames; ++i) {
          MeshFromVirtualCamera(rf, i, &tiles[i]);
          progress.Advance();
        }
        progress.Finish();
        viz::PlayInteractive([&rf, &tiles](int i) { return RenderFrameScene(rf, i, &tiles); }, rf.frames, 10.0, GridCamera(), a->width, h,
                             "mmt view: " + dir.string());
      }
      return;
    }
    if (a->mesh || dir.extension() == ".ply") {
      a->mesh_args.mesh = dir.extension() == ".ply" ? dir : dir / "mesh.ply";
      if (!fs::exists(a->mesh_args.mesh)) throw InputError(a->mesh_args.mesh.string(), 0, "", "missing (make it with mmt mesh --model DIR)");
      a->mesh_args.motion_frame = a->options.frame;
      std::string title;
      const viz::HullView v = BuildMeshViewFromFiles(a->mesh_args, &title);
      if (!a->snapshot.empty()) {
        viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
        Wrote(a->snapshot);
      } else {
        viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: " + title);
      }
      return;
    }
    if (std::filesystem::exists(std::filesystem::path(a->dir) / "model.yaml") &&
        std::filesystem::exists(std::filesystem::path(a->dir) / "parts.ply")) {
      // A model folder: parts in colours, joints as spheres, hinge axes as lines.
      const model::KinematicModel m = model::ReadKinematicModel(a->dir);
      if (m.voxels.Count() == 0) throw Error(a->dir + "/voxels.occ: missing or empty (the model's voxels)");
      std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors;
      for (uint8_t l : m.labels) colors.push_back(model::PartColor(l));
      const viz::HullView v = viz::BuildModelView(m.voxels, m.surface, colors, m.body);
      if (!a->snapshot.empty()) {
        viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
        Wrote(a->snapshot);
      } else {
        viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: model " + m.body.name);
      }
      return;
    }
    if (!fs::exists(capture::RigPath(dir), ec)) {
      ThrowInputError(a->dir, 0, "",
                      "not a capture, model, mesh, render or run folder (none of rig.yaml, model.yaml with parts.ply, "
                      "mesh.ply, render.json, config.json with captures/ is here)");
    }
    a->options.capture = a->dir;
    a->options.images = !a->no_images;
    const viz::CaptureView v = viz::BuildCaptureView(a->options);
    if (!a->snapshot.empty()) {
      viz::RenderSnapshot(v.scene, v.camera, a->width, h, a->snapshot);
      Wrote(a->snapshot);
    } else {
      viz::ShowInteractive(v.scene, v.camera, a->width, h, "mmt view: " + v.title);
    }
  });
}

}  // namespace mmt::cli
