// Shape from silhouette across time on a turntable of known motion: loop closure on its own, and
// the whole of BuildTurntableModel on an analytic figure written as a capture folder.

#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>

#include "../support/analytic_scene.h"
#include "../support/temp_dir.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"
#include "mmt/eval/geometry_eval.h"
#include "mmt/hull/hull_io.h"
#include "mmt/model/turntable.h"

namespace mmt {
namespace {

double AngleDeg(const Rigid3d& a, const Rigid3d& b) { return RotationToAngleAxis(a.rotation * b.rotation.transpose()).norm() * 180.0 / M_PI; }

std::vector<Rigid3d> TruePoses(int frames, double step_deg, const Eigen::Vector2d& axis) {
  std::vector<Rigid3d> poses;
  for (int f = 0; f < frames; ++f) poses.push_back(testing::Turn(step_deg * f, axis));
  return poses;
}

// Closing the loop spreads the chain's drift: the closed poses are consistent round the loop and
// nearer the truth than the chain that accumulates the errors of every pair.
TEST(LoopClosure, SpreadsTheDriftOverTheLoop) {
  const int J = 30;
  const auto truth = TruePoses(J, 12.0, {0.1, -0.05});
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Rigid3d> pairs;
  for (int p = 0; p < J; ++p) {
    const Rigid3d t = truth[(p + 1) % J] * truth[p].Inverse();
    // A bias of 0.05 degrees per pair (an under-turning aligner) plus noise of 0.03 degrees.
    const Eigen::Vector3d w = Eigen::Vector3d(n(rng), n(rng), n(rng)) * (0.03 * M_PI / 180) + Eigen::Vector3d(0, 0, -0.05 * M_PI / 180);
    const Rigid3d noise(AngleAxisToRotation(w), Eigen::Vector3d(n(rng), n(rng), n(rng)) * 2e-4);
    pairs.push_back(noise * t);
  }
  const auto closed = model::CloseLoop(pairs);
  ASSERT_EQ(closed.size(), truth.size());
  EXPECT_LT(AngleDeg(closed[0], Rigid3d::Identity()), 1e-12);
  std::vector<Rigid3d> chain(J, Rigid3d::Identity());
  for (int f = 1; f < J; ++f) chain[f] = pairs[f - 1] * chain[f - 1];
  double chain_max = 0, closed_max = 0;
  for (int f = 0; f < J; ++f) {
    chain_max = std::max(chain_max, AngleDeg(chain[f], truth[f]));
    closed_max = std::max(closed_max, AngleDeg(closed[f], truth[f]));
  }
  // The chain drifts by ~30 x 0.05 = 1.5 degrees; the bias is the same in every pair, so closing
  // the loop removes it up to the noise's random walk.
  EXPECT_GT(chain_max, 1.2);
  EXPECT_LT(closed_max, 0.3);
  for (int p = 0; p < J; ++p) EXPECT_LT(AngleDeg(model::PairFromPoses(closed, p), truth[(p + 1) % J] * truth[p].Inverse()), 0.15);
  // Exact pairs come back exactly.
  std::vector<Rigid3d> exact;
  for (int p = 0; p < J; ++p) exact.push_back(truth[(p + 1) % J] * truth[p].Inverse());
  const auto same = model::CloseLoop(exact);
  for (int f = 0; f < J; ++f) {
    EXPECT_LT(AngleDeg(same[f], truth[f]), 1e-6);
    EXPECT_LT((same[f].translation - truth[f].translation).norm(), 1e-7);
  }
}

// The figure on a turntable: 12 frames of 30 degrees (the default starts cover +-15; one
// revolution in 12 frames adds +-30 for the first pair), 8 cameras at 320 x 240.
TEST(Turntable, RecoversTheMotionAndCarvesARefinedHull) {
  testing::TempDir dir;
  const auto cams = testing::RingCameras();
  const int J = 12;
  const auto truth = TruePoses(J, 30.0, {0.03, -0.02});
  testing::WriteAnalyticCapture(dir / "capture", cams, testing::Figure(), truth);
  const capture::CaptureFolder cap(dir / "capture");
  model::TurntableOptions o;
  o.progress = false;
  o.align.max_points = 400;
  o.refined_voxel_m = 0.005;
  const model::TurntableResult r = model::BuildTurntableModel(cap, o);
  ASSERT_EQ(r.frames, J);
  ASSERT_EQ(r.pair_motions.size(), static_cast<size_t>(J));
  double mean = 0;
  for (int p = 0; p < J; ++p) {
    const double e = AngleDeg(model::PairFromPoses(r.poses, p), truth[(p + 1) % J] * truth[p].Inverse());
    mean += e / J;
    EXPECT_LT(e, 0.6) << "pair " << p;
    EXPECT_FALSE(r.pair_summaries[p].ambiguous) << r.pair_summaries[p].FullReport();
  }
  std::printf("turntable of the figure: rotation error mean %.3f deg, loop drift %.3f deg\n", mean, r.loop_drift_deg);
  EXPECT_LT(mean, 0.3);
  EXPECT_LT(r.loop_drift_deg, 2.0);
  for (int f = 0; f < J; ++f) EXPECT_LT(AngleDeg(r.poses[f], truth[f]), 1.0) << "frame " << f;

  // The refined hull (96 views) is closer to the truth than frame 0's (8 views), and still holds
  // the figure but for a few millimetres of pose error.
  const testing::AnalyticBody body = testing::Figure();
  // Both hulls lie within 0.7 m of the axis and below 1.8 m: only that box is compared.
  auto for_each_in_box = [](const hull::OccupancyGrid& g, const auto& visit) {
    auto range = [&](int axis, double lo, double hi, int n) {
      return std::pair<int, int>{std::max(0, static_cast<int>((lo - g.origin[axis]) / g.voxel)),
                                 std::min(n, static_cast<int>((hi - g.origin[axis]) / g.voxel) + 1)};
    };
    const auto [i0, i1] = range(0, -0.7, 0.7, g.nx);
    const auto [j0, j1] = range(1, -0.7, 0.7, g.ny);
    const auto [k0, k1] = range(2, 0.0, 1.8, g.nz);
    for (int k = k0; k < k1; ++k)
      for (int j = j0; j < j1; ++j)
        for (int i = i0; i < i1; ++i) visit(i, j, k);
  };
  auto iou_with_truth = [&](const hull::OccupancyGrid& g) {
    size_t both = 0, either = 0, in_box = 0;
    for_each_in_box(g, [&](int i, int j, int k) {
      const bool t = body.Inside(g.Center(i, j, k));
      const bool h = g.Get(i, j, k);
      in_box += h;
      both += t && h;
      either += t || h;
    });
    EXPECT_EQ(in_box, g.Count());
    return static_cast<double>(both) / either;
  };
  const double iou0 = iou_with_truth(r.frame0_hull), iou_refined = iou_with_truth(r.refined);
  std::printf("IoU with the truth: frame 0 hull %.3f, refined hull %.3f\n", iou0, iou_refined);
  EXPECT_GT(iou_refined, iou0 + 0.05) << iou0 << " " << iou_refined;
  size_t truth_count = 0, kept = 0;
  for_each_in_box(r.refined, [&](int i, int j, int k) {
    if (!body.Inside(r.refined.Center(i, j, k), 0.004)) return;
    ++truth_count;
    kept += r.refined.Get(i, j, k);
  });
  EXPECT_GT(kept, 0.999 * truth_count);

  // Part of the revolution with loop closure on is refused before any work.
  model::TurntableOptions part = o;
  part.frames = 6;
  try {
    model::BuildTurntableModel(cap, part);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--no-loop-closure"), std::string::npos) << e.what();
  }

  model::WriteTurntableModel(r, o, dir / "model");
  const auto d = dir / "model" / "turntable";
  for (const char* f : {"motions.csv", "poses.csv", "summary.json", "hull_frame0.ply", "refined_hull.ply", "refined_hull.occ"}) {
    EXPECT_TRUE(std::filesystem::exists(d / f)) << f;
  }
  EXPECT_EQ(SplitLines(ReadTextFile(d / "motions.csv")).size(), static_cast<size_t>(J + 1));
  EXPECT_EQ(SplitLines(ReadTextFile(d / "poses.csv")).size(), static_cast<size_t>(J + 1));
  const auto j = nlohmann::json::parse(ReadTextFile(d / "summary.json"));
  EXPECT_EQ(j["frames"], J);
  EXPECT_EQ(j["strategy"], "csp");
  EXPECT_EQ(hull::ReadOccupancy(d / "refined_hull.occ").bits, r.refined.bits);
  // Nothing but the model folder is left behind.
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir / "model")) ++entries;
  EXPECT_EQ(entries, 1u);
}

}  // namespace
}  // namespace mmt
