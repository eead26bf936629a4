// mmt model turntable: shape from silhouette across time on the turntable.
// mmt model build: the turntable and every joint exercise, merged into the 9-part kinematic model.
// mmt model evaluate / joint: a model against a synthetic capture's truth; one joint's exercise.

#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>

#include "commands.h"
#include "mmt/body/model_io.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/core/rotation.h"
#include "mmt/core/units.h"
#include "mmt/eval/exercise_eval.h"
#include "mmt/eval/model_eval.h"
#include "mmt/hull/hull_io.h"
#include "mmt/model/kinematic.h"
#include "mmt/model/turntable.h"

namespace mmt::cli {

namespace {

// One exercise's estimate: its motions per frame, centre, axis and segmentation; beside them,
// when `a` is given (a synthetic capture), the truth's angle and the centre's and axis's errors,
// and with `diagnostics` each frame's motion errors, the moving set and the evidence by true part.
void PrintExercise(const model::ExerciseResult& r, const eval::ExerciseAccuracy* a, bool diagnostics) {
  const bool more = a && diagnostics;
  std::printf("frame  angle_deg  true_deg  base_deg  base_mm%s\n", more ? "  rel_err_deg  base_err_deg  centre_moved_mm" : "");
  for (int f = 0; f < r.frames; ++f) {
    const Rigid3d& b = r.base_motions[f];
    const double true_deg = a && f < static_cast<int>(a->frames.size()) ? a->frames[f].true_angle_deg : NAN;
    std::printf("%5d  %9.2f  %8.2f  %8.3f  %7.2f", f, r.angle_deg[f], true_deg, RotationToAngleAxis(b.rotation).norm() * 180 / M_PI,
                b.translation.norm() * 1000);
    if (more) std::printf("  %11.2f  %12.2f  %15.1f", a->frames[f].relative_err_deg, a->frames[f].base_err_deg, a->frames[f].centre_moved_mm);
    std::printf("\n");
  }
  int moving = 0;
  for (uint8_t v : r.moving) moving += v;
  std::printf("centre (%.4f, %.4f, %.4f) m, std %.1f mm; axis (%.3f, %.3f, %.3f); %d of %zu points moving; placement %.2f px; rounds %d;",
              r.centre.x(), r.centre.y(), r.centre.z(), r.centre_std_mm, r.axis.x(), r.axis.y(), r.axis.z(), moving, r.moving.size(),
              r.placement_cost_px, r.alternations);
  for (int c : r.label_changes) std::printf(" %d", c);
  std::printf("\n");
  for (const auto& [k, v] : r.timings_ms) std::printf("  %s %.0f ms\n", k.c_str(), v);
  if (!a) return;
  std::printf("true centre (%.4f, %.4f, %.4f): error %.1f mm", a->true_centre.x(), a->true_centre.y(), a->true_centre.z(), a->centre_err_mm);
  if (std::isfinite(a->axis_err_deg)) std::printf("; axis error %.2f deg", a->axis_err_deg);
  std::printf("\n");
  if (!diagnostics) return;
  std::printf("moving set: %d right, %d wrongly moving, %d wrongly still\n", a->moving_right, a->moving_wrong, a->still_wrong);
  std::printf("unclear near the joint: %d points, label right %d, evidence sign right %d (%d at zero)\n", a->unclear, a->unclear_label_right,
              a->unclear_sign_right, a->unclear_zero);
  if (a->still_wrong > 0) {
    const Eigen::Vector3d& c = a->still_wrong_centroid;
    std::printf("wrongly still centroid (%.3f %.3f %.3f)\n", c.x(), c.y(), c.z());
  }
  std::printf("moving points by true part:");
  for (int p = 0; p < body::kNumParts; ++p) std::printf(" %s %d", body::PartName(p), a->moving_by_true_part[p]);
  const Eigen::Vector3d& cm = a->moving_centroid;
  std::printf("\nmoving centroid (%.3f, %.3f, %.3f)\nmean evidence by true part (points beyond +1 / -1 px):", cm.x(), cm.y(), cm.z());
  for (int p = 0; p < body::kNumParts; ++p)
    std::printf(" %s %.2f (%d+ %d-)", body::PartName(p), a->evidence_mean[p], a->evidence_moves[p], a->evidence_stays[p]);
  std::printf("\n");
}

// Joint, hinge and label errors against a synthetic capture's truth, per joint and part.
void PrintAccuracy(const eval::ModelAccuracy& a) {
  for (int j = 0; j < body::kNumJoints; ++j) {
    std::printf("  %-10s joint error %.1f mm", body::JointTable(j).name, a.joint_err_mm[j]);
    if (body::JointTable(j).dof == 1) std::printf("  hinge axis error %.2f deg", a.hinge_err_deg[j]);
    std::printf("\n");
  }
  std::printf("joint error mean %.1f mm, max %.1f mm; hinge axis error mean %.2f deg; label accuracy %.4f\n", a.joint_err_mm_mean, a.joint_err_mm_max,
              a.hinge_err_deg_mean, a.label_accuracy);
  for (int p = 0; p < body::kNumParts; ++p) {
    std::printf("  %-12s label accuracy %.4f; taken for", body::PartName(p), a.part_accuracy[p]);
    for (int q = 0; q < body::kNumParts; ++q) {
      if (q != p && a.confusion[p][q] > 0) std::printf(" %s %d", body::PartName(q), a.confusion[p][q]);
    }
    std::printf("\n");
  }
}

}  // namespace

void AddModelCommands(CLI::App& app) {
  auto* model = app.add_subcommand("model", "Kinematic model acquisition: turntable shape, joints from the exercises");
  model->require_subcommand(1);
  struct Args {
    model::TurntableOptions options;
    std::string capture, out, voxel = "7.8125mm", refined = "5mm", json;
    bool no_loop = false;
  };
  auto a = std::make_shared<Args>();
  auto* tt = model->add_subcommand("turntable", "Recover the turntable's motion (SFSAT) and carve the refined hull");
  tt->add_option("--capture", a->capture, "capture folder")->required();
  tt->add_option("--out", a->out, "model folder (writes <out>/turntable/)")->required();
  tt->add_option("--sequence", a->options.sequence, "turntable sequence")->capture_default_str();
  tt->add_option("--strategy", a->options.strategy, "alignment strategy: icp_point, icp_plane, silhouette, csp, gicp")->capture_default_str();
  tt->add_option("--voxel", a->voxel, "per-frame hull voxel")->check(BoundedLength(0.0005, 0.5))->capture_default_str();
  tt->add_option("--refined-voxel", a->refined, "refined hull voxel")->check(BoundedLength(0.0005, 0.5))->capture_default_str();
  tt->add_option("--frames", a->options.frames, "use the first N frames (0: all)")->check(Bounded(0, 1000000))->capture_default_str();
  tt->add_option("--points", a->options.align.max_points, "points (CSPs or voxels) each pair's alignment uses per direction")
      ->check(Bounded(10, 1000000))
      ->capture_default_str();
  tt->add_option("--refined-miss-fraction", a->options.refined_miss_fraction,
                 "the refined hull keeps voxels outside at most this share of the J x K silhouettes (0: strict; ~0.02 against "
                 "silhouette and calibration errors)")
      ->check(Bounded(0, 0.99))
      ->capture_default_str();
  tt->add_flag("--no-loop-closure", a->no_loop, "the sequence is not a full revolution");
  tt->add_option("--threads", a->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  tt->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  tt->callback([a] {
    model::TurntableOptions o = a->options;
    o.observe.hull.voxel_m = ParseLength(a->voxel);
    o.refined_voxel_m = ParseLength(a->refined);
    o.loop_closure = !a->no_loop;
    const capture::CaptureFolder cap(a->capture);
    const model::TurntableResult r = model::BuildTurntableModel(cap, o);
    model::WriteTurntableModel(r, o, a->out);
    int ambiguous = 0;
    for (const auto& s : r.pair_summaries) ambiguous += s.ambiguous;
    std::printf(
        "turntable: %d frames, %zu pairs aligned with %s; loop drift %.3f deg / %.2f mm before closure; refined hull %zu voxels "
        "(%.4f m^3); %d ambiguous pairs\n",
        r.frames, r.pair_motions.size(), o.strategy.c_str(), r.loop_drift_deg, r.loop_drift_mm, r.refined.Count(), r.refined.Volume(), ambiguous);
    Wrote((std::filesystem::path(a->out) / "turntable").string());
    if (!a->json.empty()) {
      BenchReport rep;
      rep.stage = "model_turntable";
      rep.scene = a->capture;
      rep.SetConfig("strategy", o.strategy);
      rep.SetConfig("voxel_m", o.observe.hull.voxel_m);
      rep.SetConfig("refined_voxel_m", o.refined_voxel_m);
      rep.SetConfig("refined_miss_fraction", o.refined_miss_fraction);
      rep.SetMetric("frames", r.frames);
      rep.SetMetric("loop_drift_deg", r.loop_drift_deg);
      rep.SetMetric("loop_drift_mm", r.loop_drift_mm);
      rep.SetMetric("refined_volume_m3", r.refined.Volume());
      rep.SetMetric("ambiguous_pairs", ambiguous);
      for (const auto& [k, v] : r.timings_ms) rep.SetTiming(k, v);
      WriteJson(rep, a->json);
      Wrote(a->json);
    }
  });

  struct BuildArgs {
    model::BuildOptions options;
    std::string capture, out, json, refined = "5mm";
    bool evaluate = false;
  };
  auto b = std::make_shared<BuildArgs>();
  auto* bd = model->add_subcommand("build", "Turntable shape plus every joint's exercise: the 9-part kinematic model (model.yaml, parts.ply)");
  bd->add_option("--capture", b->capture, "capture folder")->required();
  bd->add_option("--out", b->out, "model folder")->required();
  bd->add_option("--exercise-prefix", b->options.exercise_prefix, "joint j's exercise is <prefix><joint name>")->capture_default_str();
  bd->add_option("--refined-miss-fraction", b->options.turntable.refined_miss_fraction, "see mmt model turntable")
      ->check(Bounded(0, 0.99))
      ->capture_default_str();
  bd->add_option("--refined-voxel", b->refined, "refined hull voxel (see mmt model turntable)")
      ->check(BoundedLength(0.0005, 0.5))
      ->capture_default_str();
  bd->add_option("--turntable-points", b->options.turntable.align.max_points,
                 "points each turntable pair's alignment uses (mmt model turntable --points)")
      ->check(Bounded(10, 1000000))
      ->capture_default_str();
  bd->add_option("--alternations", b->options.exercise.alternations, "segmentation / alignment rounds at most")
      ->check(Bounded(1, 100))
      ->capture_default_str();
  bd->add_option("--base-points", b->options.exercise.base_points, "points aligned per frame for the motion of the rest")
      ->check(Bounded(10, 1000000))
      ->capture_default_str();
  bd->add_option("--moving-points", b->options.exercise.moving_points, "points aligned per frame for the moving part")
      ->check(Bounded(10, 1000000))
      ->capture_default_str();
  bd->add_option("--solver-iterations", b->options.exercise.solver_iterations, "solver iterations per alignment")
      ->check(Bounded(1, 10000))
      ->capture_default_str();
  bd->add_option("--search", b->options.exercise.search_deg, "exercises: rotations searched up to this far a frame (degrees)")
      ->check(Bounded(0, 180))
      ->capture_default_str();
  bd->add_flag("--reuse-turntable", b->options.reuse_turntable, "take <out>/turntable/ when it is there");
  bd->add_flag("--evaluate", b->evaluate, "compare with the capture's truth/ (synthetic captures) and print the errors");
  bd->add_option("--threads", b->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  bd->add_option("--json", b->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  bd->callback([b] {
    b->options.turntable.refined_voxel_m = ParseLength(b->refined);
    const capture::CaptureFolder cap(b->capture);
    const model::KinematicModel m = model::BuildKinematicModel(cap, b->options, b->out);
    model::WriteKinematicModel(m, b->out);
    for (int j = 0; j < body::kNumJoints; ++j) {
      const model::JointEstimate& e = m.joints[j];
      std::printf("%-10s centre (%.3f, %.3f, %.3f) m  std %.1f mm%s  %d points moving  %d rounds  %.1f s%s%s\n", body::JointTable(j).name,
                  e.centre.x(), e.centre.y(), e.centre.z(), e.centre_std_mm, e.ill_conditioned ? " (ill-conditioned)" : "", e.moving_points,
                  e.alternations, e.ms / 1000.0, e.message.empty() ? "" : "  ", e.message.c_str());
    }
    Wrote(b->out);
    BenchReport rep;
    rep.stage = "model_build";
    rep.scene = b->capture;
    rep.SetConfig("alternations", b->options.exercise.alternations);
    rep.SetConfig("base_points", b->options.exercise.base_points);
    rep.SetConfig("moving_points", b->options.exercise.moving_points);
    rep.SetConfig("solver_iterations", b->options.exercise.solver_iterations);
    rep.SetConfig("refined_voxel_m", b->options.turntable.refined_voxel_m);
    rep.SetConfig("turntable_points", b->options.turntable.align.max_points);
    rep.SetMetric("height_m", m.height_m);
    if (b->evaluate) {
      const eval::ModelAccuracy a = eval::EvaluateKinematicModel(cap, m);
      PrintAccuracy(a);
      for (int j = 0; j < body::kNumJoints; ++j) rep.SetMetric(std::string("joint_err_mm_") + body::JointTable(j).name, a.joint_err_mm[j]);
      rep.SetMetric("joint_err_mm_mean", a.joint_err_mm_mean);
      rep.SetMetric("joint_err_mm_max", a.joint_err_mm_max);
      rep.SetMetric("hinge_err_deg_mean", a.hinge_err_deg_mean);
      rep.SetMetric("label_accuracy", a.label_accuracy);
    }
    for (const auto& [k, v] : m.timings_ms) rep.SetTiming(k, v);
    if (!b->json.empty()) {
      WriteJson(rep, b->json);
      Wrote(b->json);
    }
  });

  struct EvalArgs {
    std::string capture, model_dir;
  };
  auto ea = std::make_shared<EvalArgs>();
  auto* ev = model->add_subcommand("evaluate", "A model folder against a synthetic capture's truth: joint, hinge and label errors");
  ev->add_option("--capture", ea->capture, "capture folder (with truth/)")->required();
  ev->add_option("--model", ea->model_dir, "model folder (mmt model build)")->required();
  ev->callback([ea] {
    const capture::CaptureFolder cap(ea->capture);
    const model::KinematicModel m = model::ReadKinematicModel(ea->model_dir);
    capture::CheckModelSubject(m.body.name, std::filesystem::path(ea->model_dir) / "model.yaml", cap);
    PrintAccuracy(eval::EvaluateKinematicModel(cap, m));
  });

  struct JointArgs {
    model::ExerciseOptions options;
    std::string capture, model_dir, sequence, joint;
    bool truth_diagnostics = false;
  };
  auto ja = std::make_shared<JointArgs>();
  auto* jt = model->add_subcommand("joint", "One joint from its exercise against a turntable model: per-frame motions, centre, axis");
  jt->add_option("--capture", ja->capture, "capture folder")->required();
  jt->add_option("--model", ja->model_dir, "model folder with turntable/ (mmt model turntable)")->required();
  jt->add_option("--joint", ja->joint, "joint name (shoulder_l, elbow_l, ...)")->required();
  jt->add_option("--sequence", ja->sequence, "exercise sequence (default: exercise_<joint>)");
  jt->add_option("--alternations", ja->options.alternations, "segmentation / alignment rounds at most")
      ->check(Bounded(1, 100))
      ->capture_default_str();
  jt->add_option("--color-weight", ja->options.color_weight, "weight of colour constancy (0: silhouettes only)")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  jt->add_option("--exclusion", ja->options.joint_exclusion_m, "fit the part to points farther than this from the joint (m)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  jt->add_option("--csp-weight", ja->options.csp_weight, "weight of the frames' colored surface points on the part")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  jt->add_option("--csp-max-edge", ja->options.csp_max_edge_m, "CSPs from bounding edges at most this long (m)")
      ->check(Bounded(0, 10))
      ->capture_default_str();
  jt->add_option("--joint-ring", ja->options.joint_ring_m, "points within this of the joint's plane take its side (m)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  jt->add_option("--limb-capsule", ja->options.limb_capsule, "ball joints: unclear points near the joint by the limb's capsule (0: by the plane)")
      ->capture_default_str();
  jt->add_option("--capsule-margin", ja->options.capsule_margin, "... within this many limb radii")->check(Bounded(0, 10))->capture_default_str();
  jt->add_option("--reverse-weight", ja->options.reverse_weight, "weight of the silhouette coverage term")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  jt->add_option("--smooth", ja->options.smooth_px_per_deg, "pixels per degree of change from the previous frame")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  jt->add_option("--search", ja->options.search_deg, "the first round searches rotations up to this far (degrees) about the last frame's")
      ->check(Bounded(0, 180))
      ->capture_default_str();
  jt->add_option("--threads", ja->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  jt->add_flag("--truth-diagnostics", ja->truth_diagnostics,
               "with a synthetic capture's truth: each frame's motion errors, the moving set and the evidence by true part");
  jt->callback([ja] {
    const int j = body::JointFromName(ja->joint);
    if (j < 0) throw Error("--joint: unknown joint '" + ja->joint + "'");
    const std::string seq = ja->sequence.empty() ? "exercise_" + ja->joint : ja->sequence;
    const capture::CaptureFolder cap(ja->capture);
    const auto tt = std::filesystem::path(ja->model_dir) / "turntable";
    const hull::SurfaceCloud s = hull::ReadSurfacePly(tt / "refined_hull.ply");
    const model::ModelSurface ms = model::ToModelSurface(s, hull::ReadOccupancy(tt / "refined_hull.occ").voxel);
    const model::ExerciseResult r = model::EstimateJoint(cap, seq, j, ms, ja->options);
    const bool truth = std::filesystem::exists(cap.dir() / "truth" / "model.yaml");
    std::optional<eval::ExerciseAccuracy> acc;
    if (truth) acc = eval::EvaluateExercise(cap, seq, j, ms, r, ja->options);
    PrintExercise(r, acc ? &*acc : nullptr, ja->truth_diagnostics);
  });
}

}  // namespace mmt::cli
