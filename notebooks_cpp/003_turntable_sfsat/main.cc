// 003 - Shape from silhouette across time on the turntable: alignment strategies side by side.
//
// The subject stands on a turntable whose speed the algorithms do not know. Each frame's visual
// hull gives Colored Surface Points (a point on each bounding edge, with its colour); aligning the
// CSPs of frame t against frame t+1's silhouettes (distance transform) and colours recovers the
// platform's rotation, which then lets all J x K images carve one refined hull (the paper's
// section 2). The alignment is where methods differ: point-to-point and point-to-plane ICP on the
// hulls, GICP, silhouettes alone, and the paper's CSP alignment. This notebook aligns the same
// consecutive pairs with every strategy and compares them against the true rotation.
//
// It runs `bench::BenchAlign` (`mmt bench align`), writing alignment_table.md/.csv here.
//
// Usage: notebook_003_turntable_sfsat --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/align/strategy.h"
#include "mmt/bench/align.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/003_turntable_sfsat", [](const nb::Args& a) {
    bench::BenchAlignOptions o;
    o.scene = nb::Scene(a.quick ? "quick" : "paper");
    o.pairs = a.quick ? 2 : 10;
    o.table = a.out / "alignment_table.md";
    o.progress = false;
    const BenchReport r = bench::BenchAlign(o);
    std::string md = "# 003 Turntable: shape from silhouette across time, strategies side by side\n\n";
    md += "Scene `" + o.scene.string() + "`, " + std::to_string(o.pairs) +
          " consecutive turntable pairs from frame 0, every strategy on the same pairs, "
          "against the true platform rotation." +
          (a.quick ? " The quick scene turns 60 degrees a frame at 160x120: far too coarse, so only the table's form matters." : "") + "\n\n";
    md += mmt::ReadTextFile(o.table) + "\n";
    std::vector<std::pair<std::string, std::pair<double, double>>> pts;
    for (const auto& [name, what] : align::ListStrategies())
      if (!std::isnan(r.Metric(name + ".rot_err_deg_mean")))
        pts.push_back({name, {r.Metric(name + ".ms_per_pair"), r.Metric(name + ".rot_err_deg_mean")}});
    md += nb::Chart(a, "alignment_strategies",
                    nb::Scatter("turntable alignment: accuracy against time", "ms a pair", "rotation error, mean (deg)", pts));
    md += "Every figure of the run:\n\n" + nb::MetricsTable(r, "", 80) + "\n";
    nb::WriteReport(a, md);
  });
}
