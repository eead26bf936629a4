#include "mmt/capture/rig.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "../support/replace.h"
#include "../support/temp_dir.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"

namespace mmt::capture {
namespace {

using testing::Replace;

TEST(RigGenerator, CamerasEvenlySpacedOnThePerimeterLookingInward) {
  RigGeneratorOptions o;
  o.num_cameras = 8;
  o.radius_m = 3.5;
  o.height_m = 1.3;
  const Rig rig = GenerateRig(o);
  ASSERT_EQ(rig.size(), 8);
  for (int k = 0; k < rig.size(); ++k) {
    const Camera& c = rig[k];
    EXPECT_EQ(c.width, 640);
    EXPECT_EQ(c.height, 480);
    const Eigen::Vector3d centre = c.CenterInWorld();
    EXPECT_NEAR(centre.head<2>().norm(), 3.5, 1e-12);
    EXPECT_NEAR(centre.z(), 1.3, 1e-12);
    const double az = std::atan2(centre.y(), centre.x());
    const double expected = (-90.0 + 45.0 * k) * M_PI / 180.0;
    EXPECT_NEAR(std::remainder(az - expected, 2 * M_PI), 0.0, 1e-12) << c.name;
    Eigen::Vector2d px;
    ASSERT_TRUE(c.Project(o.look_at, &px));
    EXPECT_NEAR(px.x(), 319.5, 1e-9);
    EXPECT_NEAR(px.y(), 239.5, 1e-9);
  }
  EXPECT_EQ(rig[0].name, "cam00");
  EXPECT_EQ(rig[7].name, "cam07");
  EXPECT_NO_THROW(rig.Check());
}

TEST(RigGenerator, AnyCameraCountAndBadOptions) {
  RigGeneratorOptions o;
  o.num_cameras = 3;
  EXPECT_EQ(GenerateRig(o).size(), 3);
  o.num_cameras = 0;
  EXPECT_THROW(GenerateRig(o), Error);
  o.num_cameras = 8;
  o.focal_px = -5;
  EXPECT_THROW(GenerateRig(o), Error);
}

Rig DistortedRig() {
  Rig rig = GenerateRig();
  rig.cameras[2].distortion = {-0.2, 0.05, 0.001, -0.002, 0.01, 0, 0, 0};
  rig.cameras[5].distortion = {0.1, -0.01, 0, 0, 0.001, 0.02, -0.003, 0.0004};
  rig.cameras[3].fx = 610.25;
  return rig;
}

void ExpectSameRig(const Rig& a, const Rig& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].name, b[k].name);
    EXPECT_EQ(a[k].width, b[k].width);
    EXPECT_EQ(a[k].height, b[k].height);
    EXPECT_LT((a[k].K() - b[k].K()).norm(), 1e-12);
    for (int i = 0; i < 8; ++i) EXPECT_NEAR(a[k].distortion[i], b[k].distortion[i], 1e-15);
    EXPECT_LT((a[k].cam_from_world.Matrix() - b[k].cam_from_world.Matrix()).norm(), 1e-14);
  }
}

TEST(RigFile, OurFileReadsBackExactly) {
  testing::TempDir dir;
  const Rig rig = DistortedRig();
  WriteRig(rig, dir / "rig.yaml");
  ExpectSameRig(rig, ReadRig(dir / "rig.yaml"));
}

// OpenCV's own cv::FileStorage reads what we write...
TEST(RigFile, OpenCVReadsOurFile) {
  const Rig rig = DistortedRig();
  cv::FileStorage fs(FormatRig(rig), cv::FileStorage::READ | cv::FileStorage::MEMORY);
  ASSERT_TRUE(fs.isOpened());
  EXPECT_EQ(static_cast<int>(fs["num_cameras"]), 8);
  const cv::FileNode cams = fs["cameras"];
  ASSERT_EQ(cams.size(), 8u);
  for (int k = 0; k < 8; ++k) {
    cv::Mat K, d, R, t;
    cams[k]["K"] >> K;
    cams[k]["distortion"] >> d;
    cams[k]["R"] >> R;
    cams[k]["t"] >> t;
    EXPECT_EQ(static_cast<std::string>(cams[k]["name"]), rig[k].name);
    EXPECT_EQ(static_cast<int>(cams[k]["image_width"]), 640);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(K.at<double>(i, j), rig[k].K()(i, j));
        EXPECT_EQ(R.at<double>(i, j), rig[k].cam_from_world.rotation(i, j));
      }
      EXPECT_EQ(t.at<double>(i), rig[k].cam_from_world.translation[i]);
    }
    for (int i = 0; i < static_cast<int>(d.total()); ++i) EXPECT_EQ(d.at<double>(i), rig[k].distortion[i]);
  }
}

