// mmt track: markerless motion capture of a capture's sequence into a BVH.

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "mmt/body/model_io.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/track/track.h"

namespace mmt::cli {
namespace {

struct TrackArgs {
  std::string capture, sequence, model, out = "motion.bvh", truth, initial = "search";
  track::TrackOptions options;
  int first = 0, count = -1;
  bool list = false;
};

void RunTrack(const TrackArgs& a) {
  if (a.list) {
    for (const auto& [name, description] : track::ListTrackStrategies()) std::printf("%-22s %s\n", name.c_str(), description.c_str());
    std::printf("\nsettings each strategy fixes (overridden by the option named):\n");
    for (const auto& t : track::ListTrackSettings()) {
      std::printf("%-16s %-20s %-18s %s\n", t.name.c_str(), t.values.c_str(), t.option.empty() ? "(strategy only)" : t.option.c_str(),
                  t.description.c_str());
    }
    return;
  }
  if (a.capture.empty() || a.sequence.empty()) throw Error("track: --capture and --sequence are required");
  if (a.model.empty() == (a.truth != "model")) throw Error("track: give --model MODELDIR or --truth model (not both)");
  track::CheckTrackStrategy(a.options.strategy);
  const capture::CaptureFolder capture(a.capture);
  const track::TrackModel model = a.truth == "model" ? track::LoadTrueModel(a.capture) : track::LoadModelFolder(a.model);
  if (a.truth != "model") capture::CheckModelSubject(model.body.name, std::filesystem::path(a.model) / "model.yaml", capture);
  body::Pose start;
  if (a.initial == "truth") {
    const auto poses = capture::TruthDir(a.capture) / a.sequence / "poses.csv";
    if (!body::ReadPoseRow(poses, a.first, &start))
      ThrowInputError(poses.string(), 0, "frame", "--initial truth: no row for frame " + std::to_string(a.first));
    body::ClampToLimits(model.body, &start);
  }
  // Each frame is recorded as it completes: a rerun after a kill resumes from the complete frames.
  track::TrackOptions options = a.options;
  options.record_dir = std::filesystem::path(a.out).replace_extension().string() + ".frames";
  const track::TrackSummary s = track::TrackSequence(model, capture, a.sequence, options, a.first, a.count, a.initial == "truth" ? &start : nullptr);
  std::printf("%s\n", s.BriefReport().c_str());
  // A model that never fit is no motion capture: an error, not a BVH a metre off (the benches,
  // which sweep settings, record such points instead).
  if (!s.frames.empty() && s.lost_frames == static_cast<int>(s.frames.size())) {
    throw Error("track: every one of the " + std::to_string(s.frames.size()) + " frames of " + a.sequence +
                " was lost (the model never fit the silhouettes: are the masks, the rig and the model of this capture?); nothing written");
  }
  track::TrackAccuracy acc;
  if (track::EvaluateAgainstTruth(model, s, a.capture, a.sequence, &acc)) {
    std::printf("against truth: MPJPE %.1f mm (worst frame %.1f), joint angles %.2f deg\n", acc.mpjpe_mm, acc.mpjpe_mm_max, acc.angle_err_deg);
    std::printf("  per joint (mm):");
    for (int j = 0; j < body::kNumJoints; ++j) std::printf(" %s %.1f", body::JointTable(j).name, acc.joint_err_mm[j]);
    std::printf("\n  per frame (mm):");
    for (size_t f = 0; f < acc.frame_mpjpe_mm.size(); ++f) std::printf(" %.0f", acc.frame_mpjpe_mm[f]);
    std::printf("\n");
  }
  track::WriteTrackResult(model, s, 1.0 / capture.fps(), a.out);
  Wrote(a.out);
}

}  // namespace

void AddTrackCommand(CLI::App& app) {
  auto a = std::make_shared<TrackArgs>();
  auto* c = app.add_subcommand("track", "Markerless motion capture: the body model fitted to every frame of a sequence, BVH out");
  c->add_option("--capture", a->capture, "capture folder");
  c->add_option("--sequence", a->sequence, "sequence to track");
  c->add_option("--model", a->model, "model folder (mmt model build)");
  c->add_option("--truth", a->truth, "'model': the synthetic world's true model instead of --model")->check(CLI::IsMember({"model"}));
  c->add_option("--out", a->out,
                "BVH to write; <stem>.residuals.csv, <stem>.poses.csv, <stem>.json and the per-frame record <stem>.frames/ (a rerun resumes from it) "
                "beside it")
      ->capture_default_str();
  c->add_option("--strategy", a->options.strategy, track::TrackStrategyHelp())->capture_default_str();
  c->add_option("--initial", a->initial, "first frame: 'search' (headings and strides around the hull) or 'truth' (a synthetic capture's true pose)")
      ->check(CLI::IsMember({"search", "truth"}))
      ->capture_default_str();
  c->add_flag("--list", a->list, "list the strategies and the settings they fix");
  // The strategy's overridable settings, their values and lines from the registry.
  auto setting_help = [](const std::string& name) {
    for (const auto& t : track::ListTrackSettings())
      if (t.name == name) return "override the strategy's " + t.name + ": " + t.values + " (" + t.description + ")";
    return std::string("override the strategy's ") + name;
  };
  c->add_option("--schedule", a->options.schedule, setting_help("schedule"));
  c->add_option("--solver", a->options.solver, setting_help("solver"));
  c->add_option("--correspondence", a->options.correspondence, setting_help("correspondence"));
  c->add_option("--color", a->options.use_color, setting_help("color"))->check(Bounded(0, 1));
  c->add_option("--iterations", a->options.iterations, "solver iterations per stage, at most")->check(Bounded(1, 10000))->capture_default_str();
  c->add_option("--step-tolerance", a->options.step_tolerance,
                "a stage's Levenberg-Marquardt stops once its step is shorter (radians and metres; 0: all the iterations)")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  c->add_option("--model-points", a->options.model_points, "model surface points used")->check(Bounded(10, 1000000))->capture_default_str();
  c->add_option("--hull-points", a->options.hull_points, "frame hull voxels used")->check(Bounded(10, 1000000))->capture_default_str();
  c->add_option("--image-scale", a->options.image_scale, "images scaled by this before the cues")->check(Bounded(0.05, 4))->capture_default_str();
  c->add_option("--fail-silhouette", a->options.fail_silhouette_px, "a frame failed when its mean silhouette residual (pixels) exceeds this")
      ->check(Bounded(0, 10000))
      ->capture_default_str();
  c->add_option("--fail-unexplained", a->options.fail_unexplained, "... or the share of silhouette the model leaves unexplained exceeds this")
      ->check(Bounded(0, 1))
      ->capture_default_str();
  c->add_option("--twist-prior", a->options.twist_prior_weight, "weight of the pull of a shoulder's or hip's twist to its prediction")
      ->check(Bounded(0, 1000000))
      ->capture_default_str();
  c->add_option("--first", a->first, "first frame")->check(Bounded(0, 10000000))->capture_default_str();
  c->add_option("--count", a->count, "frames to track (-1: to the end)")->check(Bounded(-1, 10000000))->capture_default_str();
  c->add_option("--threads", a->options.threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  c->callback([a] { RunTrack(*a); });
}

}  // namespace mmt::cli
