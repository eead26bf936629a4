// The synthetic world end to end: exact clean images, effects that change only what they should,
// scenes, and capture folders written atomically and idempotently.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <numeric>
#include <opencv2/imgcodecs.hpp>

#include "../support/paths.h"
#include "../support/raycast.h"
#include "../support/temp_dir.h"
#include "mmt/body/exercise.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/eval/image_metrics.h"
#include "mmt/motion/bvh.h"
#include "mmt/motion/model_clip.h"
#include "mmt/motion/retarget.h"
#include "mmt/synth/synthesize.h"

namespace mmt::synth {
namespace {

// A small scene: 3 cameras at 128x96, one coarse subject; `effects` is YAML for the effects map.
Scene SmallScene(const std::string& effects = "{}", const std::string& sequences = "") {
  const std::string seqs = sequences.empty() ? "  - {name: turntable, type: turntable, frames: 4}\n"
                                               "  - {name: exercise, type: exercises, frames: 5, joints: [elbow_r]}\n"
                                             : sequences;
  const std::string text =
      "name: small\nseed: 5\nfps: 30\n"
      "rig: {cameras: 3, width: 128, height: 96, focal_px: 120, radius_m: 3.5, height_m: 1.3}\n"
      "subjects:\n  - {name: s1, base: subject1, cell_m: 0.016, target_edge_m: 0.025}\n"
      "sequences:\n" +
      seqs + "effects: " + effects + "\n";
  return ParseScene(text, "small.yaml");
}

const SequenceSpec& Seq(const Scene& s, const std::string& name) {
  for (const auto& q : s.sequences) {
    if (q.name == name) return q;
  }
  throw std::logic_error("no sequence " + name);
}

struct Rendered {
  std::vector<ViewResult> views;
  capture::Rig written, truth;
};

Rendered Render(const Scene& scene, const std::string& seq, int frame) {
  SubjectWorld w(scene, scene.subjects[0], 2);
  const SequenceSpec& q = Seq(scene, seq);
  const auto motion = w.Motion(q);
  return {w.RenderFrame(q, *motion, frame), w.written_rig(), w.true_rig()};
}

double MeanAbsDiff(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += std::abs(static_cast<int>(a[i]) - static_cast<int>(b[i]));
  return s / a.size();
}

double Iou(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b) {
  int i = 0, u = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    i += a[k] && b[k];
    u += a[k] || b[k];
  }
  return u ? static_cast<double>(i) / u : 1.0;
}

// The area sensor takes the colour from its sub-pixels and leaves the silhouette, labels and depth
// to the pixel centres, as the point-sample camera does; at supersample 4 it is close to 8 (256
// samples a pixel) inside the body, where the point-sample camera is far from both. Measured (3
// views at 128x96, the subject 330 pixels): supersample 4 against 8 42.10-45.53 dB, the
// point-sample camera 22.35-22.41 dB.
TEST(SynthWorld, AreaSensorKeepsTheMasksAndConverges) {
  Scene point = SmallScene();
  point.sensor.model = Sensor::Model::kPoint4;
  Scene area = point, fine = point;
  area.sensor.model = fine.sensor.model = Sensor::Model::kArea;
  fine.sensor.supersample = 8;
  const Rendered p = Render(point, "turntable", 1), a = Render(area, "turntable", 1), f = Render(fine, "turntable", 1);
  ASSERT_EQ(p.views.size(), 3u);
  for (size_t k = 0; k < p.views.size(); ++k) {
    const ViewImages &pi = p.views[k].images, &ai = a.views[k].images, &fi = f.views[k].images;
    EXPECT_EQ(ai.mask, pi.mask) << k;
    EXPECT_EQ(ai.label, pi.label) << k;
    EXPECT_EQ(ai.depth, pi.depth) << k;
    ASSERT_GT(std::accumulate(ai.mask.begin(), ai.mask.end(), 0L), 255L * 200) << k;  // about 330 body pixels a view
    const double converged = eval::MaskedPsnr(ai.color, fi.color, ai.mask), old = eval::MaskedPsnr(pi.color, fi.color, ai.mask);
    EXPECT_GT(converged, 40.0) << k;
    EXPECT_LT(old, converged - 15) << k;
  }
}

// A scene that names no effect gives exact images: every mask pixel is 255 exactly when the ray
// through its centre meets the posed surface, the label is that face's part and the depth its z.
TEST(SynthWorld, CleanImagesAreTheExactProjection) {
  const Scene scene = SmallScene();
  SubjectWorld w(scene, scene.subjects[0], 2);
  const SequenceSpec& q = Seq(scene, "exercise_elbow_r");
  const auto motion = w.Motion(q);
  const int frame = 2;
  const auto views = w.RenderFrame(q, *motion, frame);
  std::vector<Eigen::Vector3f> v;
  PoseSurface(w.subject(), motion->At(w.FrameTime(frame)), &v);
  const auto& faces = w.subject().rest.faces;
  for (int k = 0; k < w.true_rig().size(); ++k) {
    const capture::Camera& cam = w.true_rig()[k];
    // Candidate faces per pixel from their projected bounding boxes.
    std::vector<std::vector<int>> cand(static_cast<size_t>(cam.width) * cam.height);
    for (size_t f = 0; f < faces.size(); ++f) {
      Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
      for (int c = 0; c < 3; ++c) {
        Eigen::Vector2d px;
        ASSERT_TRUE(cam.Project(v[faces[f][c]].cast<double>(), &px));
        lo = lo.cwiseMin(px);
        hi = hi.cwiseMax(px);
      }
      for (int y = std::max(0, int(std::ceil(lo.y()))); y <= std::min(cam.height - 1, int(std::floor(hi.y()))); ++y) {
        for (int x = std::max(0, int(std::ceil(lo.x()))); x <= std::min(cam.width - 1, int(std::floor(hi.x()))); ++x) {
          cand[static_cast<size_t>(y) * cam.width + x].push_back(static_cast<int>(f));
        }
      }
    }
    const ViewImages& im = views[k].images;
    int covered = 0, mismatch = 0;
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const size_t p = static_cast<size_t>(y) * cam.width + x;
        const testing::RayHit hit = testing::CastPixel(cam, v, faces, x, y, cand[p]);
        if ((hit.face >= 0) != (im.mask[p] == 255)) {
          ++mismatch;
          continue;
        }
        if (hit.face < 0) {
          EXPECT_EQ(im.label[p], 0);
          EXPECT_EQ(im.depth[p], 0.0f);
          continue;
        }
        ++covered;
        EXPECT_EQ(im.label[p], w.subject().face_part[hit.face] + 1);
        const capture::Ray ray = cam.RayThrough(Eigen::Vector2d(x, y));
        const double z = (cam.cam_from_world * (ray.origin + hit.t * ray.direction)).z();
        EXPECT_NEAR(im.depth[p], z, 1e-4 * z);  // vertex snapping to 1/1024 px
      }
    }
    EXPECT_EQ(mismatch, 0) << cam.name;
    EXPECT_GT(covered, 300) << cam.name;
    EXPECT_TRUE(views[k].true_mask.empty()) << "no mask effect: the written mask is the exact one";
  }
}

