// The hull job (`mmt hull`, pipeline/hull_job.h) on a small synthetic capture, against its truth:
// the conservative hull contains the subject, so its height is at least the true surface's less a
// voxel, and its reprojection covers every silhouette; each file it is asked for is written and
// announced in order, and the report holds what it wrote.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <vector>

#include "../support/temp_dir.h"
#include "mmt/core/report.h"
#include "mmt/pipeline/hull_job.h"
#include "mmt/raster/mesh_io.h"
#include "mmt/synth/scene.h"
#include "mmt/synth/synthesize.h"

namespace mmt {
namespace {

// A two-frame turntable of subject 1 (named s) seen by `rig` (a scene's rig block), into `dir`.
void SmallTurntable(const std::filesystem::path& dir, const std::string& rig, double cell_m) {
  const synth::Scene scene =
      synth::ParseScene("rig: " + rig + "\nsubjects:\n  - {name: s, base: subject1, cell_m: " + std::to_string(cell_m) +
                            ", target_edge_m: " + std::to_string(1.5 * cell_m) + "}\nsequences:\n  - {name: turntable, type: turntable, frames: 2}\n",
                        "hull_job.yaml");
  synth::SynthOptions so;
  so.out = dir;
  so.progress = false;
  synth::Synthesize(scene, so);
}

TEST(HullJob, WritesWhatItIsAskedForAndContainsTheSubject) {
  testing::TempDir dir;
  SmallTurntable(dir.path(), "{cameras: 6, width: 160, height: 120, focal_px: 150}", 0.02);

  pipeline::HullJobOptions o;
  o.capture = dir / "s";
  o.sequence = "turntable";
  o.hull.voxel_m = 0.02;
  o.out = dir / "out" / "hull.ply";
  o.grid = dir / "out" / "hull.occ";
  o.csp = dir / "out" / "csp.ply";
  o.coverage = dir / "out" / "coverage.csv";
  o.json = dir / "out" / "hull.json";
  std::filesystem::create_directories(dir / "out");
  std::vector<std::filesystem::path> announced;
  o.on_written = [&](const std::filesystem::path& p) { announced.push_back(p); };
  const BenchReport r = pipeline::RunHullJob(o);

  const std::vector<std::filesystem::path> asked = {o.out, o.grid, o.csp, o.coverage, o.json};
  EXPECT_EQ(announced, asked);
  for (const auto& p : asked) EXPECT_TRUE(std::filesystem::exists(p)) << p;
  EXPECT_EQ(ReadReport(o.json).Metric("voxels"), r.Metric("voxels"));

  // The true surface's height (frame 0 of the turntable).
  const raster::TriangleMesh truth = raster::ReadPly(dir / "s" / "truth" / "turntable" / "surface_000000.ply");
  float z0 = 1e9f, z1 = -1e9f;
  for (const auto& v : truth.vertices) z0 = std::min(z0, v.z()), z1 = std::max(z1, v.z());
  const double height = z1 - z0;
  ASSERT_GT(height, 1.6);
  // Contains the subject (a voxel for the sampling); six cameras leave at most 15 cm above it
  // (measured: 1.80 m; coverage 1.000 in all six views, spill 24-27 %).
  EXPECT_GE(r.Metric("height_m"), height - o.hull.voxel_m);
  EXPECT_LE(r.Metric("height_m"), height + 0.15);
  // Clean masks: the hull's reprojection covers them all.
  EXPECT_GE(r.Metric("coverage_min"), 0.99);
  EXPECT_GT(r.Metric("csps"), 0);
  EXPECT_GT(r.Metric("surface_voxels"), 0);
  EXPECT_LT(r.Metric("surface_voxels"), r.Metric("voxels"));
}

TEST(HullJob, ABadSnapshotCameraIsRefusedBeforeAnythingIsWritten) {
  testing::TempDir dir;
  SmallTurntable(dir.path(), "{cameras: 4, width: 64, height: 48, focal_px: 60}", 0.03);
  pipeline::HullJobOptions o;
  o.capture = dir / "s";
  o.sequence = "turntable";
  o.out = dir / "hull.ply";
  o.snapshot = dir / "snap.png";
  o.snapshot_camera = 9;
  try {
    pipeline::RunHullJob(o);
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--snapshot-camera"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(o.out));
}

}  // namespace
}  // namespace mmt
