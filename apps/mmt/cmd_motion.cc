// mmt motion info | convert

#include <cstdio>
#include <map>
#include <memory>

#include "commands.h"
#include "mmt/body/body_model.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/core/timer.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/motion_io.h"
#include "mmt/motion/retarget.h"

namespace mmt::cli {
namespace {

struct MotionArgs {
  std::string input, output, asf, json, up = "auto";
  double fps = 120.0;
  bool to_model = false;
  bool z_up = false;
  double units_per_metre = 1.0;
  std::vector<std::string> map;
};

void AddLoadOptions(CLI::App* c, MotionArgs* a) {
  c->add_option("--asf", a->asf, "ASF skeleton of an AMC file (default: <subject>.asf beside it)");
  c->add_option("--fps", a->fps, "frame rate of an AMC file (AMC does not store one)")->capture_default_str()->check(Bounded(1, 10000));
}

motion::LoadMotionOptions LoadOptions(const MotionArgs& a) {
  motion::LoadMotionOptions o;
  o.asf = a.asf;
  o.amc_fps = a.fps;
  return o;
}

void RunInfo(const MotionArgs& a) {
  Timer t;
  const motion::MotionClip clip = motion::LoadMotion(a.input, LoadOptions(a));
  const double read_ms = t.ElapsedMs();
  const motion::MotionSummary s = motion::Summarize(clip);
  std::fputs(motion::FormatSummary(s, a.input).c_str(), stdout);
  if (!a.json.empty()) {
    BenchReport r;
    r.stage = "motion_info";
    r.scene = a.input;
    r.SetConfig("file", a.input);
    r.SetConfig("format", s.format);
    r.SetMetric("frames", s.frames);
    r.SetMetric("fps", s.fps);
    r.SetMetric("duration_s", s.duration_s);
    r.SetMetric("joints", s.joints);
    r.SetMetric("channels", s.channels);
    r.SetTiming("read", read_ms);
    WriteJson(r, a.json);
    Wrote(a.json);
  }
}

void RunConvert(const MotionArgs& a) {
  Timer t;
  const motion::MotionClip clip = motion::LoadMotion(a.input, LoadOptions(a));
  BenchReport r;
  r.stage = "motion_convert";
  r.scene = a.input;
  r.SetConfig("input", a.input);
  r.SetConfig("output", a.output);
  r.SetConfig("to_model", a.to_model);
  if (!a.to_model) {
    motion::WriteBvh(clip, a.output);
    r.SetMetric("frames", clip.num_frames());
  } else {
    motion::RetargetOptions ro;
    ro.up_axis = a.up;
    for (const std::string& m : a.map) {
      const size_t eq = m.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == m.size()) {
        throw Error("--map '" + m + "': expected key=JointName, e.g. upper_arm_l=LeftArm");
      }
      ro.joint_map[m.substr(0, eq)] = m.substr(eq + 1);
    }
    const body::BodyModel model = body::DefaultBodyModel();
    motion::RetargetReport rep;
    const auto poses = motion::RetargetToModel(clip, model, ro, &rep);
    motion::ModelClipOptions mo;
    mo.units_per_metre = a.units_per_metre;
    mo.y_up = !a.z_up;
    motion::WriteBvh(motion::ModelMotionToClip(model, poses, clip.frame_time_s, mo), a.output);
    std::printf("retargeted %d frames onto the 22-DOF model '%s': up axis %s, scale %.6g m per unit\n", rep.frames, model.name.c_str(),
                rep.up_axis.c_str(), rep.scale);
    std::printf("hinge projection residual (deg), mean / max:");
    for (int h = 0; h < 4; ++h) {
      std::printf("  %s %.2f / %.2f", motion::HingeNames()[h], rep.hinge_residual_deg_mean[h], rep.hinge_residual_deg_max[h]);
      r.SetMetric(std::string("hinge_residual_deg_mean_") + motion::HingeNames()[h], rep.hinge_residual_deg_mean[h]);
      r.SetMetric(std::string("hinge_residual_deg_max_") + motion::HingeNames()[h], rep.hinge_residual_deg_max[h]);
    }
    std::printf("\nhinge axes measured from the motion:");
    for (int h = 0; h < 4; ++h) std::printf(" %s %s", motion::HingeNames()[h], rep.hinge_axis_measured[h] ? "yes" : "no");
    std::printf("\nframes with a DOF beyond the model's joint limits: %d of %d", rep.frames_outside_limits, rep.frames);
    for (int d = 0; d < body::kNumDof; ++d) {
      if (rep.dof_frames_outside_limits[d] > 0) std::printf(" %s:%d", body::DofName(d), rep.dof_frames_outside_limits[d]);
    }
    std::printf("\n");
    std::printf("joint mapping:");
    for (const auto& [k, v] : rep.mapping) std::printf(" %s=%s", k.c_str(), v.c_str());
    std::printf("\n");
    r.SetConfig("up_axis", rep.up_axis);
    r.SetMetric("frames", rep.frames);
    r.SetMetric("scale", rep.scale);
    r.SetMetric("frames_outside_limits", rep.frames_outside_limits);
  }
  r.SetTiming("total", t.ElapsedMs());
  Wrote(a.output);
  if (!a.json.empty()) {
    WriteJson(r, a.json);
    Wrote(a.json);
  }
}

}  // namespace

void AddMotionCommands(CLI::App& app) {
  auto* motion = app.add_subcommand("motion", "Motion files: BVH and ASF/AMC information and conversion");
  motion->require_subcommand(1);
  auto args = std::make_shared<MotionArgs>();

  auto* info = motion->add_subcommand("info", "Print frames, fps, joints and duration of a BVH or AMC file");
  info->add_option("FILE", args->input, "motion file (.bvh, or .amc with its .asf)")->required();
  AddLoadOptions(info, args.get());
  info->add_option("--json", args->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  info->callback([args] { RunInfo(*args); });

  auto* convert = motion->add_subcommand("convert", "Convert a motion file to BVH, optionally retargeted onto the 22-DOF model");
  convert->add_option("IN", args->input, "motion file (.bvh, or .amc with its .asf)")->required();
  convert->add_option("OUT", args->output, "BVH file to write")->required();
  AddLoadOptions(convert, args.get());
  auto* to_model = convert->add_flag("--to-model", args->to_model, "retarget onto the default 22-DOF body model (docs/formats.md, joint mapping)");
  // The model BVH's options mean nothing without --to-model: refused rather than ignored.
  convert->add_option("--up", args->up, "with --to-model: up axis of the input skeleton: auto, x, y, z, -x, -y, -z")
      ->capture_default_str()
      ->needs(to_model);
  convert->add_option("--map", args->map, "with --to-model: landmark mapping override key=JointName, e.g. upper_arm_l=LeftArm (repeatable)")
      ->needs(to_model);
  convert
      ->add_option("--units-per-metre", args->units_per_metre,
                   "with --to-model: length unit of the written model BVH (1 = metres, as Blender's BVH import reads it by default; 100 = cm)")
      ->capture_default_str()
      ->check(Bounded(0.001, 10000))
      ->needs(to_model);
  convert
      ->add_flag("--z-up", args->z_up,
                 "with --to-model: write the model BVH in our Z-up world axes instead of BVH's Y-up (Blender's default import, Y up, "
                 "then lays the armature on its back: choose Z up in its import settings)")
      ->needs(to_model);
  convert->add_option("--json", args->json, "write a report of the conversion to this file");
  convert->callback([args] { RunConvert(*args); });
}

}  // namespace mmt::cli
