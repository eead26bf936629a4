// The tracker against exact synthetic frames: a subject of the synthetic world rendered in known
// poses by the project's rasteriser, tracked with its true model (the same surface, labels and
// colours the synthetic world writes as truth/subject.ply). Tolerances are stated per test.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>

#include "../support/coarse_subject.h"
#include "../support/temp_dir.h"
#include "mmt/body/body_model.h"
#include "mmt/capture/camera.h"
#include "mmt/core/error.h"
#include "mmt/motion/bvh.h"
#include "mmt/raster/rasterizer.h"
#include "mmt/synth/motions.h"
#include "mmt/synth/subject.h"
#include "mmt/track/track.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using body::Pose;

constexpr double kDeg = M_PI / 180.0;

const synth::Subject& TestSubject() { return testing::CoarseSubject(0.02); }

track::TrackModel TrueModel() {
  const synth::Subject& s = TestSubject();
  track::TrackModel m;
  m.body = s.model;
  m.points = s.rest.vertices;
  m.normals = s.rest_normals;
  m.parts = s.vertex_part;
  for (size_t v = 0; v < s.rest.vertices.size(); ++v) m.colors.push_back(s.Albedo(s.rest.vertices[v], s.vertex_part[v]) * 255.0f);
  m.source = "test subject";
  return m;
}

// `n` cameras evenly around the subject, looking at the middle of the body.
std::vector<capture::Camera> Ring(int n, int width, int height, double focal, double look_z = 0.95, double cam_z = 1.3) {
  std::vector<capture::Camera> cams;
  for (int k = 0; k < n; ++k) {
    capture::Camera c;
    c.name = "cam" + std::to_string(k);
    c.width = width;
    c.height = height;
    c.fx = c.fy = focal;
    c.cx = (width - 1) / 2.0;
    c.cy = (height - 1) / 2.0;
    const double a = 2 * M_PI * k / n;
    c.cam_from_world = capture::LookAt(Eigen::Vector3d(3.5 * std::cos(a), 3.5 * std::sin(a), cam_z), Eigen::Vector3d(0, 0, look_z));
    cams.push_back(c);
  }
  return cams;
}

// Masks and colours of the subject in a pose (pixel centres decide coverage; colour is the
// albedo interpolated over the face).
capture::FrameImages Render(const std::vector<capture::Camera>& cams, const Pose& pose) {
  const synth::Subject& s = TestSubject();
  static std::vector<Eigen::Vector3f> albedo;
  if (albedo.empty()) {
    for (size_t v = 0; v < s.rest.vertices.size(); ++v) albedo.push_back(s.Albedo(s.rest.vertices[v], s.vertex_part[v]) * 255.0f);
  }
  std::vector<Eigen::Vector3f> verts;
  synth::PoseSurface(s, pose, &verts);
  capture::FrameImages im;
  raster::Rasterizer r;
  for (const auto& cam : cams) {
    r.Reset(cam.width, cam.height);
    r.Draw(cam, verts, s.rest.faces);
    Image8 mask(cam.width, cam.height, 1), color(cam.width, cam.height, 3, 40);
    for (int y = 0; y < cam.height; ++y) {
      for (int x = 0; x < cam.width; ++x) {
        const int f = r.Face(y * cam.width + x, 0);
        if (f < 0) continue;
        mask.at(x, y) = 255;
        const Eigen::Vector3f b = r.Barycentric(f, x, y);
        const Eigen::Vector3i& t = s.rest.faces[f];
        const Eigen::Vector3f c = b[0] * albedo[t[0]] + b[1] * albedo[t[1]] + b[2] * albedo[t[2]];
        for (int k = 0; k < 3; ++k) color.at(x, y, k) = static_cast<uint8_t>(std::clamp(c[k] + 0.5f, 0.0f, 255.0f));
      }
    }
    im.mask.push_back(std::move(mask));
    im.color.push_back(std::move(color));
  }
  return im;
}

double JointError(const body::BodyModel& m, const Pose& a, const Pose& b, int joint) {
  return (body::JointPositions(m, a)[joint] - body::JointPositions(m, b)[joint]).norm();
}

// A site's (wrist, ankle) error, metres.
double SiteError(const body::BodyModel& m, const Pose& a, const Pose& b, const std::string& site) {
  const int i = m.FindSite(site);
  EXPECT_GE(i, 0) << site;
  return (body::SitePositions(m, a)[i] - body::SitePositions(m, b)[i]).norm();
}

