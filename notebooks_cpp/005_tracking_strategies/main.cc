// 005 - Markerless tracking: strategies side by side.
//
// The 22-DOF model is fitted to every frame from the silhouettes (distance transforms), the
// frame's visual hull (point-to-plane or point-to-point) and colour. The paper fits
// hierarchically: the torso base first, then each limb from the shoulder or hip down. The
// alternatives fit all 22 DOF at once, drop colour, use point-to-point correspondences, or hand the
// same problems to Ceres instead of our Levenberg-Marquardt. This notebook tracks the same motion
// with every strategy, with the true model (so only the tracker differs), against the true joint
// positions (MPJPE) and angles, and the time a frame; at full size it also sweeps iterations,
// model points and image scale per strategy (track_sweep.csv, images/track_sweep.png).
//
// It runs `bench::BenchTrack` (`mmt bench track`).
//
// Usage: notebook_005_tracking_strategies --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/bench/track.h"
#include "mmt/track/track.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/005_tracking_strategies", [](const nb::Args& a) {
    bench::BenchTrackOptions o;
    o.effects_scene = "none";
    o.estimated = false;
    o.progress = false;
    if (a.quick) {
      o.scene = nb::Scene("quick");
      o.subjects = {"subject1"};
      o.motions = {"throw"};
      o.compare_motions = {"throw"};
    } else {
      o.scene = nb::Scene("paper");
      o.subjects = {"subject2"};
      o.motions = {"throw", "kungfu"};
      o.sweep_dir = a.out;
    }
    const BenchReport r = bench::BenchTrack(o);
    std::string md = "# 005 Tracking strategies side by side\n\n";
    md += "Scene `" + o.scene.string() + "`, " + o.subjects.front() + "'s " + o.compare_motions.front() +
          ", the true model, clean images; each strategy from the true first-frame pose.\n\n";
    md += "| strategy | MPJPE | joint angles | lost frames | ms a frame |\n|---|---|---|---|---|\n";
    for (const auto& [name, description] : track::ListTrackStrategies()) {
      const std::string p = "strategy." + name + ".";
      if (std::isnan(r.Metric(p + "mpjpe_mm"))) continue;
      md += "| " + name + " | " + nb::Fmt("%.1f", r.Metric(p + "mpjpe_mm")) + " mm | " + nb::Fmt("%.2f", r.Metric(p + "angle_err_deg")) + " deg | " +
            nb::Fmt("%.0f", r.Metric(p + "lost_frames")) + " | " + nb::Fmt("%.1f", r.Metric(p + "ms_per_frame")) + " |\n";
    }
    std::vector<std::pair<std::string, std::pair<double, double>>> pts;
    for (const auto& [name, description] : track::ListTrackStrategies())
      if (!std::isnan(r.Metric("strategy." + name + ".mpjpe_mm")))
        pts.push_back({name, {r.Metric("strategy." + name + ".ms_per_frame"), r.Metric("strategy." + name + ".mpjpe_mm")}});
    md += "\n" + nb::Chart(a, "tracking_strategies", nb::Scatter("tracking: accuracy against time", "ms a frame", "MPJPE (mm)", pts));
    md += "Every figure of the run:\n\n" + nb::MetricsTable(r, "", 80) + "\n";
    if (!a.quick) md += "![accuracy against time, a curve per strategy](images/track_sweep.png)\n\n" + nb::CsvTable(a.out / "track_sweep.csv") + "\n";
    nb::WriteReport(a, md);
  });
}