// Unnamed effects cost nothing and change nothing: the pipeline equals the bare renderer.
TEST(SynthWorld, WithoutEffectsThePipelineIsTheBareRenderer) {
  const Scene scene = SmallScene();
  SubjectWorld w(scene, scene.subjects[0], 2);
  const SequenceSpec& q = Seq(scene, "turntable");
  const auto motion = w.Motion(q);
  const auto full = w.RenderFrame(q, *motion, 1);
  const auto bare = w.RenderFrameBare(q, *motion, 1);
  for (size_t k = 0; k < full.size(); ++k) {
    EXPECT_EQ(full[k].images.color, bare[k].color);
    EXPECT_EQ(full[k].images.mask, bare[k].mask);
    EXPECT_EQ(full[k].images.depth, bare[k].depth);
    EXPECT_EQ(full[k].images.label, bare[k].label);
  }
}

class EffectTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { clean_ = new Rendered(Render(SmallScene(), "exercise_elbow_r", 2)); }
  static void TearDownTestSuite() { delete clean_; }
  static const ViewImages& Clean(int k) { return clean_->views[k].images; }
  static Rendered* clean_;
};
Rendered* EffectTest::clean_ = nullptr;

TEST_F(EffectTest, NoiseChangesOnlyColour) {
  const Rendered r = Render(SmallScene("{noise: {sigma: 4.0}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.mask, Clean(k).mask);
    EXPECT_EQ(r.views[k].images.depth, Clean(k).depth);
    EXPECT_EQ(r.views[k].images.label, Clean(k).label);
    // E|N(0, s)| = s sqrt(2 / pi), less where clamping at 0 or 255 cuts it.
    EXPECT_NEAR(MeanAbsDiff(r.views[k].images.color, Clean(k).color), 4.0 * std::sqrt(2 / M_PI), 0.5);
  }
}

TEST_F(EffectTest, SilhouetteErrorsChangeOnlyTheWrittenMask) {
  const Rendered r =
      Render(SmallScene("{silhouette: {erode_px: 1, holes: 2, hole_radius_px: 2, blobs: 2, blob_radius_px: 3}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.color, Clean(k).color);
    EXPECT_EQ(r.views[k].exact_mask(), Clean(k).mask);
    EXPECT_NE(r.views[k].images.mask, Clean(k).mask);
    const double iou = Iou(r.views[k].images.mask, Clean(k).mask);
    EXPECT_GT(iou, 0.5);
    EXPECT_LT(iou, 0.99);
  }
}

TEST_F(EffectTest, ColourImbalanceChangesOnlyColourPerCamera) {
  const Rendered r = Render(SmallScene("{color_imbalance: {gain_sigma: 0.1, bias_sigma: 5}}"), "exercise_elbow_r", 2);
  std::vector<double> diffs;
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.mask, Clean(k).mask);
    diffs.push_back(MeanAbsDiff(r.views[k].images.color, Clean(k).color));
    EXPECT_GT(diffs.back(), 0.5);
  }
  EXPECT_NE(diffs[0], diffs[1]) << "each camera has its own gains";
}

