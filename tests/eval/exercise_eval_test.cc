// eval::EvaluateExercise (`mmt model joint`'s truth diagnostics) against results made from the
// synthetic world's own truth: exact ones score zero errors, a known perturbation scores itself.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "../support/temp_dir.h"
#include "mmt/core/rotation.h"
#include "mmt/eval/exercise_eval.h"
#include "mmt/eval/model_eval.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"

namespace mmt {
namespace {

class ExerciseEval : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const synth::Scene scene = synth::ParseScene(
        "rig: {cameras: 4, width: 64, height: 48, focal_px: 60}\n"
        "subjects:\n  - {name: s, base: subject1, cell_m: 0.03, target_edge_m: 0.04}\n"
        "sequences:\n  - {name: turntable, type: turntable, frames: 2}\n  - {name: exercise, type: exercises, frames: 5}\n",
        "exercise_eval.yaml");
    synth::SynthOptions o;
    o.out = dir_->path();
    o.progress = false;
    o.sequences = {"turntable", "exercise_elbow_l"};
    synth::Synthesize(scene, o);
  }
  static void TearDownTestSuite() { delete dir_; }

  // A result as the estimator would give it if it were exact: the true motions, centre, axis and
  // subtree, evidence +-5 px except the 10 points nearest the joint (none).
  struct Exact {
    capture::CaptureFolder cap{dir_->path() / "s"};
    model::ModelSurface surface;
    model::ExerciseResult r;
    std::vector<int> part;
  };
  static Exact MakeExact(int joint, const std::string& sequence) {
    Exact e;
    e.surface.points = raster::ReadPly(e.cap.dir() / "truth" / "turntable" / "surface_000000.ply").vertices;
    const eval::ExerciseMotions m = eval::TrueExerciseMotions(e.cap, sequence, joint);
    std::array<Eigen::Vector3d, body::kNumJoints> c, a;
    eval::TrueJoints(e.cap, "turntable", &c, &a);
    e.r.frames = static_cast<int>(m.base.size());
    e.r.base_motions = m.base;
    e.r.moving_motions = m.moving;
    e.r.angle_deg = m.angle_deg;
    e.r.centre = c[joint];
    e.r.axis = a[joint];
    e.part = eval::TrueLabels(e.cap, "turntable", e.surface.points);
    for (size_t i = 0; i < e.part.size(); ++i) {
      bool in = false;
      for (int q = e.part[i]; q > 0; q = body::PartParent(q)) in = in || q == body::JointTable(joint).child_part;
      e.r.moving.push_back(in);
      e.r.evidence.push_back(in ? 5.0f : -5.0f);
    }
    std::vector<std::pair<double, size_t>> by_distance;
    for (size_t i = 0; i < e.part.size(); ++i) by_distance.push_back({(e.surface.points[i].cast<double>() - c[joint]).norm(), i});
    std::sort(by_distance.begin(), by_distance.end());
    for (int k = 0; k < 10; ++k) e.r.evidence[by_distance[k].second] = 0;
    return e;
  }
  static testing::TempDir* dir_;
};
testing::TempDir* ExerciseEval::dir_ = nullptr;

