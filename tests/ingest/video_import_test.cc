// mmt import video's job: videos of one 2-D scene (tests/ingest/scene2d.h) seen by cameras of
// different sizes and orientations, started at different moments; the offsets found from their
// motion energy, the frames written exactly as decoded, and the hard cases refused by name.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "../support/temp_dir.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/layout.h"
#include "mmt/capture/rig.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/ingest/video_import.h"
#include "scene2d.h"

namespace mmt {
namespace {
namespace fs = std::filesystem;

// Camera k sees the scene scaled to its size, turned a quarter when portrait.
cv::Mat View(const Image8& rgb, int w, int h) {
  cv::Mat m(rgb.height, rgb.width, CV_8UC3, const_cast<uint8_t*>(rgb.data.data())), bgr, out;
  cv::cvtColor(m, bgr, cv::COLOR_RGB2BGR);
  if (h > w) cv::rotate(bgr, bgr, cv::ROTATE_90_CLOCKWISE);
  cv::resize(bgr, out, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  return out;
}

// The video of camera (w x h) showing scene frames first, first + 1, ..., first + count - 1.
void WriteVideo(const fs::path& path, const testing::Scene2d& scene, int first, int count, int w, int h, double fps = 30) {
  cv::VideoWriter vw(path.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), fps, cv::Size(w, h));
  ASSERT_TRUE(vw.isOpened()) << path;
  for (int i = first; i < first + count; ++i) vw.write(View(scene.Frame(i), w, h));
  vw.release();
}

struct Studio {
  testing::TempDir dir;
  testing::Scene2d scene{80};
  std::vector<std::pair<int, int>> sizes = {{160, 120}, {120, 160}, {200, 150}};
  std::vector<int> starts = {5, 2, 0};  // the scene frame each video starts at
  std::vector<fs::path> videos;
  fs::path rig;

  explicit Studio(std::vector<int> counts = {70, 73, 75}) {
    capture::Rig r;
    for (size_t k = 0; k < sizes.size(); ++k) {
      capture::Camera c;
      c.name = "cam0" + std::to_string(k + 1);
      c.width = sizes[k].first;
      c.height = sizes[k].second;
      c.fx = c.fy = 0.9 * c.width;
      c.cx = 0.5 * (c.width - 1);
      c.cy = 0.5 * (c.height - 1);
      const double a = 2 * M_PI * k / sizes.size();
      c.cam_from_world = capture::LookAt(Eigen::Vector3d(3 * std::cos(a), 3 * std::sin(a), 1.3), Eigen::Vector3d(0, 0, 0.9));
      r.cameras.push_back(c);
      videos.push_back(dir / ("cam0" + std::to_string(k + 1) + ".mp4"));
      WriteVideo(videos.back(), scene, starts[k], counts[k], c.width, c.height);
    }
    rig = dir / "rig.yaml";
    capture::WriteRig(r, rig);
  }