double MeanJointError(const body::BodyModel& m, const Pose& a, const Pose& b) {
  double e = 0;
  for (int j = 0; j < body::kNumJoints; ++j) e += JointError(m, a, b, j);
  return e / body::kNumJoints;
}

struct TrackedRun {
  std::vector<track::FrameFit> fits;
};

// Tracks the poses' renders in order; the first frame starts from its true pose when asked.
TrackedRun TrackPoses(const std::vector<Pose>& poses, const std::vector<capture::Camera>& cams, track::TrackOptions o, bool start_from_truth = true) {
  o.progress = false;
  track::Tracker tracker(TrueModel(), o);
  TrackedRun run;
  for (size_t f = 0; f < poses.size(); ++f) {
    const auto cues = track::PrepareCues(cams, Render(cams, poses[f]), o);
    run.fits.push_back(tracker.Track(*cues, static_cast<int>(f), f == 0 && start_from_truth ? &poses[0] : nullptr));
  }
  return run;
}

Pose StandingPose() {
  Pose q = body::RestPose(TestSubject().model);
  return q;
}

// Linear blend of two poses' DOF vectors over `n` frames (first and last included).
std::vector<Pose> Blend(const Pose& a, const Pose& b, int n) {
  std::vector<Pose> out;
  for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / (n - 1)));
  return out;
}

track::TrackOptions SmallOptions() {
  track::TrackOptions o;
  o.model_points = 900;
  o.hull_points = 1000;
  return o;
}

TEST(Track, UnknownStrategyNamesTheKnownOnes) {
  try {
    track::CheckTrackStrategy("nope");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("hierarchical"), std::string::npos) << e.what();
  }
  EXPECT_GE(track::ListTrackStrategies().size(), 6u);
}

// The registry: every strategy named once with a line, the help text built from it, the settings
// each fixes listed with their values, what was asked recorded, bad overrides refused by value.
TEST(Track, RegistryListsStrategiesAndSettingsAndRecordsWhatWasAsked) {
  const auto strategies = track::ListTrackStrategies();
  const std::string help = track::TrackStrategyHelp();
  std::set<std::string> names;
  for (const auto& [name, description] : strategies) {
    EXPECT_TRUE(names.insert(name).second) << name << " twice";
    EXPECT_FALSE(description.empty()) << name;
    EXPECT_NE(help.find(name), std::string::npos) << name << " missing from the help line: " << help;
    EXPECT_NO_THROW(track::CheckTrackStrategy(name));
  }
  std::set<std::string> settings;
  for (const auto& t : track::ListTrackSettings()) {
    settings.insert(t.name);
    EXPECT_FALSE(t.values.empty()) << t.name;
    EXPECT_FALSE(t.description.empty()) << t.name;
  }
  EXPECT_EQ(settings, (std::set<std::string>{"schedule", "polish", "limb_refine", "solver", "correspondence", "color"}));
  track::TrackOptions o;
  o.strategy = "all_at_once";
  o.solver = "ceres";
  o.use_color = 0;
  const auto asked = track::RequestedTrackSettings(o);
  const std::vector<std::pair<std::string, std::string>> expected = {{"strategy", "all_at_once"}, {"solver", "ceres"}, {"color", "0"}};
  EXPECT_EQ(asked, expected);
  o.solver = "newton";
  track::TrackModel m;
  m.body = body::MakeBodyModel(body::BodyDimensions{});
  m.points = {Eigen::Vector3f::Zero()};
  m.normals = {Eigen::Vector3f::UnitZ()};
  m.colors = {Eigen::Vector3f::Zero()};
  m.parts = {0};
  try {
    track::Tracker t(m, o);
    FAIL() << "an unknown solver was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("newton"), std::string::npos) << e.what();
  }
}

// The first frame from no guess at all: the subject standing turned by 120 degrees; the tracker
// searches headings around the hull and must find the pose within 1.5 cm per joint.
TEST(Track, FirstFrameFromNoGuess) {
  const auto cams = Ring(8, 320, 240, 300);
  Pose truth = StandingPose();
  truth[0] = 0.10;
  truth[1] = -0.05;
  truth[5] = 120 * kDeg;
  const TrackedRun run = TrackPoses({truth}, cams, SmallOptions(), false);
  EXPECT_LT(MeanJointError(TestSubject().model, run.fits[0].pose, truth), 0.015);
  EXPECT_FALSE(run.fits[0].lost);
}