TEST_F(EffectTest, CalibrationErrorChangesOnlyTheWrittenRig) {
  const Rendered r = Render(SmallScene("{calibration_error: {rotation_deg: 0.3, translation_mm: 8, focal_percent: 1}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.color, Clean(k).color);
    EXPECT_EQ(r.views[k].images.mask, Clean(k).mask);
    const capture::Camera &t = r.truth[k], &wr = r.written[k];
    EXPECT_LT((t.cam_from_world.Matrix() - clean_->truth[k].cam_from_world.Matrix()).norm(), 1e-15);
    const double angle = RotationAngleBetween(t.cam_from_world.rotation, wr.cam_from_world.rotation) * 180 / M_PI;
    const double moved = (t.CenterInWorld() - wr.CenterInWorld()).norm() * 1000;
    EXPECT_GT(angle + moved, 0.0);
    EXPECT_LT(angle, 5 * 0.3);
    EXPECT_LT(moved, 5 * 8 * std::sqrt(3.0));
    EXPECT_LT(std::abs(wr.fx / t.fx - 1), 0.05);
  }
}

TEST_F(EffectTest, LensDistortionIsRenderedAndWritten) {
  const Rendered r = Render(SmallScene("{lens_distortion: {k1: -0.2, k2: 0.05}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_DOUBLE_EQ(r.written[k].distortion[0], -0.2);
    EXPECT_DOUBLE_EQ(r.written[k].distortion[1], 0.05);
    EXPECT_NE(r.views[k].images.mask, Clean(k).mask);
    // Barrel distortion pulls the silhouette towards the centre: fewer pixels.
    const auto count = [](const std::vector<uint8_t>& m) { return std::count(m.begin(), m.end(), 255); };
    EXPECT_LT(count(r.views[k].images.mask), count(Clean(k).mask));
  }
}

TEST_F(EffectTest, LightingShadesColourOnly) {
  const Rendered r = Render(SmallScene("{lighting: {lights: 4, ambient: 0.3, shadow_map_px: 256}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.mask, Clean(k).mask);
    EXPECT_EQ(r.views[k].images.label, Clean(k).label);
    EXPECT_GT(MeanAbsDiff(r.views[k].images.color, Clean(k).color), 1.0);
  }
}

TEST_F(EffectTest, BackgroundSubtractionRecoversTheSilhouette) {
  const Rendered r = Render(SmallScene("{background: {threshold: 25, min_area_px: 20}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].exact_mask(), Clean(k).mask);
    const double iou = Iou(r.views[k].images.mask, Clean(k).mask);
    // Measured 0.847-0.864: the subject is about 330 pixels here, a good part of them at its edge,
    // where the sensor's blur mixes in enough background to fall under the threshold.
    EXPECT_GT(iou, 0.8) << "camera " << k;
    EXPECT_LT(iou, 1.0) << "a subtracted silhouette is not the exact one";
    EXPECT_GT(MeanAbsDiff(r.views[k].images.color, Clean(k).color), 5.0) << "a busy studio behind the subject";
  }
}

TEST_F(EffectTest, MotionBlurSmearsTheMovingLimbOnly) {
  const Rendered r = Render(SmallScene("{motion_blur: {samples: 5, shutter: 1.0}}"), "exercise_elbow_r", 2);
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_EQ(r.views[k].images.mask, Clean(k).mask);
    const auto& c = Clean(k);
    int torso = 0, torso_same = 0, changed = 0;
    for (size_t p = 0; p < c.label.size(); ++p) {
      bool same = true;
      for (int ch = 0; ch < 3; ++ch) same &= std::abs(c.color[p * 3 + ch] - r.views[k].images.color[p * 3 + ch]) <= 1;
      changed += !same;
      if (c.label[p] == body::kTorso + 1) {
        ++torso;
        torso_same += same;
      }
    }
    EXPECT_GT(changed, 5);
    EXPECT_GT(torso_same, 0.97 * torso) << "the still torso stays sharp";
  }
}

TEST(SynthEffects, SyncJitterShiftsEachCamerasTime) {
  // On the turntable everything moves (12 degrees a frame): any time offset shows.
  const Rendered clean = Render(SmallScene(), "turntable", 1);
  const Rendered r = Render(SmallScene("{sync_jitter: {sigma_ms: 8}}"), "turntable", 1);
  const double t = 1.0 / 30;
  for (size_t k = 0; k < r.views.size(); ++k) {
    EXPECT_NE(r.views[k].time_s, t);
    EXPECT_LT(std::abs(r.views[k].time_s - t), 5 * 8e-3);
    EXPECT_EQ(clean.views[k].time_s, t);
    EXPECT_NE(r.views[k].images.mask, clean.views[k].images.mask);
  }
  EXPECT_NE(r.views[0].time_s, r.views[1].time_s);
}

TEST(SynthScene, TheShippedScenesParse) {
  int scenes = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(::mmt::testing::SourceDir()) / "datasets_synthetic/scenes")) {
    if (e.path().extension() != ".yaml") continue;
    const Scene s = LoadScene(e.path());
    EXPECT_FALSE(s.sequences.empty()) << e.path();
    ++scenes;
  }
  EXPECT_GE(scenes, 12);
  const Scene point4 = LoadScene(std::filesystem::path(::mmt::testing::SourceDir()) / "datasets_synthetic/scenes/paper_point4.yaml");
  EXPECT_EQ(point4.sensor.model, Sensor::Model::kPoint4);
  const Scene paper = LoadScene(std::filesystem::path(::mmt::testing::SourceDir()) / "datasets_synthetic/scenes/paper.yaml");
  EXPECT_EQ(paper.sensor.model, Sensor::Model::kArea);  // every scene's default
  EXPECT_EQ(paper.sensor.supersample, 4);
  EXPECT_DOUBLE_EQ(paper.sensor.psf_sigma_px, 0.5);
  EXPECT_EQ(paper.rig.num_cameras, 8);
  EXPECT_EQ(paper.rig.width, 640);
  EXPECT_EQ(paper.rig.height, 480);
  EXPECT_EQ(paper.subjects.size(), 3u);
  EXPECT_FALSE(paper.effects.any());
  int exercises = 0;
  for (const auto& q : paper.sequences) exercises += q.type == "exercise";
  EXPECT_EQ(exercises, 8);
  EXPECT_EQ(Seq(paper, "turntable").frames, 30);
}

// A scene's cameras from a rig file: its poses as they are, the images scaled (the pixel grid's
// centres kept), no lens unless the scene names one, the capture area where their axes meet.
TEST(SynthScene, ARigFileGivesTheCamerasScaled) {
  testing::TempDir dir;
  capture::RigGeneratorOptions g;
  g.num_cameras = 4;
  g.look_at = Eigen::Vector3d(0.5, -0.2, 0.9);
  capture::Rig rig = capture::GenerateRig(g);
  rig.cameras[2].distortion[0] = -0.1;
  capture::WriteRig(rig, dir / "rigs" / "lab.yaml");
  WriteFileAtomic(dir / "scene.yaml",
                  "rig: {file: rigs/lab.yaml, scale: 0.5}\nsubjects: [subject1]\nsequences:\n  - {name: t, type: turntable, frames: 2}\n");
  const Scene s = LoadScene(dir / "scene.yaml");
  ASSERT_EQ(s.rig.num_cameras, 4);
  EXPECT_EQ(s.rig.width, 320);
  EXPECT_EQ(s.rig.height, 240);
  EXPECT_LT((s.rig.look_at - g.look_at).norm(), 1e-6);
  const capture::Rig r = TrueRig(s);
  ASSERT_EQ(r.size(), 4);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(r[k].name, rig[k].name);
    EXPECT_LT((r[k].CenterInWorld() - rig[k].CenterInWorld()).norm(), 1e-12);
    EXPECT_FALSE(r[k].HasDistortion());
    // A world point lands on the scaled pixel of the lens-free camera: (u + 0.5) / 2 - 0.5.
    capture::Camera pinhole = rig[k];
    pinhole.distortion = {};
    Eigen::Vector2d full, half;
    ASSERT_TRUE(pinhole.Project(g.look_at + Eigen::Vector3d(0.1, 0.2, 0.3), &full));
    ASSERT_TRUE(r[k].Project(g.look_at + Eigen::Vector3d(0.1, 0.2, 0.3), &half));
    EXPECT_LT((half - ((full.array() + 0.5) * 0.5 - 0.5).matrix()).norm(), 1e-9);
  }
  // The generator's keys beside a file: refused, naming the field.
  WriteFileAtomic(dir / "both.yaml", "rig: {file: rigs/lab.yaml, cameras: 8}\nsubjects: [subject1]\n");
  try {
    LoadScene(dir / "both.yaml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rig.cameras"), std::string::npos) << e.what();
  }
}

