// mmt render --capture and mmt bench novel on the small synthetic capture (4 cameras at 160 x 120)
// and, when ../shared/realdata is there, on the Middlebury dino: what they write, that the two
// commands agree, a source camera's own view, and bad options named before anything is written.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "../support/error_line.h"
#include "../support/json_metrics.h"
#include "../support/mmt_command.h"
#include "../support/realdata.h"
#include "../support/small_capture.h"
#include "../support/temp_dir.h"

namespace mmt {
namespace {

namespace fs = std::filesystem;
using testing::Mmt;

nlohmann::json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

// PSNR (dB) of two BGR images inside a 0/255 mask.
double Psnr(const cv::Mat& a, const cv::Mat& b, const cv::Mat& mask) {
  double se = 0;
  long long n = 0;
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      if (!mask.at<uint8_t>(y, x)) continue;
      for (int c = 0; c < 3; ++c) {
        const double d = double(a.at<cv::Vec3b>(y, x)[c]) - b.at<cv::Vec3b>(y, x)[c];
        se += d * d;
        ++n;
      }
    }
  return n ? 10 * std::log10(255.0 * 255 / std::max(se / n, 1e-10)) : 0;
}

// A camera left out: render --capture writes its files and score, and bench novel's figure for
// that camera is the same (both render it from the other three). With three cameras 90 degrees
// apart the hull is a coarse one and most of what cam02 sees no other camera does (measured:
// paper 11.19 dB, textured 4.26 dB, holes 0.86): the figures are checked for agreement and
// range, not quality.
TEST(Novel, RenderLeaveOutAndBenchNovelAgree) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const testing::CommandResult r =
      Mmt("render --capture " + cap.string() + " --sequence turntable --frame 0 --leave-out cam02 --out " + (tmp / "view").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"render.png", "textured.png", "compare.png", "mesh.ply", "novel.json"}) EXPECT_TRUE(fs::exists(tmp / "view" / f)) << f;
  const cv::Mat render = cv::imread((tmp / "view" / "render.png").string());
  EXPECT_EQ(render.cols, 160);
  EXPECT_EQ(render.rows, 120);
  const nlohmann::json view = ReadJson(tmp / "view" / "novel.json");
  ASSERT_TRUE(testing::HasNumericMetrics(view, {"psnr_db", "ssim", "psnr_mesh_db", "ssim_mesh", "coverage", "psnr_covered_db", "faces"}));
  EXPECT_EQ(view["config"]["camera"], "cam02");
  EXPECT_EQ(view["config"]["sources"], 3);

  const testing::CommandResult b = Mmt("bench novel --capture " + cap.string() + " --sequence turntable --json " + (tmp / "novel.json").string() +
                                       " --figure " + (tmp / "novel.png").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const nlohmann::json bench = ReadJson(tmp / "novel.json");
  EXPECT_EQ(bench["stage"], "novel");
  ASSERT_TRUE(testing::HasNumericMetrics(
      bench, {"psnr_db", "ssim", "psnr_mesh_db", "cameras_scored", "psnr_db.cam00", "ssim.cam01", "psnr_mesh_db.cam02", "psnr_db.cam03"}));
  EXPECT_EQ(bench["metrics"]["cameras_scored"], 4);
  EXPECT_NEAR(bench["metrics"]["psnr_db.cam02"].get<double>(), view["metrics"]["psnr_db"].get<double>(), 1e-9);
  EXPECT_NEAR(bench["metrics"]["psnr_mesh_db.cam02"].get<double>(), view["metrics"]["psnr_mesh_db"].get<double>(), 1e-9);
  double mean = 0;
  for (const char* c : {"cam00", "cam01", "cam02", "cam03"}) {
    const double p = bench["metrics"][std::string("psnr_db.") + c].get<double>();
    EXPECT_GT(p, 5.0) << c;
    EXPECT_LT(p, 40.0) << c;
    mean += p / 4;
  }
  EXPECT_NEAR(bench["metrics"]["psnr_db"].get<double>(), mean, 1e-9);
  EXPECT_TRUE(fs::exists(tmp / "novel.png"));
}