// A fast throw: the procedural throw sampled at 10 frames a second (the arm travels up to ~40 cm
// between frames). Every frame must be tracked (none lost) with a mean joint error <= 2 cm.
TEST(Track, FastThrow) {
  const body::BodyModel& m = TestSubject().model;
  const auto throw_motion = synth::MakeProceduralMotion(m, "throw", 2.0);
  std::vector<Pose> poses;
  for (int f = 0; f < 14; ++f) poses.push_back(throw_motion->At(f / 10.0 + 0.3));
  double max_step = 0;
  for (size_t f = 1; f < poses.size(); ++f) max_step = std::max(max_step, SiteError(m, poses[f], poses[f - 1], "wrist_r"));
  ASSERT_GT(max_step, 0.20) << "the throw is not fast enough to be a hard case";
  const auto cams = Ring(8, 320, 240, 300);
  const TrackedRun run = TrackPoses(poses, cams, SmallOptions());
  double mean = 0;
  for (size_t f = 0; f < poses.size(); ++f) {
    EXPECT_FALSE(run.fits[f].lost) << "frame " << f;
    const double e = MeanJointError(m, run.fits[f].pose, poses[f]);
    EXPECT_LT(e, 0.04) << "frame " << f;
    mean += e / poses.size();
  }
  EXPECT_LT(mean, 0.02);
}

// The left forearm folded across the belly (it touches the torso in every view that sees it):
// the wrist must come out within 3 cm, not merged into the torso.
TEST(Track, ForearmAgainstTorso) {
  const body::BodyModel& m = TestSubject().model;
  Pose end = StandingPose();
  // Upper arm down along the side, elbow flexed 100 degrees, the forearm turned inwards.
  const int s = body::JointTable(body::kShoulderL).pose_offset;
  end[s + 0] = 0.1;
  end[s + 1] = -0.45;
  end[s + 2] = 0.9;
  end[body::JointTable(body::kElbowL).pose_offset] = 100 * kDeg;
  body::ClampToLimits(m, &end);
  const auto poses = Blend(StandingPose(), end, 6);
  const auto cams = Ring(8, 320, 240, 300);
  const TrackedRun run = TrackPoses(poses, cams, SmallOptions());
  const Pose& got = run.fits.back().pose;
  EXPECT_LT(SiteError(m, got, end, "wrist_l"), 0.03);
  EXPECT_LT(JointError(m, got, end, body::kElbowL), 0.02);
  for (const auto& f : run.fits) EXPECT_FALSE(f.lost) << "frame " << f.frame;
}

// The right arm raised overhead (shoulder flexed ~165 degrees): wrist within 3 cm.
TEST(Track, ArmRaisedOverhead) {
  const body::BodyModel& m = TestSubject().model;
  Pose end = StandingPose();
  const int s = body::JointTable(body::kShoulderR).pose_offset;
  end[s + 0] = 165 * kDeg;
  body::ClampToLimits(m, &end);
  const auto poses = Blend(StandingPose(), end, 8);
  const auto cams = Ring(8, 320, 240, 300);
  const TrackedRun run = TrackPoses(poses, cams, SmallOptions());
  const Pose& got = run.fits.back().pose;
  EXPECT_GT(body::SitePositions(m, end)[m.FindSite("wrist_r")].z(), body::SitePositions(m, end)[m.FindSite("head_top")].z() - 0.1)
      << "the arm is not overhead";
  EXPECT_LT(SiteError(m, got, end, "wrist_r"), 0.03);
  for (const auto& f : run.fits) EXPECT_FALSE(f.lost) << "frame " << f.frame;
}

// Elbow and knee driven to their flexion limits: the tracked pose stays inside every limit
// (bounds in the solver) and reaches the limit within 5 degrees.
TEST(Track, JointAtItsLimit) {
  const body::BodyModel& m = TestSubject().model;
  Pose end = StandingPose();
  const int elbow = body::JointTable(body::kElbowR).pose_offset;
  const int knee = body::JointTable(body::kKneeL).pose_offset;
  end[elbow] = m.limits[elbow].upper;
  end[knee] = m.limits[knee].upper;
  const int hip = body::JointTable(body::kHipL).pose_offset;
  end[hip] = -50 * kDeg;  // the thigh forward, so the bent knee does not fold into the other leg
  const auto poses = Blend(StandingPose(), end, 7);
  const auto cams = Ring(8, 320, 240, 300);
  const TrackedRun run = TrackPoses(poses, cams, SmallOptions());
  for (const auto& f : run.fits) EXPECT_EQ(body::CountLimitViolations(m, f.pose), 0) << "frame " << f.frame;
  const Pose& got = run.fits.back().pose;
  EXPECT_NEAR(got[elbow], end[elbow], 5 * kDeg);
  EXPECT_NEAR(got[knee], end[knee], 5 * kDeg);
}