std::string SceneError(const std::string& text) {
  try {
    ParseScene(text, "bad.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SynthScene, BadScenesNameFileLineAndField) {
  const std::string ok = "subjects: [subject1]\nsequences:\n  - {type: turntable, frames: 4}\n";
  EXPECT_EQ(SceneError(ok), "(no error)");
  EXPECT_EQ(SceneError(ok + "effects: {nosie: {sigma: 2}}\n"),
            "bad.yaml:4: effects.nosie: unknown key (known: background, calibration_error, color_imbalance, lens_distortion, "
            "lighting, motion_blur, noise, silhouette, sync_jitter)");
  EXPECT_EQ(SceneError(ok + "effects: {noise: {sigma: loud}}\n"), "bad.yaml:4: effects.noise.sigma: must be a number, found 'loud'");
  EXPECT_EQ(SceneError(ok + "effects: {noise: {sigma: -1}}\n"), "bad.yaml:4: effects.noise.sigma: must be in [0, 100], found -1");
  EXPECT_EQ(SceneError("subjects: [subject9]\nsequences:\n  - {type: turntable}\n"),
            "bad.yaml:1: subjects[0]: unknown built-in subject 'subject9' (known: subject1, subject2, subject3)");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences:\n  - {type: dance}\n"),
            "bad.yaml:3: sequences[0].type: unknown sequence type 'dance' (turntable, exercises, throw, kungfu, walk, file, board)");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences:\n  - {type: board}\n"),
            "bad.yaml:3: sequences[0].board: missing: the board, e.g. checkerboard:9x6:100mm (as mmt calibrate --board takes it)");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences:\n  - {type: walk, board: \"checkerboard:9x6:100mm\"}\n"),
            "bad.yaml:3: sequences[0].board: only a sequence of type board has a board");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences:\n  - {type: walk, floor_board: \"checkerboard:9x6:100mm\"}\n"),
            "bad.yaml:3: sequences[0].floor_board: only a sequence of type board has a floor_board");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences: [{type: turntable, frames: 1}]\n"),
            "bad.yaml:2: sequences[0].frames: must be in [2, 100000]");
  EXPECT_EQ(SceneError("sequences: [{type: turntable}]\n"), "bad.yaml: subjects: missing: list the subjects (e.g. [subject1, subject2, subject3])");
  EXPECT_EQ(SceneError("subjects: [subject1\n").rfind("bad.yaml:2: malformed YAML", 0), 0u) << SceneError("subjects: [subject1\n");
  EXPECT_EQ(SceneError(""), "bad.yaml:1: empty scene file");
  EXPECT_EQ(SceneError(ok + "rig: {cameras: 0}\n"), "bad.yaml:4: rig.cameras: must be in [1, 256]");
  EXPECT_EQ(SceneError("subjects: [subject1]\nsequences:\n  - {type: exercises, joints: [wrist_l]}\n"),
            "bad.yaml:3: sequences[0].joints: unknown joint 'wrist_l'");
}