  ingest::VideoImportOptions Options(const std::string& out) const {
    ingest::VideoImportOptions o;
    o.videos = videos;
    o.rig = rig;
    o.out = dir / out;
    o.sequence = "walk";
    o.progress = false;
    return o;
  }
};

// Frame `index` of a video as OpenCV decodes it, RGB.
Image8 Decoded(const fs::path& video, int index) {
  cv::VideoCapture cap(video.string(), cv::CAP_FFMPEG);
  cv::Mat bgr;
  for (int i = 0; i <= index; ++i) cap.read(bgr);
  Image8 out(bgr.cols, bgr.rows, 3);
  cv::Mat dst(bgr.rows, bgr.cols, CV_8UC3, out.data.data());
  cv::cvtColor(bgr, dst, cv::COLOR_BGR2RGB);
  return out;
}

TEST(VideoImport, AutoOffsetsFromMotionEnergyAndFramesAsDecoded) {
  Studio s;
  ingest::VideoImportOptions o = s.Options("cap");
  o.auto_offsets = true;
  const ingest::VideoImportResult r = ingest::ImportVideos(o);
  // Scene frame 5 opens video 1, is frame 3 of video 2 and frame 5 of video 3.
  EXPECT_EQ(r.offsets, (std::vector<int>{0, 3, 5}));
  for (size_t k = 1; k < 3; ++k) EXPECT_GT(r.offset_scores[k], 0.5) << k;  // measured 0.58 and 0.60: other sizes, a turned camera
  EXPECT_EQ(r.frames, 70);
  EXPECT_NEAR(r.fps, 30.0, 0.01);
  EXPECT_EQ(r.segment_method, "median");
  const capture::CaptureFolder cap(o.out);
  EXPECT_EQ(cap.Sequence("walk").frames, 70);
  EXPECT_EQ(cap.rig()[1].width, 120);  // the portrait camera kept its size
  // Frames are the decoded ones at the offsets, exactly; masks exist for each.
  for (int k = 0; k < 3; ++k) {
    for (int i : {0, 33, 69}) {
      const Image8 got = capture::ReadColorImage(capture::ColorPath(o.out, "walk", cap.rig()[k].name, i));
      EXPECT_EQ(got.data, Decoded(s.videos[k], r.offsets[k] + i).data) << k << " " << i;
    }
  }
  const auto frame = cap.LoadFrame("walk", 40, false);
  ASSERT_EQ(frame.mask.size(), 3u);
  // capture.json records the sources and offsets.
  const auto j = nlohmann::json::parse(ReadTextFile(o.out / "capture.json"));
  EXPECT_EQ(j["sources"]["walk"]["offsets"], (std::vector<int>{0, 3, 5}));
  EXPECT_EQ(j["sources"]["walk"]["videos"][1]["file"], fs::absolute(s.videos[1]).lexically_normal().string());
  EXPECT_FALSE(fs::exists(o.out / ".import-walk.partial"));
  // Given offsets and a start: frame i of camera k is its video's frame round(start fps) + offset + i.
  ingest::VideoImportOptions g = s.Options("cap");
  g.sequence = "given";
  g.offsets = {0, 3, 5};
  g.start_s = 0.1;
  g.frames = 10;
  const auto rg = ingest::ImportVideos(g);
  EXPECT_EQ(rg.frames, 10);
  EXPECT_EQ(capture::ReadColorImage(capture::ColorPath(g.out, "given", "cam03", 4)).data, Decoded(s.videos[2], 3 + 5 + 4).data);
  // Both sequences now in the folder.
  EXPECT_EQ(capture::CaptureFolder(g.out).sequences().size(), 2u);
}

std::string ErrorOf(const ingest::VideoImportOptions& o) {
  try {
    ingest::ImportVideos(o);
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

TEST(VideoImport, HardCasesAreRefusedByNameAndLeaveNothingBehind) {
  Studio s;
  // A video with no frames, and a file that is not a video.
  {
    ingest::VideoImportOptions o = s.Options("empty");
    const fs::path none = s.dir / "none.mp4";
    cv::VideoWriter vw(none.string(), cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 30, cv::Size(200, 150));
    vw.release();
    o.videos[2] = none;
    const std::string e = ErrorOf(o);
    EXPECT_NE(e.find("none.mp4"), std::string::npos) << e;
    WriteFileAtomic(none, "not a video at all");
    const std::string e2 = ErrorOf(o);
    EXPECT_NE(e2.find("none.mp4"), std::string::npos) << e2;
    EXPECT_FALSE(fs::exists(o.out / "capture.json"));
  }
  // Rates that differ.
  {
    ingest::VideoImportOptions o = s.Options("rates");
    const fs::path slow = s.dir / "slow.mp4";
    WriteVideo(slow, s.scene, 0, 40, 200, 150, 25);
    o.videos[2] = slow;
    const std::string e = ErrorOf(o);
    EXPECT_NE(e.find("slow.mp4"), std::string::npos) << e;
    EXPECT_NE(e.find("frame rates differ"), std::string::npos) << e;
  }
  // A video whose frames are turned against the rig's camera.
  {
    ingest::VideoImportOptions o = s.Options("turned");
    std::swap(o.videos[0], o.videos[1]);
    const std::string e = ErrorOf(o);
    EXPECT_NE(e.find("turned"), std::string::npos) << e;
    EXPECT_NE(e.find("cam01"), std::string::npos) << e;
  }
  // Offsets that leave no common frames.
  {
    ingest::VideoImportOptions o = s.Options("apart");
    o.offsets = {0, 90, 0};
    const std::string e = ErrorOf(o);
    EXPECT_NE(e.find("no frame every camera has"), std::string::npos) << e;
    ingest::VideoImportOptions c = s.Options("count");
    c.offsets = {0, 1};
    EXPECT_NE(ErrorOf(c).find("2 offsets for 3 videos"), std::string::npos);
    EXPECT_FALSE(fs::exists(o.out / "capture.json"));
    EXPECT_FALSE(fs::exists(o.out / ".import-walk.partial"));
  }
  // A video that ends before the frames asked for: the common frames, and a note naming it.
  {
    ingest::VideoImportOptions o = s.Options("short");
    o.frames = 1000;
    const auto r = ingest::ImportVideos(o);
    EXPECT_EQ(r.frames, 70);
    bool said = false;
    for (const auto& n : r.notes) said |= n.find("cam01.mp4 ends early: 70 frames imported, not 1000") != std::string::npos;
    EXPECT_TRUE(said);
  }
}

// The subject leaving one camera's image: its masks are empty there, not a patch of background.
TEST(VideoImport, ASubjectLeavingTheImageLeavesAnEmptyMask) {
  testing::Scene2d scene(60);
  for (int i = 40; i < 60; ++i) scene.xs[i] = 200 + 3 * i;  // gone past the right border
  const Image8 plate = scene.Background();
  const ingest::SegmentOptions o;
  for (int i : {45, 50, 59}) {
    const Image8 m = ingest::SegmentAgainst(scene.Frame(i), plate, o);
    size_t fg = 0;
    for (uint8_t v : m.data) fg += v != 0;
    EXPECT_EQ(fg, 0u) << i;
  }
  // Half out of the image: the visible half, cut by the border.
  scene.xs[30] = scene.width - 1;
  EXPECT_GT(ingest::MaskIou(ingest::SegmentAgainst(scene.Frame(30), plate, o), scene.TrueMask(30)), 0.9);
}

}  // namespace
}  // namespace mmt
