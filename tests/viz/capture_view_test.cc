// mmt view of a synthetic capture folder, rendered headless.

#include "mmt/viz/capture_view.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "../support/temp_dir.h"
#include "mmt/core/error.h"
#include "mmt/synth/synthesize.h"
#include "mmt/viz/offscreen.h"

namespace mmt::viz {
namespace {

TEST(CaptureView, ShowsRigSurfaceSkeletonAndImages) {
  testing::TempDir dir;
  const synth::Scene scene = synth::ParseScene(
      "rig: {cameras: 4, width: 96, height: 72, focal_px: 90}\n"
      "subjects:\n  - {name: s, base: subject2, cell_m: 0.02, target_edge_m: 0.03}\n"
      "sequences:\n  - {name: throw, type: throw, frames: 3}\n",
      "view.yaml");
  synth::SynthOptions o;
  o.out = dir.path();
  o.progress = false;
  synth::Synthesize(scene, o);
  CaptureViewOptions v;
  v.capture = dir / "s";
  v.frame = 2;
  const CaptureView view = BuildCaptureView(v);
  EXPECT_EQ(view.title, "s throw frame 2");
  EXPECT_EQ(view.scene.images.size(), 4u);
  ASSERT_EQ(view.scene.meshes.size(), 1u);
  EXPECT_EQ(view.scene.meshes[0].colors.size(), view.scene.meshes[0].vertices.size());
  EXPECT_FALSE(view.scene.spheres.empty()) << "skeleton joints";
  // The posed surface stands on the floor and spans the subject's height.
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : view.scene.meshes[0].vertices) {
    lo = std::min(lo, p.z());
    hi = std::max(hi, p.z());
  }
  EXPECT_NEAR(lo, 0.0f, 0.02f);
  EXPECT_GT(hi - lo, 1.3f);
  RenderSnapshot(view.scene, view.camera, 320, 224, dir / "snap.png");
  const cv::Mat img = cv::imread((dir / "snap.png").string());
  ASSERT_FALSE(img.empty());
  // Something other than the white background is drawn in the middle of the view.
  const cv::Mat centre = img(cv::Rect(110, 50, 100, 120));
  EXPECT_LT(cv::mean(centre)[0], 240.0);
  // A folder that is not there is a clear error naming it (not its missing rig file).
  CaptureViewOptions bad;
  bad.capture = dir / "nothing";
  try {
    BuildCaptureView(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nothing: no such capture folder"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mmt::viz
