// The tracker (track.h; docs/tracking.md): per frame, the body model's pose from the silhouette,
// hull and colour cues. The pieces, one file each:
//   objective.h  forward kinematics with the DOFs' axes, visibility, correspondences, the cost and
//                its normal equations, one residual function per cue
//   solvers.h    the hand-written Levenberg-Marquardt and Ceres (one cost function per residual)
//   schedule.h   the strategy's stages and the fit of one start through them
//   recovery.h   a fit's score and failure test, the first frame's starts and the retries
// This file predicts each frame, runs the starts and keeps the best.

#include <algorithm>

#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "objective.h"
#include "recovery.h"
#include "schedule.h"

namespace mmt::track {

struct Tracker::Impl {
  Objective objective;
  std::vector<body::Pose> history;
  // The first frame from no guess: twice the iterations (and the wider hull reach) for each
  // start, then as much again for the best four.
  static constexpr int kFirstFrameScale = 2;
  static constexpr int kFirstFrameKeep = 4;

  Impl(TrackModel m, TrackOptions opt) : objective(std::move(m), std::move(opt)) {}

  std::vector<std::pair<std::string, std::string>> Used() const {
    const TrackOptions& o = objective.options();
    const Settings& s = objective.settings();
    return {{"strategy", o.strategy},
            {"schedule", s.hierarchical ? (s.polish ? "hierarchical+polish" : "hierarchical") : "all"},
            {"solver", s.ceres ? "ceres" : "lm"},
            {"correspondence", s.plane ? "plane" : "point"},
            {"color", s.color ? "1" : "0"},
            {"model_points", std::to_string(objective.sample().size())},
            {"hull_points", std::to_string(o.hull_points)},
            {"hull_voxel_m", FormatDouble(o.hull_voxel_m)},
            {"image_scale", FormatDouble(o.image_scale)},
            {"iterations", std::to_string(o.iterations)},
            {"step_tolerance", FormatDouble(o.step_tolerance)},
            {"correspondence_updates", std::to_string(o.correspondence_updates)}};
  }

  // Constant velocity from the last two frames, damped.
  body::Pose Predict() const {
    body::Pose q = history.back();
    if (history.size() >= 2) q += objective.options().prediction_damping * (history.back() - history[history.size() - 2]);
    objective.Clamp(&q);
    return q;
  }

  FrameFit Track(const FrameCues& fc, int frame, const body::Pose* initial) {
    const TrackOptions& o = objective.options();
    objective.SetCues(&fc);
    Timer timer;
    int iterations = 0;
    FrameFit best;
    best.frame = frame;
    std::vector<body::Pose> starts;
    std::array<bool, kNumParts> frozen{};
    std::vector<uint32_t> predicted_visible;
    if (history.empty()) {
      if (initial)
        starts.push_back(*initial);
      else
        starts = InitialStarts(objective);
    } else {
      starts.push_back(Predict());
      Posed posed;
      PoseModel(objective.model().body, starts[0], &posed);
      predicted_visible = objective.Visibility(posed);
      const auto conf = objective.Confidence(predicted_visible);
      // A part no camera sees keeps its last estimate (not extrapolated) and is left out of
      // the fit.
      objective.SetPartConfidence(conf);
      for (int p = 1; p < kNumParts; ++p) {
        frozen[p] = conf[p] < 0.1;
        if (!frozen[p]) continue;
        const body::JointInfo& info = body::JointTable(body::PartJoint(p));
        for (int k = 0; k < info.dof; ++k) starts[0][info.pose_offset + k] = history.back()[info.pose_offset + k];
      }
    }
    // One start fitted and scored; `visible`: the Visibility at q when already known. Longer fits
    // (scale > 1) reach four times as far for hull correspondences.
    auto attempt = [&](body::Pose q, int scale, const std::vector<uint32_t>* visible) {
      objective.SetTrimScale(scale > 1 ? 4.0 : 1.0);
      objective.SetPrediction(q);
      iterations += FitSchedule(objective, &q, scale, frozen, visible);
      FrameFit f;
      f.pose = q;
      ScoreFit(objective, q, &f);
      return f;
    };
    const bool search = history.empty() && !initial;
    const int searched = search ? static_cast<int>(starts.size()) : 0;
    bool have = false;
    if (search) {
      // The first frame from no guess: every start fitted, the best four refined.
      std::vector<FrameFit> first;
      for (const body::Pose& q0 : starts) first.push_back(attempt(q0, kFirstFrameScale, nullptr));
      std::sort(first.begin(), first.end(), [](const FrameFit& a, const FrameFit& b) { return a.cost < b.cost; });
      first.resize(std::min<size_t>(first.size(), kFirstFrameKeep));
      starts.clear();
      for (const FrameFit& f : first) starts.push_back(f.pose);
    }
    for (size_t i = 0; i < starts.size(); ++i) {
      FrameFit f = attempt(starts[i], search ? kFirstFrameScale : 1, i == 0 && !predicted_visible.empty() ? &predicted_visible : nullptr);
      if (!have || Better(objective, f, best)) {
        f.frame = frame;
        best = f;
        have = true;
      }
    }
    best.starts = static_cast<int>(starts.size()) + searched;
    if (!Passes(o, best)) {
      best.failed = true;
      if (o.recover) {
        // Other starts, each with a longer fit.
        for (const body::Pose& q0 : RetryStarts(objective, history, best.pose)) {
          FrameFit f = attempt(q0, 3, nullptr);
          ++best.starts;
          if (Better(objective, f, best)) {
            f.frame = frame;
            f.failed = true;
            f.starts = best.starts;
            best = f;
          }
          if (Passes(o, best)) break;
        }
        best.recovered = Passes(o, best);
      }
      best.lost = !Passes(o, best);
    }
    best.iterations = iterations;
    best.ms_fit = timer.ElapsedMs();
    history.push_back(best.pose);
    return best;
  }
};

Tracker::Tracker(TrackModel model, TrackOptions options) : impl_(std::make_unique<Impl>(std::move(model), std::move(options))) {}
Tracker::~Tracker() = default;
FrameFit Tracker::Track(const FrameCues& cues, int frame, const body::Pose* initial) { return impl_->Track(cues, frame, initial); }
void Tracker::Continue(const std::vector<body::Pose>& fitted) { impl_->history = fitted; }
const TrackOptions& Tracker::options() const { return impl_->objective.options(); }
bool Tracker::uses_color() const { return impl_->objective.settings().color; }
std::vector<std::pair<std::string, std::string>> Tracker::Used() const { return impl_->Used(); }

}  // namespace mmt::track
