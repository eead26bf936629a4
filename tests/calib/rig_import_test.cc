// Calibrations from other tools: files written here by each format's published layout, with
// cameras whose every parameter is known, read back exactly; the round trip through every writer;
// the real Qualisys calibration of pose2sim-demo; the refusals; and the checks that catch a
// transform read the wrong way round.

#include "mmt/calib/rig_import.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "../support/realdata.h"
#include "../support/temp_dir.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"

namespace mmt::calib {
namespace {

namespace fs = std::filesystem;
using capture::Camera;
using capture::Rig;

void Write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// Every parameter of two cameras equal to `tol` (pixels, unitless coefficients, metres, rotation).
void ExpectSameCamera(const Camera& a, const Camera& b, double tol) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_NEAR(a.fx, b.fx, tol) << a.name;
  EXPECT_NEAR(a.fy, b.fy, tol) << a.name;
  EXPECT_NEAR(a.cx, b.cx, tol) << a.name;
  EXPECT_NEAR(a.cy, b.cy, tol) << a.name;
  EXPECT_NEAR(a.skew, b.skew, tol) << a.name;
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(a.distortion[i], b.distortion[i], tol) << a.name << " coefficient " << i;
  EXPECT_LT((a.cam_from_world.rotation - b.cam_from_world.rotation).norm(), tol) << a.name;
  EXPECT_LT((a.cam_from_world.translation - b.cam_from_world.translation).norm(), tol) << a.name;
}

// The paper's studio with real-camera lenses: distortion and (where the format has it) skew.
Rig LensRig(bool skew) {
  Rig rig = capture::GenerateRig({.num_cameras = 4, .focal_px = 610, .width = 640, .height = 480});
  for (int k = 0; k < rig.size(); ++k) {
    Camera& c = rig.cameras[k];
    c.fy = c.fx * 1.001;
    c.cx += 2.25 * k - 3;
    c.cy -= 1.5 * k;
    c.skew = skew ? 0.4 : 0;
    c.distortion = {-0.21 + 0.01 * k, 0.07, 0.0009, -0.0004, 0.011, 0, 0, 0};
  }
  return rig;
}

TEST(RigImport, PublishedLayoutsReadExactly) {
  ::mmt::testing::TempDir dir;
  // One camera, 90 degrees about z from the world (Rodrigues (0, 0, pi/2): x_cam = -y_world... i.e.
  // R = [[0 -1 0] [1 0 0] [0 0 1]]), 2 m in front of it.
  const Eigen::Matrix3d r = (Eigen::Matrix3d() << 0, -1, 0, 1, 0, 0, 0, 0, 1).finished();
  Camera want;
  want.name = "cam_01";
  want.width = 1088;
  want.height = 1920;
  want.fx = 1681.5;
  want.fy = 1682.25;
  want.cx = 533.0;
  want.cy = 948.0;
  want.distortion = {-0.046, 0.14, 0.0006, 0.0007, 0, 0, 0, 0};
  want.cam_from_world = Rigid3d(r, Eigen::Vector3d(0.1, -0.2, 2.0));

  // Pose2Sim's Calib.toml (Pose2Sim/Demo_*/calibration/Calib*.toml): metres.
  Write(dir / "Calib.toml", R"([cam_01]
name = "cam_01"
size = [ 1088.0, 1920.0]
matrix = [ [ 1681.5, 0.0, 533.0], [ 0.0, 1682.25, 948.0], [ 0.0, 0.0, 1.0]]
distortions = [ -0.046, 0.14, 0.0006, 0.0007]
rotation = [ 0.0, 0.0, 1.5707963267948966]
translation = [ 0.1, -0.2, 2.0]
fisheye = false

[metadata]
adjusted = false
error = 0.0
)");
  Rig p2s = ImportRig(RigFormat::kPose2Sim, {dir / "Calib.toml"});
  ASSERT_EQ(p2s.size(), 1);
  ExpectSameCamera(p2s[0], want, 1e-12);

  // Anipose's calibration.toml (aniposelib CameraGroup.dump): the board's unit, mm here.
  Write(dir / "calibration.toml", R"([cam_0]
name = "cam_01"
size = [ 1088, 1920,]
matrix = [ [ 1681.5, 0.0, 533.0,], [ 0.0, 1682.25, 948.0,], [ 0.0, 0.0, 1.0,],]
distortions = [ -0.046, 0.14, 0.0006, 0.0007, 0.0,]
rotation = [ 0.0, 0.0, 1.5707963267948966,]
translation = [ 100.0, -200.0, 2000.0,]

[metadata]
adjusted = true
error = 0.41
)");
  ExpectSameCamera(ImportRig(RigFormat::kAnipose, {dir / "calibration.toml"})[0], want, 1e-12);

  // COLMAP's text model: quaternion (w x y z) of the same rotation, the principal point half a
  // pixel further (its pixel origin is the corner of the first pixel).
  const double h = std::sqrt(0.5);
  Write(dir / "sparse/cameras.txt",
        "# Camera list with one line of data per camera:\n1 OPENCV 1088 1920 1681.5 1682.25 533.5 948.5 -0.046 0.14 0.0006 0.0007\n");
  Write(dir / "sparse/images.txt",
        "# Image list\n3 " + std::to_string(h) + " 0 0 " + std::to_string(h) + " 0.1 -0.2 2.0 1 cam_01.jpg\n100.5 200.25 -1 300 400 17\n");
  ExpectSameCamera(ImportRig(RigFormat::kColmap, {dir / "sparse"})[0], want, 1e-6);  // the quaternion's 6 printed digits

  // EasyMocap's intri.yml / extri.yml (OpenCV FileStorage), Rodrigues and the matrix both given.
  Write(dir / "easymocap/intri.yml", R"(%YAML:1.0
---
names:
  - "cam_01"
K_cam_01: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1681.5, 0., 533., 0., 1682.25, 948., 0., 0., 1. ]
dist_cam_01: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.046, 0.14, 0.0006, 0.0007, 0. ]
)");
  Write(dir / "easymocap/extri.yml", R"(%YAML:1.0
---
names:
  - "cam_01"
R_cam_01: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 0., 1.5707963267948966 ]
Rot_cam_01: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 0., -1., 0., 1., 0., 0., 0., 0., 1. ]
T_cam_01: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0.1, -0.2, 2.0 ]
)");
  // No H_/W_ in this file: the size must be given.
  EXPECT_THROW(ImportRig(RigFormat::kEasyMocap, {dir / "easymocap"}), InputError);
  ExpectSameCamera(ImportRig(RigFormat::kEasyMocap, {dir / "easymocap"}, {.image_width = 1088, .image_height = 1920})[0], want, 1e-12);

  // Qualisys: rows of r are the camera's axes (x right, y up, z back), x y z its centre in mm,
  // intrinsics in 64ths of a pixel.
  const Eigen::Matrix3d q = Eigen::Vector3d(1, -1, -1).asDiagonal() * r;
  const Eigen::Vector3d centre = want.CenterInWorld() * 1000;
  char xml[4096];
  std::snprintf(xml, sizeof xml, R"(<?xml version='1.0' encoding='ASCII'?>
<calibration type="regular">
  <cameras>
    <camera active="1" avg-residual="0.40" serial="cam_01" viewrotation="0">
      <fov_video bottom="1919" left="0" right="1087" top="0"/>
      <transform r11="%.17g" r12="%.17g" r13="%.17g" r21="%.17g" r22="%.17g" r23="%.17g" r31="%.17g" r32="%.17g" r33="%.17g" x="%.17g" y="%.17g" z="%.17g"/>
      <intrinsic centerPointU="34112" centerPointV="60672" focalLengthU="107616" focalLengthV="107664" radialDistortion1="-0.046" radialDistortion2="0.14" radialDistortion3="0" skew="0" tangentalDistortion1="0.0006" tangentalDistortion2="0.0007" sensorMaxU="69568" sensorMaxV="122816" sensorMinU="0" sensorMinV="0"/>
    </camera>
    <camera active="0" serial="spare"/>
  </cameras>
</calibration>
)",
                q(0, 0), q(0, 1), q(0, 2), q(1, 0), q(1, 1), q(1, 2), q(2, 0), q(2, 1), q(2, 2), centre.x(), centre.y(), centre.z());
  Write(dir / "lab.qca.txt", xml);
  const Rig qtm = ImportRig(RigFormat::kQualisys, {dir / "lab.qca.txt"});
  ASSERT_EQ(qtm.size(), 1);  // the inactive one left out, and said
  ExpectSameCamera(qtm[0], want, 1e-9);
  ASSERT_EQ(qtm.notes.size(), 1u);
  EXPECT_NE(qtm.notes[0].find("spare: inactive"), std::string::npos) << qtm.notes[0];
}

