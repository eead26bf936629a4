// mmt view: the VTK viewer; --snapshot renders the same view headless.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "mmt/body/model_io.h"
#include "mmt/core/error.h"
#include "mmt/mesh/skinning.h"
#include "mmt/model/kinematic.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/viz/capture_view.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"

namespace mmt::cli {
namespace {

namespace fs = std::filesystem;

struct MeshViewArgs {
  fs::path mesh;           // mesh.ply (mmt mesh), model.yaml beside it
  std::string color = "part", joint = "elbow_l", motion;
  int motion_frame = 0;
};

// The mesh of `mmt mesh`, skinned into a frame of a BVH (or the rest pose), coloured by part or by
// the weight of one joint (its child part's share of each vertex).
viz::HullView BuildMeshViewFromFiles(const MeshViewArgs& a, std::string* title) {
  const fs::path model_file = a.mesh.parent_path() / "model.yaml";
  if (!fs::exists(model_file)) throw InputError(model_file.string(), 0, "", "missing (the body model beside the mesh)");
  const body::BodyModel model = body::ReadBodyModel(model_file);
  raster::MeshAttributes attr;
  raster::TriangleMesh rest = raster::ReadPly(a.mesh, &attr);
  for (const char* key : {"part", "skin_part0", "skin_part1"})
    if (attr.vertex_uchar[key].size() != rest.vertices.size()) throw InputError(a.mesh.string(), 0, key, "vertex property missing (write the mesh with mmt mesh)");
  for (const char* key : {"skin_weight0", "skin_weight1"})
    if (attr.vertex_float[key].size() != rest.vertices.size()) throw InputError(a.mesh.string(), 0, key, "vertex property missing (write the mesh with mmt mesh)");
  mesh::SkinWeights w;
  w.part.resize(rest.vertices.size());
  w.weight.resize(rest.vertices.size());
  for (size_t v = 0; v < rest.vertices.size(); ++v) {
    w.part[v] = {attr.vertex_uchar["skin_part0"][v], attr.vertex_uchar["skin_part1"][v]};
    w.weight[v] = {attr.vertex_float["skin_weight0"][v], attr.vertex_float["skin_weight1"][v]};
    for (int k = 0; k < 2; ++k)
      if (w.part[v][k] >= body::kNumParts) throw InputError(a.mesh.string(), 0, "skin_part" + std::to_string(k), "vertex " + std::to_string(v) + " names no part");
  }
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
  std::vector<Eigen::Vector3f> posed;
  mesh::SkinMesh(rest, w, model, pose, &posed);
  std::vector<Eigen::Matrix<uint8_t, 3, 1>> colors(rest.vertices.size());
  std::string legend;
  if (a.color == "part") {
    for (size_t v = 0; v < colors.size(); ++v) colors[v] = model::PartColor(attr.vertex_uchar["part"][v]);
    legend = "parts, left / right: torso grey, upper arms red / blue, forearms orange / cyan,\nthighs green / purple, shanks yellow / pink";
  } else if (a.color == "weight") {
    const int joint = body::JointFromName(a.joint);
    if (joint < 0) throw Error("--joint '" + a.joint + "' is not a joint (shoulder_l, elbow_l, shoulder_r, elbow_r, hip_l, knee_l, hip_r, knee_r)");
    const int child = body::JointTable(joint).child_part;
    for (size_t v = 0; v < colors.size(); ++v) {
      double share = 0;
      for (int k = 0; k < 2; ++k) share += w.part[v][k] == child ? w.weight[v][k] : 0.0;
      colors[v] = viz::WeightColor(share);
    }
    legend = "skinning weight of " + a.joint + " (its " + body::PartName(child) + "): 0 dark blue ... 1 yellow";
  } else {
    throw Error("--color '" + a.color + "' is not one of part, weight");
  }
  *title = a.mesh.filename().string() + " of " + model.name + ", " + where;
  return viz::BuildMeshView(posed, rest.faces, colors, model, pose, *title + "\n" + legend);
}

}  // namespace

void AddViewCommand(CLI::App& app) {
  struct Args {
    viz::CaptureViewOptions options;
    std::string dir, snapshot;
    int width = 1280, height = 900;
    bool no_images = false, mesh = false;
    MeshViewArgs mesh_args;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("view", "Inspect a capture folder (rig, surface, skeleton, images) or a model folder (parts, joints, hinge axes) in VTK");
  c->add_option("DIR", a->dir, "capture folder, model folder (model.yaml, parts.ply: mmt model build), or a mesh.ply (mmt mesh)")->required();
  c->add_option("--sequence", a->options.sequence, "sequence to show (default: the turntable, else the first)");
  c->add_option("--frame", a->options.frame, "frame to show (of the sequence, or of --motion)")->capture_default_str();
  c->add_flag("--no-images", a->no_images, "leave out the images on the camera frusta");
  c->add_option("--snapshot", a->snapshot, "render headless to this PNG instead of opening a window");
  c->add_option("--size", a->width, "snapshot width in pixels (height follows at 10:7)")->capture_default_str();
  c->add_flag("--mesh", a->mesh, "a model folder's mesh.ply (mmt mesh) instead of its voxels; also when DIR is a .ply file");
  c->add_option("--color", a->mesh_args.color, "mesh colours: part, or weight (of --joint)")->capture_default_str();
  c->add_option("--joint", a->mesh_args.joint, "the joint whose skinning weight --color weight shows")->capture_default_str();
  c->add_option("--motion", a->mesh_args.motion, "a BVH (or ASF/AMC) whose frame --frame poses the mesh (default: rest pose)");
  c->callback([a] {
    const int h = a->width * 7 / 10;
    const fs::path dir(a->dir);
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
