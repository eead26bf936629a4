// 001 - Motion retargeting onto the paper's 22-DOF body.
//
// The paper's target motions come from motion capture (its figure 5 takes one "from a motion
// database"). Any real skeleton has more joints than our nine rigid parts, other proportions, another
// rest pose and another up axis. This notebook takes CMU trial 01_01 (playground jumps, 31 joints,
// Y-up, T-pose rest) and maps it onto the default subject, then shows what the mapping keeps:
//   - every limb bone of the model points where the source bone points (exactly, by construction),
//   - the elbows and knees, which have one DOF here, keep the part of the source's rotation about
//     the hinge axis; the rest is the projection residual (CMU's elbows and knees have one DOF too,
//     so it is zero once the hinge axis is measured from the motion),
//   - frames beyond the model's joint limits are counted, not clamped.
//
// Usage: notebook_001_motion_retargeting --out DIR [--quick] [--file BVH_OR_AMC]

#include <cstdio>
#include <cstring>
#include <string>

#include "mmt/body/exercise.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/timer.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"
#include "mmt/viz/offscreen.h"

using namespace mmt;

int main(int argc, char** argv) {
  std::filesystem::path out = "runs/notebooks/001_motion_retargeting";
  std::filesystem::path file;
  bool quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out = argv[++i];
    else if (!std::strcmp(argv[i], "--file") && i + 1 < argc)
      file = argv[++i];
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else {
      std::fprintf(stderr, "usage: %s --out DIR [--quick] [--file BVH_OR_AMC]\n", argv[0]);
      return 2;
    }
  }
  try {
    // 1. The source motion: CMU 01_01 when the real data is beside the project.
    if (file.empty()) {
      const char* env = std::getenv("MMT_REALDATA");
      const std::filesystem::path dir = env ? env : "../shared/realdata";
      if (std::filesystem::exists(dir / "cmu-mocap/01_01.bvh")) file = dir / "cmu-mocap/01_01.bvh";
    }
    const body::BodyModel model = body::DefaultBodyModel();
    motion::MotionClip clip;
    std::string source;
    if (!file.empty()) {
      clip = motion::LoadMotion(file);
      source = file.string();
    } else {
      std::vector<body::Pose> poses;
      for (int j = 0; j < body::kNumJoints; ++j) {
        for (const auto& p : body::ExerciseMotion(model, j, 20)) poses.push_back(p);
      }
      clip = motion::ModelMotionToClip(model, poses, 1.0 / 30);
      source = "built-in exercise motion (real data not found)";
    }

    // 2. Retarget.
    Timer t;
    motion::RetargetReport rep;
    const std::vector<body::Pose> poses = motion::RetargetToModel(clip, model, {}, &rep);
    const double ms = t.ElapsedMs();
    std::filesystem::create_directories(out);
    motion::WriteBvh(motion::ModelMotionToClip(model, poses, clip.frame_time_s), out / "retargeted.bvh");

    // 3. The model at a few frames, side by side.
    const int panels = quick ? 3 : 6;
    const int w = quick ? 200 : 320, h = quick ? 240 : 400;
    viz::OffscreenRenderer renderer(w, h);
    viz::RgbImage strip;
    strip.width = w * panels;
    strip.height = h;
    strip.pixels.assign(static_cast<size_t>(strip.width) * h * 3, 255);
    for (int k = 0; k < panels; ++k) {
      const int f = static_cast<int>((poses.size() - 1) * (k + 0.5) / panels);
      viz::Scene scene;
      viz::AddFloorGrid(2.0, 0.5, &scene);
      viz::AddSkeleton(model, poses[f], viz::CategoryColor(0), &scene);
      scene.labels.push_back({"frame " + std::to_string(f), 6, 6, 12});
      viz::ViewCamera view;
      const Eigen::Vector3d root = poses[f].head<3>();
      view.target = Eigen::Vector3d(root.x(), root.y(), 0.9);
      view.eye = view.target + Eigen::Vector3d(2.5, -4.5, 1.2);
      view.view_angle_deg = 30;
      const viz::RgbImage img = renderer.Render(scene, view);
      for (int y = 0; y < h; ++y) {
        std::memcpy(&strip.pixels[(static_cast<size_t>(y) * strip.width + k * w) * 3], &img.pixels[static_cast<size_t>(y) * w * 3],
                    static_cast<size_t>(w) * 3);
      }
    }
    viz::WritePng(strip, out / "frames.png");

    // 4. The report.
    char buf[256];
    std::string md = "# 001 Motion retargeting onto the 22-DOF model\n\n";
    md += "Source: `" + source + "` (" + std::to_string(clip.num_frames()) + " frames, " + std::to_string(clip.joints.size()) + " joints, " +
          clip.format + ").\n\n";
    std::snprintf(buf, sizeof(buf), "Up axis %s, scale %.5g m per source unit, %.1f ms in all (%.2f us per frame).\n\n", rep.up_axis.c_str(),
                  rep.scale, ms, 1e3 * ms / std::max(1, clip.num_frames()));
    md += buf;
    md += "| hinge | axis measured from the motion | residual mean (deg) | residual max (deg) |\n|---|---|---|---|\n";
    for (int k = 0; k < 4; ++k) {
      std::snprintf(buf, sizeof(buf), "| %s | %s | %.4f | %.4f |\n", motion::HingeNames()[k], rep.hinge_axis_measured[k] ? "yes" : "no",
                    rep.hinge_residual_deg_mean[k], rep.hinge_residual_deg_max[k]);
      md += buf;
    }
    md += "\nFrames with a DOF beyond the model's limits: " + std::to_string(rep.frames_outside_limits) + " of " + std::to_string(rep.frames) +
          ".\n\n![the model at " + std::to_string(panels) + " frames](frames.png)\n";
    WriteFileAtomic(out / "report.md", md);
    std::printf("wrote %s\n", (out / "report.md").c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "notebook 001: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