// ...and we read what cv::FileStorage writes.
TEST(RigFile, WeReadOpenCVsFile) {
  const Rig rig = DistortedRig();
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "num_cameras" << rig.size() << "cameras"
     << "[";
  for (const Camera& c : rig.cameras) {
    cv::Mat K(3, 3, CV_64F), R(3, 3, CV_64F), t(3, 1, CV_64F), d(1, 8, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        K.at<double>(i, j) = c.K()(i, j);
        R.at<double>(i, j) = c.cam_from_world.rotation(i, j);
      }
      t.at<double>(i) = c.cam_from_world.translation[i];
    }
    for (int i = 0; i < 8; ++i) d.at<double>(i) = c.distortion[i];
    fs << "{"
       << "name" << c.name << "image_width" << c.width << "image_height" << c.height << "K" << K << "distortion" << d << "R" << R << "t" << t << "}";
  }
  fs << "]";
  ExpectSameRig(rig, ParseRig(fs.releaseAndGetString(), "opencv.yaml"));
}

// A hand-written rig in block style, as a user would edit it.
constexpr const char* kHandWritten = R"(%YAML:1.0
---
num_cameras: 1
cameras:
   -
      name: front
      image_width: 640
      image_height: 480
      K: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 600., 0., 319.5, 0., 600., 239.5, 0., 0., 1. ]
      R: !!opencv-matrix
         rows: 3
         cols: 3
         dt: d
         data: [ 1., 0., 0., 0., 0., -1., 0., 1., 0. ]
      t: !!opencv-matrix
         rows: 3
         cols: 1
         dt: d
         data: [ 0., 1.3, 3.5 ]
)";

TEST(RigFile, ReadsAHandWrittenRigWithoutDistortion) {
  const Rig rig = ParseRig(kHandWritten, "hand.yaml");
  ASSERT_EQ(rig.size(), 1);
  EXPECT_EQ(rig[0].name, "front");
  EXPECT_FALSE(rig[0].HasDistortion());
  EXPECT_LT((rig[0].CenterInWorld() - Eigen::Vector3d(0, -3.5, 1.3)).norm(), 1e-12);
}