TEST_F(ExerciseEval, TheTruthItselfScoresNoError) {
  const Exact e = MakeExact(body::kElbowL, "exercise_elbow_l");
  ASSERT_EQ(e.r.frames, 5);
  double largest = 0;
  for (double d : e.r.angle_deg) largest = std::max(largest, std::abs(d));
  EXPECT_GT(largest, 5.0) << "the exercise should bend the elbow";
  const eval::ExerciseAccuracy a = eval::EvaluateExercise(e.cap, "exercise_elbow_l", body::kElbowL, e.surface, e.r, model::ExerciseOptions{});
  ASSERT_EQ(a.frames.size(), 5u);
  for (const auto& f : a.frames) {
    EXPECT_NEAR(f.relative_err_deg, 0, 1e-6);
    EXPECT_NEAR(f.base_err_deg, 0, 1e-6);
    EXPECT_NEAR(f.centre_moved_mm, 0, 1e-6);
  }
  EXPECT_NEAR(a.centre_err_mm, 0, 1e-9);
  EXPECT_NEAR(a.axis_err_deg, 0, 1e-3);  // acos near 1: 1e-16 in the dot product is 1e-6 degrees
  EXPECT_EQ(a.moving_wrong, 0);
  EXPECT_EQ(a.still_wrong, 0);
  int subtree = 0;
  for (uint8_t v : e.r.moving) subtree += v;
  EXPECT_GT(subtree, 20);
  EXPECT_EQ(a.moving_right, subtree);
  EXPECT_EQ(a.moving_by_true_part[body::kLowerArmL], subtree);
  // The ten points without evidence all lie within 15 cm of the joint on this coarse subject.
  EXPECT_EQ(a.unclear, 10);
  EXPECT_EQ(a.unclear_zero, 10);
  EXPECT_EQ(a.unclear_label_right, 10);
  // Far from the joint every point keeps its +-5 px; the forearm's, bar the unclear ones, +5.
  EXPECT_NEAR(a.evidence_mean[body::kLowerLegL], -5.0, 1e-6);
  EXPECT_EQ(a.evidence_moves[body::kLowerLegL], 0);
  EXPECT_GE(a.evidence_moves[body::kLowerArmL], subtree - 10);
  EXPECT_EQ(a.evidence_stays[body::kLowerArmL], 0);
}

TEST_F(ExerciseEval, AKnownPerturbationIsMeasuredAsItself) {
  Exact e = MakeExact(body::kElbowL, "exercise_elbow_l");
  // The moving part turned a further 3 degrees (about x through the origin) in every frame; the
  // rest exact; 7 points of the forearm left still, 4 of the torso moving; the centre 12 mm off.
  const Rigid3d turn(AngleAxisToRotation(Eigen::Vector3d(3 * M_PI / 180, 0, 0)), Eigen::Vector3d::Zero());
  for (auto& m : e.r.moving_motions) m = m * turn;
  int still = 0, moved = 0;
  for (size_t i = 0; i < e.part.size(); ++i) {
    if (e.r.moving[i] && still < 7)
      e.r.moving[i] = 0, ++still;
    else if (!e.r.moving[i] && e.part[i] == body::kTorso && moved < 4)
      e.r.moving[i] = 1, ++moved;
  }
  e.r.centre += Eigen::Vector3d(0, 0.012, 0);
  const eval::ExerciseAccuracy a = eval::EvaluateExercise(e.cap, "exercise_elbow_l", body::kElbowL, e.surface, e.r, model::ExerciseOptions{});
  for (const auto& f : a.frames) {
    EXPECT_NEAR(f.relative_err_deg, 3.0, 1e-6);
    EXPECT_NEAR(f.base_err_deg, 0, 1e-6);
    EXPECT_TRUE(std::isfinite(f.centre_moved_mm));
  }
  EXPECT_NEAR(a.centre_err_mm, 12.0, 1e-6);
  EXPECT_EQ(a.still_wrong, 7);
  EXPECT_EQ(a.moving_wrong, 4);
  EXPECT_EQ(a.moving_by_true_part[body::kTorso], 4);
}

TEST_F(ExerciseEval, LabelsOfAnotherSurfaceAreRefusedByName) {
  Exact e = MakeExact(body::kElbowL, "exercise_elbow_l");
  e.r.moving.pop_back();
  try {
    eval::EvaluateExercise(e.cap, "exercise_elbow_l", body::kElbowL, e.surface, e.r, model::ExerciseOptions{});
    FAIL() << "expected an error";
  } catch (const std::exception& x) {
    EXPECT_NE(std::string(x.what()).find("labels"), std::string::npos) << x.what();
  }
}

}  // namespace
}  // namespace mmt