TEST(SynthMotions, StayOnTheFloorContinuousAndFinite) {
  const body::BodyModel m =
      BuiltinSubject("subject2").dims.height_m > 0 ? body::MakeBodyModel(BuiltinSubject("subject2").dims) : body::DefaultBodyModel();
  for (const std::string& name : ProceduralMotionNames()) {
    const auto curve = MakeProceduralMotion(m, name, 3.0);
    body::Pose prev = curve->At(0);
    double max_step = 0;
    for (int f = 0; f <= 90; ++f) {
      const body::Pose p = curve->At(f / 30.0);
      ASSERT_TRUE(p.allFinite()) << name;
      EXPECT_NEAR(LowestSoleZ(m, p), 0.0, 1e-9) << name << " frame " << f;
      const auto a = body::JointPositions(m, prev), b = body::JointPositions(m, p);
      for (int j = 0; j < body::kNumJoints; ++j) max_step = std::max(max_step, (a[j] - b[j]).norm());
      prev = p;
    }
    EXPECT_LT(max_step, 0.15) << name << ": metres per frame at 30 fps";
    EXPECT_GT(max_step, 0.005) << name << ": it moves";
  }
  // Walking forwards (-Y) at about 1.2 m/s.
  const auto walk = MakeProceduralMotion(m, "walk", 2.0);
  EXPECT_NEAR((walk->At(0)[1] - walk->At(2.0)[1]) / 2.0, 1.2, 0.01);
}

