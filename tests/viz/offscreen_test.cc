// VTK offscreen rendering (run under xvfb-run -a; ctest does so for this executable).

#include "mmt/viz/offscreen.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "../support/temp_dir.h"
#include "mmt/viz/video.h"

namespace mmt::viz {
namespace {

int CountPixelsNear(const RgbImage& img, const Eigen::Vector3d& rgb, int tolerance) {
  int n = 0;
  for (size_t i = 0; i < img.pixels.size(); i += 3) {
    bool near = true;
    for (int c = 0; c < 3; ++c) near &= std::abs(img.pixels[i + c] - static_cast<int>(rgb[c] * 255 + 0.5)) <= tolerance;
    n += near;
  }
  return n;
}

TEST(Offscreen, RendersTheSkeletonAndRigWhereTheCameraLooks) {
  Scene scene;
  AddFloorGrid(3.0, 0.5, &scene);
  AddRig(capture::GenerateRig(), 0.4, &scene);
  const body::BodyModel model = body::DefaultBodyModel();
  const Eigen::Vector3d red(0.9, 0.1, 0.1);
  AddSkeleton(model, body::RestPose(model), red, &scene);
  OffscreenRenderer renderer(320, 240);
  ViewCamera view;
  const RgbImage img = renderer.Render(scene, view);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  EXPECT_GT(CountPixelsNear(img, red, 40), 50) << "the skeleton's bones";
  EXPECT_GT(CountPixelsNear(img, Eigen::Vector3d(1, 1, 1), 2), 320 * 240 / 3) << "white background";
  // Looking away from everything leaves only background.
  view.target = view.eye + (view.eye - Eigen::Vector3d(0, 0, 0.9));
  view.target.z() = view.eye.z() + 20;
  EXPECT_EQ(CountPixelsNear(renderer.Render(scene, view), red, 40), 0);
}

TEST(Offscreen, SnapshotPngAndVideoOpenInOpenCV) {
  testing::TempDir dir;
  Scene scene;
  const body::BodyModel model = body::DefaultBodyModel();
  AddSkeleton(model, body::RestPose(model), Eigen::Vector3d(0.1, 0.3, 0.9), &scene);
  RenderSnapshot(scene, ViewCamera{}, 200, 160, dir / "snap.png");
  const cv::Mat png = cv::imread((dir / "snap.png").string());
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.cols, 200);
  EXPECT_EQ(png.rows, 160);

  OffscreenRenderer renderer(160, 128);
  {
    VideoWriter video(dir / "clip.mp4", 160, 128, 25.0);
    for (int f = 0; f < 12; ++f) {
      body::Pose p = body::RestPose(model);
      p[body::JointTable(body::kElbowL).pose_offset] = 0.1 * f;
      Scene s;
      AddSkeleton(model, p, Eigen::Vector3d(0.1, 0.3, 0.9), &s);
      video.Add(renderer.Render(s, ViewCamera{}));
    }
    EXPECT_FALSE(std::filesystem::exists(dir / "clip.mp4")) << "no partial video before Close()";
    video.Close();
  }
  cv::VideoCapture cap((dir / "clip.mp4").string());
  ASSERT_TRUE(cap.isOpened());
  int frames = 0;
  cv::Mat f;
  while (cap.read(f)) ++frames;
  EXPECT_EQ(frames, 12);
}

}  // namespace
}  // namespace mmt::viz
