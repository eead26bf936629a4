// The Middlebury dino (real images, real calibration): imported (Otsu's level per image with
// hysteresis, the largest component, the data set's dilation and erosion; the world turned Z up),
// carved, and reprojected into every good view. Skipped when ../shared/realdata is absent.

#include <gtest/gtest.h>

#include "../support/realdata.h"
#include "../support/temp_dir.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/capture/middlebury.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/hull/coverage.h"
#include "mmt/hull/visual_hull.h"

namespace mmt {
namespace {

TEST(MiddleburyDino, HullCoversEveryGoodSilhouette) {
  MMT_REQUIRE_REALDATA(par, "middlebury-dino/dinoSR_par.txt");
  testing::TempDir dir;
  const capture::MiddleburyImport imp = capture::ImportMiddlebury(par.parent_path(), dir / "dino");
  EXPECT_EQ(imp.name, "dinoSR");
  ASSERT_EQ(imp.cameras.size(), 15u);  // the 16 views less dinoSR0006, whose silhouette is not good
  EXPECT_TRUE(imp.volume);
  const capture::CaptureFolder cap(dir / "dino");
  ASSERT_TRUE(cap.has_volume());
  // mmt's world: Z up along the ring's axis, the cameras at one height looking down at the box,
  // which stands on z = 0.
  double z_min = 1e9, z_max = -1e9;
  for (const auto& c : cap.rig().cameras) {
    z_min = std::min(z_min, c.CenterInWorld().z());
    z_max = std::max(z_max, c.CenterInWorld().z());
    EXPECT_LT(c.cam_from_world.rotation(2, 2), 0.0) << c.name;  // the optical axis points down
  }
  EXPECT_GT(z_min, cap.volume_max().z());
  EXPECT_LT(z_max - z_min, 0.01);
  EXPECT_EQ(cap.volume_min().z(), 0.0);
  const auto frame = cap.LoadFrame("object", 0, false);
  std::vector<const Image8*> masks;
  for (const auto& m : frame.mask) masks.push_back(&m);
  hull::HullOptions o;
  o.volume.min = cap.volume_min();
  o.volume.max = cap.volume_max();
  o.voxel_m = 0.001;
  hull::HullStats st;
  const hull::OccupancyGrid g = hull::CarveHull(cap.rig().cameras, masks, o, &st);
  EXPECT_TRUE(st.cameras_ignored.empty());
  // It stands on the floor: its lowest voxels within the box's 5 mm margin (and 1 mm) of z = 0.
  int lowest = g.nz;
  for (int k = 0; k < g.nz && lowest == g.nz; ++k)
    for (int j = 0; j < g.ny && lowest == g.nz; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (g.Get(i, j, k)) {
          lowest = k;
          break;
        }
  EXPECT_LE(lowest * o.voxel_m, 0.006);
  // The dino is about 7 x 9 x 7 cm: its hull fills a good part of the tight box, none of the margin.
  EXPECT_GT(g.Volume(), 5e-5);
  EXPECT_LT(g.Volume(), 0.073 * 0.087 * 0.073);
  const auto cov = hull::ReprojectionCoverage(g, cap.rig().cameras, masks);
  for (const auto& c : cov) {
    // What the hull leaves uncovered is what another view's silhouette or calibration disagrees
    // with: under 2% of any good silhouette (0.8% at most, measured at 0.5 mm, docs/alignment.md).
    EXPECT_GT(c.coverage(), 0.98) << c.camera;
    // Spill: the 1 mm voxels' extent beyond their centres, and the concavities no view carves.
    EXPECT_LT(c.spill_fraction(), 0.08) << c.camera;
  }
}

TEST(MiddleburyDino, MalformedCalibrationNamesFileLineAndField) {
  MMT_REQUIRE_REALDATA(par, "middlebury-dino/dinoSR_par.txt");
  testing::TempDir dir;
  std::string text = ReadTextFile(par);
  // The third view's t1 becomes "x0.01".
  size_t line = text.find('\n');
  line = text.find('\n', line + 1);
  const size_t end = text.find('\n', line + 1);
  const size_t last = text.rfind(' ', end);
  const size_t prev = text.rfind(' ', last - 1);
  const size_t before = text.rfind(' ', prev - 1);
  text.replace(before + 1, prev - before - 1, "x0.01");
  WriteFileAtomic(dir / "set" / "dinoSR_par.txt", text);
  WriteFileAtomic(dir / "set" / "dinoSR_good_silhouette_images.txt", ReadTextFile(par.parent_path() / "dinoSR_good_silhouette_images.txt"));
  try {
    capture::ImportMiddlebury(dir / "set", dir / "out");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("dinoSR_par.txt:3: dinoSR0002.png.t: 'x0.01' is not a number"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "capture.json"));
}

}  // namespace
}  // namespace mmt