TEST(SynthMotions, FileSequencesAreRetargetedOntoTheSubject) {
  // A motion of another skeleton (the taller subject3's), as a BVH file, played by subject1.
  testing::TempDir dir;
  const body::BodyModel source = body::MakeBodyModel(BuiltinSubject("subject3").dims, "subject3");
  std::vector<body::Pose> poses;
  for (int j : {body::kShoulderR, body::kKneeL}) {
    for (const auto& p : body::ExerciseMotion(source, j, 15)) poses.push_back(p);
  }
  motion::WriteBvh(motion::ModelMotionToClip(source, poses, 1.0 / 30), dir / "other.bvh");
  const Scene scene = ParseScene(
      "subjects: [subject1]\nsequences:\n  - {name: played, type: file, file: " + (dir / "other.bvh").string() + ", start_s: 0.1, frames: 20}\n",
      dir / "scene.yaml");
  const body::BodyModel target = body::MakeBodyModel(BuiltinSubject("subject1").dims, "subject1");
  const auto curve = MakeFileMotion(target, scene.sequences[0].file, scene.sequences[0].start_s, 19 / 30.0);
  const std::vector<body::Pose> direct = motion::RetargetToModel(motion::ReadBvh(dir / "other.bvh"), target);
  double lowest = 1e9;
  for (int f = 0; f < 20; ++f) {
    const body::Pose p = curve->At(f / 30.0);
    // Frame f of the sequence is frame f + 3 of the file (start 0.1 s at 30 fps).
    EXPECT_LT((p.tail<16>() - direct[f + 3].tail<16>()).norm(), 1e-9) << "joint angles, frame " << f;
    EXPECT_LT(RotationAngleBetween(AngleAxisToRotation<double>(p.segment<3>(3)), AngleAxisToRotation<double>(direct[f + 3].segment<3>(3))), 1e-9);
    lowest = std::min(lowest, LowestSoleZ(target, p));
  }
  EXPECT_NEAR(lowest, 0.0, 1e-3) << "the clip stands on the floor";
}