// --camera FILE with every camera a source: the file's first camera is cam00, whose own image the
// render then reproduces where the hull covers its silhouette (each pixel's most frontal source is
// itself), away from the silhouette's edge: there the sensor's blend of body and background is
// made again and sources clear of their own edge are taken (ibr::RenderOptions), so the pixels
// three or more inside it are compared exactly (the four cameras' hull is fat enough to cover
// the silhouette whole), the whole silhouette within 30 dB.
TEST(Novel, RenderFromACameraFileReproducesThatCamerasImage) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const testing::CommandResult r =
      Mmt("render --capture " + cap.string() + " --camera " + (cap / "rig.yaml").string() + " --out " + tmp.path().string());
  ASSERT_EQ(r.code, 0) << r.out;
  const cv::Mat render = cv::imread((tmp / "render.png").string());
  const cv::Mat real = cv::imread((cap / "sequences/turntable/cam00/color/000000.png").string());
  const cv::Mat mask = cv::imread((cap / "sequences/turntable/cam00/mask/000000.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(render.empty() || real.empty() || mask.empty());
  cv::Mat inner;
  cv::erode(mask, inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
  ASSERT_GT(cv::countNonZero(inner), 80);  // 111 pixels of the small capture's silhouette
  EXPECT_GT(Psnr(render, real, inner), 60.0);
  EXPECT_GT(Psnr(render, real, mask), 30.0);
  const nlohmann::json view = ReadJson(tmp / "novel.json");
  EXPECT_EQ(view["config"]["sources"], 4);
  EXPECT_FALSE(view["metrics"].contains("psnr_db"));  // nothing to compare with
}

// Bad options are named in one line before anything is written.
TEST(Novel, BadOptionsAreNamed) {
  const fs::path cap = testing::SmallCapture();
  testing::TempDir tmp;
  const fs::path out = tmp / "out";
  const testing::CommandResult unknown = Mmt("render --capture " + cap.string() + " --leave-out cam09 --out " + out.string());
  EXPECT_NE(unknown.code, 0);
  EXPECT_NE(unknown.out.find("cam09"), std::string::npos) << unknown.out;
  EXPECT_NE(unknown.out.find("cam00, cam01, cam02, cam03"), std::string::npos) << unknown.out;
  const testing::CommandResult neither = Mmt("render --capture " + cap.string() + " --out " + out.string());
  EXPECT_NE(neither.code, 0);
  EXPECT_NE(neither.out.find("--leave-out"), std::string::npos) << neither.out;
  const testing::CommandResult both =
      Mmt("render --capture " + cap.string() + " --leave-out cam01 --camera " + (cap / "rig.yaml").string() + " --out " + out.string());
  EXPECT_NE(both.code, 0) << both.out;
  const testing::CommandResult frame = Mmt("render --capture " + cap.string() + " --frame 99 --leave-out cam01 --out " + out.string());
  EXPECT_NE(frame.code, 0);
  EXPECT_NE(frame.out.find("--frame 99"), std::string::npos) << frame.out;
  const testing::CommandResult motion = Mmt("render --capture " + cap.string() + " --leave-out cam01 --motion x.bvh --out " + out.string());
  EXPECT_NE(motion.code, 0) << motion.out;
  EXPECT_FALSE(fs::exists(out)) << "a refused run wrote " << out;
}

// The Middlebury dino, every view rendered from the other 14 at 1 mm: its plaster seen from 22.5
// degrees away through a hull of 14 silhouettes. Measured: paper 17.70 dB, textured 15.78 dB,
// coverage 0.990.
TEST(Novel, MiddleburyDinoLeaveOneOut) {
  MMT_REQUIRE_REALDATA(dino, "middlebury-dino");
  testing::TempDir tmp;
  const testing::CommandResult imp = Mmt("import middlebury --dir " + dino.string() + " --out " + (tmp / "dino").string());
  ASSERT_EQ(imp.code, 0) << imp.out;
  const testing::CommandResult b = Mmt("bench novel --capture " + (tmp / "dino").string() + " --voxel 1mm --json " + (tmp / "novel.json").string());
  ASSERT_EQ(b.code, 0) << b.out;
  const nlohmann::json bench = ReadJson(tmp / "novel.json");
  EXPECT_EQ(bench["metrics"]["cameras_scored"], 15);
  EXPECT_GT(bench["metrics"]["psnr_db"].get<double>(), 16.0);
  EXPECT_GT(bench["metrics"]["psnr_db"].get<double>(), bench["metrics"]["psnr_mesh_db"].get<double>() + 1.0);
  EXPECT_GT(bench["metrics"]["coverage"].get<double>(), 0.97);
}

}  // namespace
}  // namespace mmt