TEST(RigImport, EveryWriterRoundTrips) {
  ::mmt::testing::TempDir dir;
  for (RigFormat f : {RigFormat::kQualisys, RigFormat::kPose2Sim, RigFormat::kAnipose, RigFormat::kColmap, RigFormat::kEasyMocap}) {
    SCOPED_TRACE(RigFormatName(f));
    // Pose2Sim keeps four coefficients, COLMAP has no skew: the rig holds only what the format does.
    Rig rig = LensRig(f != RigFormat::kColmap);
    if (f == RigFormat::kPose2Sim)
      for (Camera& c : rig.cameras) c.distortion[4] = 0;
    const std::vector<fs::path> files = ExportRig(rig, f, dir / RigFormatName(f));
    std::vector<fs::path> in = files;
    const Rig back = ImportRig(f, in);
    ASSERT_EQ(back.size(), rig.size());
    for (int k = 0; k < rig.size(); ++k) ExpectSameCamera(back[k], rig[k], 1e-9);
  }
}

TEST(RigImport, RefusalsNameTheFileTheLineAndTheField) {
  ::mmt::testing::TempDir dir;
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  Write(dir / "c/cameras.txt", "# comment\n1 OPENCV_FISHEYE 640 480 500 500 320 240 0 0 0 0\n");
  Write(dir / "c/images.txt", "");
  std::string m = message([&] { ImportRig(RigFormat::kColmap, {dir / "c"}); });
  EXPECT_NE(m.find("cameras.txt:2: MODEL: \"OPENCV_FISHEYE\" is not read"), std::string::npos) << m;

  Write(dir / "fish.toml",
        "[cam_01]\nname = \"a\"\nsize = [640, 480]\nmatrix = [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\ndistortions = [0, 0, 0, 0]\n"
        "rotation = [0, 0, 0]\ntranslation = [0, 0, 0]\nfisheye = true\n");
  m = message([&] { ImportRig(RigFormat::kPose2Sim, {dir / "fish.toml"}); });
  EXPECT_NE(m.find("fish.toml:8: cam_01.fisheye"), std::string::npos) << m;

  Write(dir / "short.toml",
        "[cam_01]\nsize = [640, 480]\nmatrix = [[500, 0, 320], [0, 500, 240], [0, 0, 1]]\ndistortions = [0, 0, 0, 0]\nrotation = [0, 0]\ntranslation "
        "= [0, 0, 0]\n");
  m = message([&] { ImportRig(RigFormat::kPose2Sim, {dir / "short.toml"}); });
  EXPECT_NE(m.find("short.toml:5: cam_01.rotation: has 2 numbers; 3 expected"), std::string::npos) << m;

  Write(dir / "q.qca",
        "<calibration><cameras>\n<camera serial=\"c7\">\n<fov_video left=\"0\" top=\"0\" right=\"639\" bottom=\"479\"/>\n"
        "<transform r11=\"1\" r12=\"0\" r13=\"0\" r21=\"0\" r22=\"1\" r23=\"0\" r31=\"0\" r32=\"0\" r33=\"1\" x=\"0\" y=\"0\"/>\n"
        "<intrinsic/></camera></cameras></calibration>\n");
  m = message([&] { ImportRig(RigFormat::kQualisys, {dir / "q.qca"}); });
  EXPECT_NE(m.find("q.qca:4: camera c7.transform.z: missing"), std::string::npos) << m;

  // A rotation 1e-3 from orthonormal: an error naming the camera's field (1e-5 is the limit).
  Write(dir / "e/intri.yml",
        "%YAML:1.0\n---\nnames: [\"a\"]\nK_a: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n"
        "dist_a: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [0, 0, 0, 0, 0]\nH_a: 480\nW_a: 640\n");
  Write(dir / "e/extri.yml",
        "%YAML:1.0\n---\nnames: [\"a\"]\nRot_a: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [1.001, 0, 0, 0, 1, 0, 0, 0, 1]\n"
        "T_a: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [0, 0, 0]\n");
  m = message([&] { ImportRig(RigFormat::kEasyMocap, {dir / "e"}); });
  EXPECT_NE(m.find("extri.yml: Rot_a: not a rotation"), std::string::npos) << m;
  // 2e-6 from orthonormal: replaced by the nearest rotation, and noted.
  Write(dir / "e/extri.yml",
        "%YAML:1.0\n---\nnames: [\"a\"]\nRot_a: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [1.000001, 0, 0, 0, 1, 0, 0, 0, 1]\n"
        "T_a: !!opencv-matrix\n   rows: 3\n   cols: 1\n   dt: d\n   data: [0, 0, 0]\n");
  const Rig near = ImportRig(RigFormat::kEasyMocap, {dir / "e"});
  ASSERT_EQ(near.notes.size(), 1u);
  EXPECT_NE(near.notes[0].find("Rot_a: orthonormalised"), std::string::npos) << near.notes[0];
  EXPECT_LT((near[0].cam_from_world.rotation - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

// Points of a studio's floor and a box seen by every camera of the paper rig, and their true pixels.
PointObservations StudioPoints(const Rig& rig) {
  PointObservations obs;
  int i = 0;
  for (double x : {-0.8, 0.0, 0.8})
    for (double y : {-0.8, 0.0, 0.8}) obs.points["p" + std::to_string(i++)] = Eigen::Vector3d(x, y, (i % 3) * 0.4);
  for (const Camera& c : rig.cameras)
    for (const auto& [name, x] : obs.points) {
      Eigen::Vector2d px;
      if (c.Project(x, &px)) obs.pixels[c.name][name] = px;
    }
  return obs;
}

TEST(RigImport, AnInvertedTransformIsDetectedNotAccepted) {
  const Rig rig = capture::GenerateRig();
  const PointObservations obs = StudioPoints(rig);
  EXPECT_TRUE(CheckRigGeometry(rig).empty());
  const ReprojectionCheck good = CheckReprojection(rig, obs);
  EXPECT_TRUE(good.problems.empty()) << good.problems.front();
  EXPECT_LT(good.rms_all_px, 1e-9);

  // The file's transform is the camera's pose (world_from_cam), read as cam_from_world.
  Rig inverted = rig;
  for (Camera& c : inverted.cameras) c.cam_from_world = c.cam_from_world.Inverse();
  const std::vector<std::string> geometry = CheckRigGeometry(inverted);
  EXPECT_GE(geometry.size(), 4u) << "of 8 cameras";  // the ring's inverted centres coincide
  for (const std::string& p : geometry) EXPECT_NE(p.find("inverted"), std::string::npos) << p;
  const ReprojectionCheck bad = CheckReprojection(inverted, obs);
  EXPECT_GT(bad.rms_all_px, 100.0);
  EXPECT_LT(bad.rms_inverted_px, 1e-9);
  ASSERT_FALSE(bad.problems.empty());
  bool said = false;
  for (const std::string& p : bad.problems) said |= p.find("look inverted") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(RigImport, ACameraThatSeesNoneOfThePointsIsNamed) {
  const Rig rig = capture::GenerateRig({.num_cameras = 3});
  PointObservations obs = StudioPoints(rig);
  obs.pixels.erase("cam01");
  obs.pixels["camX"] = obs.pixels["cam00"];
  const ReprojectionCheck check = CheckReprojection(rig, obs);
  std::string all;
  for (const std::string& p : check.problems) all += p + "\n";
  EXPECT_NE(all.find("camera cam01 sees none of the points"), std::string::npos) << all;
  EXPECT_NE(all.find("camera camX of the points is not in the rig"), std::string::npos) << all;
}

TEST(RigImport, PointsFileRoundTripsAndRefusesUnknownNames) {
  ::mmt::testing::TempDir dir;
  const Rig rig = capture::GenerateRig({.num_cameras = 2});
  const PointObservations obs = StudioPoints(rig);
  WritePointObservations(obs, dir / "points.yaml");
  const PointObservations back = ReadPointObservations(dir / "points.yaml");
  EXPECT_EQ(back.points, obs.points);
  EXPECT_EQ(back.pixels, obs.pixels);
  Write(dir / "bad.yaml", "points:\n  a: [0, 0, 0]\ncameras:\n  cam00:\n    b: [1, 2]\n");
  try {
    ReadPointObservations(dir / "bad.yaml");
    ADD_FAILURE() << "accepted a pixel of an unknown point";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:5: cameras.cam00.b: is not one of the points"), std::string::npos) << e.what();
  }
}

// The lab's own Qualisys calibration of pose2sim-demo: the walkway's listed points land inside
// every camera's image, in front of it, the 5 cm-high points above the floor points, and the four
// cameras look at one volume. (Pixel errors against the floor images: docs/realdata.md.)
TEST(RigImport, QualisysCalibrationOfTheRealLab) {
  MMT_REQUIRE_REALDATA(qca, "pose2sim-demo/calibration/Calib.qca.txt");
  const Rig rig = ImportRig(RigFormat::kQualisys, {qca});
  ASSERT_EQ(rig.size(), 4);
  EXPECT_TRUE(CheckRigGeometry(rig).empty());
  for (const Camera& c : rig.cameras) {
    SCOPED_TRACE(c.name);
    EXPECT_EQ(c.width, 1088);
    EXPECT_EQ(c.height, 1920);
    EXPECT_NEAR(c.fx, 1675, 10);  // 107,200 sub-pixels / 64, within the four cameras' spread
    EXPECT_NEAR(c.CenterInWorld().z(), 1.8, 0.3);  // cameras on stands about 1.7 - 2.1 m high
    for (double x : {-2.0, 0.0})
      for (double y : {-0.3, 0.0, 0.3}) {
        Eigen::Vector2d floor, raised;
        double depth = 0;
        ASSERT_TRUE(c.Project(Eigen::Vector3d(x, y, 0), &floor, &depth));
        EXPECT_GT(depth, 1.0);
        EXPECT_TRUE(c.InImage(floor)) << floor.transpose();
        if (y == 0) {
          ASSERT_TRUE(c.Project(Eigen::Vector3d(x, y, 0.05), &raised));
          EXPECT_LT(raised.y(), floor.y()) << "a point 5 cm up must appear higher in an upright image";
        }
      }
  }
}

}  // namespace
}  // namespace mmt::calib