TEST(SynthMotions, TurntableTurnsOnceAboutItsAxis) {
  const body::BodyModel m = body::DefaultBodyModel();
  TurntableOptions o;
  const auto tt = MakeTurntable(m, o, 1.0);
  const body::Pose a = tt->At(0), b = tt->At(0.25);
  // The turn between two times is the platform angle difference, about the vertical axis.
  const Eigen::Matrix3d ra = AngleAxisToRotation<double>(a.segment<3>(3)), rb = AngleAxisToRotation<double>(b.segment<3>(3));
  const Eigen::Vector3d w = RotationToAngleAxis(rb * ra.transpose());
  EXPECT_NEAR(w.normalized().z(), 1.0, 1e-9);
  EXPECT_NEAR(w.norm(), TurntableAngle(o, 0.25, 1.0) - TurntableAngle(o, 0, 1.0), 1e-9);
  EXPECT_NEAR(TurntableAngle(o, 1.0, 1.0), 2 * M_PI, 1e-12);
  EXPECT_NEAR(LowestSoleZ(m, a), o.platform_height_m, 1e-9) << "standing on the platform";
}

// Into `out`, two threads, no progress bar.
SynthOptions QuietOptions(const std::filesystem::path& out) {
  SynthOptions o;
  o.out = out;
  o.threads = 2;
  o.progress = false;
  return o;
}