// The left arm raised above every camera's image for several frames (the cameras look at the
// lower body): the tracker keeps the arm's last estimate, reports low confidence for it and does
// not diverge; the rest of the body stays tracked.
TEST(Track, LimbHiddenFromEveryCamera) {
  const body::BodyModel& m = TestSubject().model;
  // Cameras low and tilted down: the image top is below the raised arm.
  const auto cams = Ring(8, 320, 240, 450, 0.55, 0.7);
  Pose up = StandingPose();
  const int s = body::JointTable(body::kShoulderL).pose_offset;
  up[s + 0] = 170 * kDeg;
  body::ClampToLimits(m, &up);
  std::vector<Pose> poses = Blend(StandingPose(), up, 10);
  const size_t hidden_from = poses.size();
  // Then hidden for six frames while it keeps moving, and the legs step.
  for (int f = 1; f <= 6; ++f) {
    Pose q = up;
    q[s + 1] = 0.1 * f;
    q[body::JointTable(body::kHipR).pose_offset] = -0.05 * f;
    poses.push_back(q);
  }
  // Check the arm really is outside every image in the hidden frames.
  for (size_t f = hidden_from; f < poses.size(); ++f) {
    for (const auto& c : cams) {
      Eigen::Vector2d uv;
      const Eigen::Vector3d wrist = body::SitePositions(m, poses[f])[m.FindSite("wrist_l")];
      ASSERT_FALSE(c.Project(wrist, &uv) && c.InImage(uv)) << "the wrist is seen by " << c.name << " in frame " << f;
    }
  }
  const TrackedRun run = TrackPoses(poses, cams, SmallOptions());
  const track::FrameFit& before = run.fits[hidden_from - 1];
  for (size_t f = hidden_from + 1; f < poses.size(); ++f) {
    const track::FrameFit& fit = run.fits[f];
    ASSERT_TRUE(fit.pose.allFinite());
    EXPECT_EQ(body::CountLimitViolations(m, fit.pose), 0);
    EXPECT_LT(fit.confidence[body::kLowerArmL], 0.2) << "frame " << f;
    // The hidden forearm keeps its estimate: the elbow DOF moves by less than 5 degrees.
    const int e = body::JointTable(body::kElbowL).pose_offset;
    EXPECT_NEAR(fit.pose[e], before.pose[e], 5 * kDeg) << "frame " << f;
    // The mostly hidden upper arm (its top is still seen) does not run away: the elbow's error
    // grows by less than 5 cm from the last frame the forearm was seen in.
    EXPECT_LT(JointError(m, fit.pose, poses[f], body::kElbowL), JointError(m, before.pose, poses[hidden_from - 1], body::kElbowL) + 0.05)
        << "frame " << f;
    // The legs are still tracked.
    EXPECT_LT(JointError(m, fit.pose, poses[f], body::kKneeR), 0.03) << "frame " << f;
    EXPECT_GT(fit.confidence[body::kLowerLegR], 0.5) << "frame " << f;
  }
}

// The solver's step tolerance stops a stage once its step is short: on the fast throw it takes
// fewer iterations than every iteration (tolerance 0), and each frame's mean joint error stays
// within 3 mm of the full solve's (both against the true poses).
TEST(Track, StepToleranceSavesIterationsNotAccuracy) {
  const body::BodyModel& m = TestSubject().model;
  const auto throw_motion = synth::MakeProceduralMotion(m, "throw", 2.0);
  std::vector<Pose> poses;
  for (int f = 0; f < 8; ++f) poses.push_back(throw_motion->At(f / 10.0 + 0.3));
  const auto cams = Ring(8, 320, 240, 300);
  track::TrackOptions full = SmallOptions(), early = SmallOptions();
  full.step_tolerance = 0;
  early.step_tolerance = 0.01;
  const TrackedRun a = TrackPoses(poses, cams, full), b = TrackPoses(poses, cams, early);
  int iterations_full = 0, iterations_early = 0;
  for (size_t f = 0; f < poses.size(); ++f) {
    iterations_full += a.fits[f].iterations;
    iterations_early += b.fits[f].iterations;
    EXPECT_FALSE(b.fits[f].lost) << "frame " << f;
    EXPECT_LT(MeanJointError(m, b.fits[f].pose, poses[f]), MeanJointError(m, a.fits[f].pose, poses[f]) + 0.003) << "frame " << f;
  }
  EXPECT_LT(iterations_early, 0.8 * iterations_full);
}