// Bad rigs: one clear error naming the file, the line and the field.
std::string ErrorOf(const std::string& text) {
  try {
    ParseRig(text, "bad.yaml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Any one-channel element type OpenCV writes (dt), read as OpenCV stores it, and flow style.
TEST(RigFile, ReadsOtherElementTypesAndFlowStyle) {
  std::string text = Replace(kHandWritten, "dt: d\n         data: [ 600., 0., 319.5", "dt: f\n         data: [ 600.1, 0., 319.5");
  text = Replace(text, "dt: d\n         data: [ 0., 1.3, 3.5 ]", "dt: i\n         data: [ 0, 1, 3 ]");
  const Rig rig = ParseRig(text, "types.yaml");
  EXPECT_EQ(rig[0].fx, static_cast<double>(600.1f));
  EXPECT_EQ(rig[0].cam_from_world.translation, Eigen::Vector3d(0, 1, 3));
  const Rig flow = ParseRig(
      "%YAML:1.0\n---\ncameras: [ { name: a, image_width: 64, image_height: 48,\n"
      "  K: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 60., 0., 31.5, 0., 60., 23.5, 0., 0., 1. ] },\n"
      "  R: !!opencv-matrix { rows: 3, cols: 3, dt: d, data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ] },\n"
      "  t: !!opencv-matrix { rows: 1, cols: 3, dt: d, data: [ 0., 0., 2. ] } } ]\n",
      "flow.yaml");
  ASSERT_EQ(flow.size(), 1);
  EXPECT_EQ(flow[0].width, 64);
  EXPECT_EQ(flow[0].cam_from_world.translation, Eigen::Vector3d(0, 0, 2));
  EXPECT_NE(ErrorOf(Replace(text, "dt: i", "dt: 3d")).find("cameras[0].t: not an OpenCV matrix: dt '3d'"), std::string::npos);
}

TEST(RigFileErrors, MalformedYaml) {
  const std::string e = ErrorOf(Replace(kHandWritten, "image_width: 640", "image_width: [640"));
  EXPECT_EQ(e.rfind("bad.yaml", 0), 0u) << e;
  EXPECT_NE(e.find("malformed YAML"), std::string::npos) << e;
}

TEST(RigFileErrors, EmptyFile) {
  EXPECT_EQ(ErrorOf(""), "bad.yaml:1: empty rig file");
  EXPECT_EQ(ErrorOf("  \n\n"), "bad.yaml:1: empty rig file");
}

TEST(RigFileErrors, MissingMatrixNamesCameraFieldAndLine) {
  const std::string text = Replace(kHandWritten, "      K: !!opencv-matrix", "      Kx: !!opencv-matrix");
  EXPECT_EQ(ErrorOf(text), "bad.yaml:5: cameras[0].K: missing");
}

TEST(RigFileErrors, WrongMatrixShape) {
  const std::string e =
      ErrorOf(Replace(kHandWritten, "rows: 3\n         cols: 3\n         dt: d\n         data: [ 1., 0., 0., 0., 0., -1., 0., 1., 0. ]",
                      "rows: 2\n         cols: 3\n         dt: d\n         data: [ 1., 0., 0., 0., 0., -1. ]"));
  EXPECT_EQ(e, "bad.yaml:14: cameras[0].R: is 2x3, expected 3x3");
}

TEST(RigFileErrors, MatrixDataDisagreesWithItsShape) {
  const std::string e = ErrorOf(Replace(kHandWritten, "rows: 3\n         cols: 3\n         dt: d\n         data: [ 1., 0.",
                                        "rows: 2\n         cols: 3\n         dt: d\n         data: [ 1., 0."));
  EXPECT_EQ(e.find("bad.yaml:14: cameras[0].R: not an OpenCV matrix"), 0u) << e;
}

TEST(RigFileErrors, VectorsMayBeRowsOrColumns) {
  const Rig rig = ParseRig(Replace(kHandWritten, "rows: 3\n         cols: 1", "rows: 1\n         cols: 3"), "row.yaml");
  EXPECT_LT((rig[0].CenterInWorld() - Eigen::Vector3d(0, -3.5, 1.3)).norm(), 1e-12);
}

TEST(RigFileErrors, NotARotation) {
  const std::string e = ErrorOf(Replace(kHandWritten, "data: [ 1., 0., 0., 0., 0., -1.", "data: [ 2., 0., 0., 0., 0., -1."));
  EXPECT_NE(e.find("cameras[0].R: not a rotation"), std::string::npos) << e;
}

// What real calibrations contain (issue 23): skew, rotations rounded to a few digits, the
// distortion models of OpenCV's calibration. Anything else is refused naming the camera and field.
TEST(RigFile, ReadsSkewRoundedRotationsAndEveryOpenCVDistortionModel) {
  // Skew: K(0,1) is the camera's skew, written back in K.
  const Rig skewed = ParseRig(Replace(kHandWritten, "data: [ 600., 0., 319.5", "data: [ 600., 1.25, 319.5"), "skew.yaml");
  EXPECT_EQ(skewed[0].skew, 1.25);
  EXPECT_EQ(ParseRig(FormatRig(skewed), "again.yaml")[0].skew, 1.25);
  // A rotation rounded to 7 digits (|R^T R - I| about 1e-7): the nearest rotation, noted.
  const std::string rounded = Replace(kHandWritten, "data: [ 1., 0., 0., 0., 0., -1., 0., 1., 0. ]",
                                      "data: [ 0.8660254, 0., 0.5, -0.3535534, 0.7071068, 0.6123724, -0.3535534, -0.7071068, 0.6123724 ]");
  const Rig r = ParseRig(rounded, "rounded.yaml");
  const Eigen::Matrix3d& R = r[0].cam_from_world.rotation;
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  ASSERT_EQ(r.notes.size(), 1u);
  EXPECT_NE(r.notes[0].find("rounded.yaml: front: R orthonormalised"), std::string::npos) << r.notes[0];
  EXPECT_TRUE(ParseRig(kHandWritten, "exact.yaml").notes.empty());
  // 1e-4 off: not a rotation, with the deviation named.
  const std::string e = ErrorOf(Replace(kHandWritten, "data: [ 1., 0., 0., 0., 0., -1.", "data: [ 1.0001, 0., 0., 0., 0., -1."));
  EXPECT_NE(e.find("cameras[0].R: not a rotation matrix (orthonormal with determinant +1, to 1e-5"), std::string::npos) << e;
  // Distortion: 2 (k1 k2), 4, 5 and 8 coefficients; 12 (thin prism) refused.
  auto with_distortion = [&](const std::string& values, int n) {
    return Replace(kHandWritten, "      R: !!opencv-matrix",
                   "      distortion: !!opencv-matrix\n         rows: 1\n         cols: " + std::to_string(n) +
                       "\n         dt: d\n         data: [ " + values + " ]\n      R: !!opencv-matrix");
  };
  const Rig two = ParseRig(with_distortion("-0.2, 0.05", 2), "k1k2.yaml");
  EXPECT_EQ(two[0].distortion, (Distortion{-0.2, 0.05, 0, 0, 0, 0, 0, 0}));
  const Rig eight = ParseRig(with_distortion("0.1, -0.01, 0.001, 0.002, 0.001, 0.02, -0.003, 0.0004", 8), "rational.yaml");
  EXPECT_EQ(eight[0].distortion[7], 0.0004);
  const std::string twelve = ErrorOf(with_distortion("0, 0, 0, 0, 0, 0, 0, 0, 0.01, 0, 0, 0", 12));
  EXPECT_NE(twelve.find("cameras[0].distortion"), std::string::npos) << twelve;
  EXPECT_NE(twelve.find("1x2 or 1x4 or 1x5 or 1x8"), std::string::npos) << twelve;
}

TEST(RigFileErrors, NotFiniteTranslation) {
  const std::string e = ErrorOf(Replace(kHandWritten, "data: [ 0., 1.3, 3.5 ]", "data: [ 0., .nan, 3.5 ]"));
  EXPECT_NE(e.find("cameras[0].t: has a value that is not finite"), std::string::npos) << e;
}

TEST(RigFileErrors, CameraCountContradiction) {
  const std::string e = ErrorOf(Replace(kHandWritten, "num_cameras: 1", "num_cameras: 8"));
  EXPECT_EQ(e, "bad.yaml:3: num_cameras: says 8 but the file lists 1 cameras");
}

TEST(RigFileErrors, NonPositiveImageSizeAndBadIntrinsics) {
  EXPECT_NE(ErrorOf(Replace(kHandWritten, "image_height: 480", "image_height: 0")).find("cameras[0].image_height: must be positive"),
            std::string::npos);
  EXPECT_NE(ErrorOf(Replace(kHandWritten, "0., 0., 1. ]", "0., 0., 2. ]")).find("cameras[0].K: must be"), std::string::npos);
}

TEST(RigFileErrors, MissingFileAndNoCameras) {
  testing::TempDir dir;
  try {
    ReadRig(dir / "nope.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.yaml"), std::string::npos);
  }
  EXPECT_EQ(ErrorOf("%YAML:1.0\n---\nnum_cameras: 0\n"), "bad.yaml: cameras: missing");
}

TEST(Layout, CaptureFolderPaths) {
  EXPECT_EQ(RigPath("cap").string(), "cap/rig.yaml");
  EXPECT_EQ(ColorPath("cap", "turntable", "cam03", 7).string(), "cap/sequences/turntable/cam03/color/000007.png");
  EXPECT_EQ(MaskPath("cap", "throw", "cam00", 123456).string(), "cap/sequences/throw/cam00/mask/123456.png");
  EXPECT_EQ(TruthDir("cap").string(), "cap/truth");
}

}  // namespace
}  // namespace mmt::capture