// Capture folders: written atomically, rerun idempotently, regenerated when the scene changes.
TEST(Synthesize, WritesACompleteCaptureFolderIdempotently) {
  testing::TempDir dir;
  const Scene scene = SmallScene("{silhouette: {holes: 1}}");
  SynthOptions o = QuietOptions(dir.path());
  const SynthStats first = Synthesize(scene, o);
  EXPECT_EQ(first.views, 3 * (4 + 5));
  const std::filesystem::path cap = dir / "s1";
  for (const char* f :
       {"rig.yaml", "capture.json", "synth.json", "truth/rig.yaml", "truth/model.yaml", "truth/subject.ply", "truth/scene.yaml",
        "truth/turntable/poses.csv", "truth/turntable/platform.csv", "truth/turntable/joints.csv", "truth/turntable/world_from_part.csv",
        "truth/turntable/motion.bvh", "truth/turntable/surface_000000.ply", "truth/exercise_elbow_r/cam02/mask/000004.png"}) {
    EXPECT_TRUE(std::filesystem::exists(cap / f)) << f;
  }
  const cv::Mat color = cv::imread(capture::ColorPath(cap, "turntable", "cam01", 3).string());
  EXPECT_EQ(color.cols, 128);
  EXPECT_EQ(color.rows, 96);
  const cv::Mat depth = cv::imread((cap / "truth/turntable/cam01/depth/000003.png").string(), cv::IMREAD_UNCHANGED);
  EXPECT_EQ(depth.type(), CV_16UC1);
  double lo, hi;
  cv::minMaxLoc(depth, &lo, &hi);
  EXPECT_GT(hi, 2000) << "millimetres";
  EXPECT_LT(hi, 5000);
  // What algorithms read does not reveal the turntable's speed.
  const std::string info = ReadTextFile(cap / "capture.json");
  EXPECT_EQ(info.find("revolution"), std::string::npos);
  EXPECT_EQ(info.find("speed"), std::string::npos);
  // No temporary files left.
  for (const auto& e : std::filesystem::recursive_directory_iterator(cap)) {
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
  }
  // Rerun: nothing to render, nothing changes.
  const std::string mask_before = ReadTextFile(capture::MaskPath(cap, "exercise_elbow_r", "cam00", 2));
  const SynthStats second = Synthesize(scene, o);
  EXPECT_EQ(second.views, 0);
  EXPECT_EQ(second.views_skipped, first.views);
  // A view lost (a run killed before writing it) is redone, and comes out the same.
  std::filesystem::remove(capture::MaskPath(cap, "exercise_elbow_r", "cam00", 2));
  const SynthStats third = Synthesize(scene, o);
  EXPECT_EQ(third.views, 3);
  EXPECT_EQ(ReadTextFile(capture::MaskPath(cap, "exercise_elbow_r", "cam00", 2)), mask_before);
  // Another scene regenerates the folder.
  const SynthStats other = Synthesize(SmallScene("{}"), o);
  EXPECT_EQ(other.views, first.views);
  EXPECT_FALSE(std::filesystem::exists(cap / "truth/exercise_elbow_r/cam02/mask/000004.png"));
}

// Runs that share a capture folder but ask for different sequences keep each other's in
// capture.json: it lists what this run made and every other sequence of the scene whole on disk.
TEST(Synthesize, CaptureInfoKeepsTheSequencesOfEarlierRuns) {
  testing::TempDir dir;
  const Scene scene = SmallScene("{}");
  SynthOptions o = QuietOptions(dir.path());
  auto listed = [&]() {
    const auto j = nlohmann::json::parse(ReadTextFile(dir / "s1" / "capture.json"));
    std::vector<std::string> names;
    for (const auto& s : j["sequences"]) names.push_back(s["name"]);
    return names;
  };
  o.sequences = {"exercise_elbow_r"};
  EXPECT_EQ(Synthesize(scene, o).views, 3 * 5);
  EXPECT_EQ(listed(), std::vector<std::string>({"exercise_elbow_r"})) << "the turntable is not on disk yet";
  o.sequences = {"turntable"};
  EXPECT_EQ(Synthesize(scene, o).views, 3 * 4);
  EXPECT_EQ(listed(), std::vector<std::string>({"turntable", "exercise_elbow_r"})) << "in the scene's order";
  // A sequence with a view missing is not whole: a run asking for another one leaves it out.
  std::filesystem::remove(capture::ColorPath(dir / "s1", "exercise_elbow_r", "cam01", 3));
  EXPECT_EQ(Synthesize(scene, o).views, 0);
  EXPECT_EQ(listed(), std::vector<std::string>({"turntable"}));
  o.sequences.clear();
  EXPECT_EQ(Synthesize(scene, o).views, 3);
  EXPECT_EQ(listed(), std::vector<std::string>({"turntable", "exercise_elbow_r"}));
}

}  // namespace
}  // namespace mmt::synth