// The hand-written Levenberg-Marquardt and Ceres solve the same problem: from a start 10 cm and
// 20 degrees off, both reach the true pose within 1.5 cm per joint.
TEST(Track, CeresAndLmAgree) {
  const body::BodyModel& m = TestSubject().model;
  Pose truth = StandingPose();
  truth[body::JointTable(body::kElbowL).pose_offset] = 60 * kDeg;
  truth[body::JointTable(body::kShoulderR).pose_offset] = -40 * kDeg;
  Pose start = truth;
  start[0] += 0.06;
  start[1] -= 0.08;
  start[5] += 20 * kDeg;
  const auto cams = Ring(8, 320, 240, 300);
  for (const char* solver : {"lm", "ceres"}) {
    track::TrackOptions o = SmallOptions();
    o.solver = solver;
    o.progress = false;
    o.iterations = 16;
    track::Tracker tracker(TrueModel(), o);
    const auto cues = track::PrepareCues(cams, Render(cams, truth), o);
    const track::FrameFit fit = tracker.Track(*cues, 0, &start);
    EXPECT_LT(MeanJointError(m, fit.pose, truth), 0.015) << solver;
  }
}

// The BVH written re-imports to the same joint positions within 1 mm (Y-up centimetres: world
// (x, y, z) is 100 (x, z, -y)), upright (the head above the root, feet below), with the rest pose
// at zero channels.
TEST(Track, BvhRoundTripAndConventions) {
  const body::BodyModel& m = TestSubject().model;
  const auto throw_motion = synth::MakeProceduralMotion(m, "throw", 1.0);
  track::TrackSummary summary;
  summary.strategy = "hierarchical";
  for (int f = 0; f < 10; ++f) {
    track::FrameFit fit;
    fit.frame = f;
    fit.pose = throw_motion->At(f / 10.0);
    fit.pose[5] += 0.3 * f;  // turning, past the Euler angles' wrap
    summary.frames.push_back(fit);
  }
  track::TrackModel model = TrueModel();
  mmt::testing::TempDir dir;
  const fs::path bvh = dir.path() / "motion.bvh";
  track::WriteTrackResult(model, summary, 1.0 / 30, bvh);
  ASSERT_TRUE(fs::exists(dir.path() / "motion.residuals.csv"));
  ASSERT_TRUE(fs::exists(dir.path() / "motion.poses.csv"));
  ASSERT_TRUE(fs::exists(dir.path() / "motion.json"));
  const motion::MotionClip clip = motion::ReadBvh(bvh);
  ASSERT_EQ(clip.num_frames(), 10);
  EXPECT_NEAR(clip.frame_time_s, 1.0 / 30, 1e-9);
  auto to_world = [](const Eigen::Vector3d& p) -> Eigen::Vector3d { return Eigen::Vector3d(p.x(), -p.z(), p.y()); };  // Y-up metres
  double worst = 0;
  for (int f = 0; f < 10; ++f) {
    const auto file = motion::JointPositions(clip, f);
    const auto joints = body::JointPositions(m, summary.frames[f].pose);
    for (int p = 1; p < body::kNumParts; ++p) {
      const int j = clip.FindJoint(body::PartName(p));
      ASSERT_GE(j, 0) << body::PartName(p);
      worst = std::max(worst, (to_world(file[j]) - joints[body::PartJoint(p)]).norm());
    }
    const auto parts = body::WorldFromParts(m, summary.frames[f].pose);
    worst = std::max(worst, (to_world(file[clip.FindJoint("torso")]) - parts[body::kTorso] * m.root_in_rest).norm());
  }
  EXPECT_LT(worst, 0.001);
  // Rest pose (every channel zero): upright in Y.
  const auto rest = motion::JointPositions(clip, -1);
  const double root_y = rest[clip.FindJoint("torso")].y();
  EXPECT_GT(rest[clip.FindJoint("upper_arm_l")].y(), root_y + 0.2);  // shoulders above the pelvis (m)
  EXPECT_LT(rest[clip.FindJoint("lower_leg_l")].y(), root_y - 0.2);  // knees below
}

}  // namespace
}  // namespace mmt
