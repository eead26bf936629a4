// 002 - Visual hull resolution against accuracy and time.
//
// Shape from silhouette carves a voxel grid by the cameras' silhouettes. A finer voxel follows the
// body more closely but costs more: the octree carver's cost follows the surface (it splits only
// the cells the silhouette boundaries cross), so it grows with the square of the resolution, not
// the cube. This notebook carves one turntable frame of the scene's first subject at several
// voxel sizes and measures, against the synthetic world's exact occupancy, the intersection over
// union and the surface distance, and the time (median of repeats, octree and dense alternating),
// then the CSP count's effect on aligning two frames (the turntable's SFSAT).
//
// It runs `bench::BenchHull` (the same code as `mmt bench hull`) with its sweep written here:
// hull_voxel_sweep.csv, csp_count_sweep.csv and their charts in images/.
//
// Usage: notebook_002_hull_resolution --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/bench/hull.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/002_hull_resolution", [](const nb::Args& a) {
    bench::BenchHullOptions o;
    o.scene = nb::Scene(a.quick ? "quick" : "paper");
    o.sweep_dir = a.out;
    o.cache = "runs/cache";
    if (a.quick) {
      o.sweep_voxels_m = {0.04, 0.02, 0.01};
      o.sweep_pairs = 2;
      o.repeats = 1;
    }
    o.progress = false;
    const BenchReport r = bench::BenchHull(o);

    std::string md = "# 002 Visual hull resolution against accuracy and time\n\n";
    md += "Scene `" + o.scene.string() + "`" + (a.quick ? " (the quick scene: 4 cameras at 160x120, so the figures only show the trend)" : "") +
          ". One frame carved at each voxel size, against the exact occupancy.\n\n";
    md += "![IoU against time](images/hull_voxel_sweep.png)\n\n" + nb::CsvTable(a.out / "hull_voxel_sweep.csv") + "\n";
    md += "The CSP count against the rotation error of pairs aligned from no guess:\n\n![CSP count](images/csp_count_sweep.png)\n\n" +
          nb::CsvTable(a.out / "csp_count_sweep.csv") + "\n";
    md += "Headline figures of the same run:\n\n" + nb::MetricsTable(r) + "\n";
    nb::WriteReport(a, md);
  });
}
