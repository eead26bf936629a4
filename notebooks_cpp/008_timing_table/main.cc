// 008 - What each stage costs, beside the paper's timings.
//
// The paper gives one timing paragraph, for rendering a 640 x 480 frame on a 750 MHz machine:
// step 1 (item buffer) about 2 s, step 2 (stretch compensation) 9 s, steps 3 and 4 (visibility in
// the J x K sources, weighting) about 4 minutes each. This notebook times our stages on one scene,
// each as its bench measures it (medians, on this machine's cores): one frame's visual hull, the
// turntable's alignment and refined hull, tracking a frame, and the four rendering steps with the
// straightforward per-pixel reference beside the fast renderer.
//
// It runs `bench::BenchHull` (no sweep), `bench::BenchTrack` (the paper's hierarchical
// strategy, true model) and `bench::BenchRender`.
//
// Usage: notebook_008_timing_table --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/bench/hull.h"
#include "mmt/bench/render.h"
#include "mmt/bench/track.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/008_timing_table", [](const nb::Args& a) {
    const auto scene = nb::Scene(a.quick ? "quick" : "paper");
    bench::BenchHullOptions ho;
    ho.scene = scene;
    ho.repeats = a.quick ? 1 : 5;
    ho.progress = false;
    const BenchReport hull = bench::BenchHull(ho);

    bench::BenchTrackOptions to;
    to.scene = scene;
    to.effects_scene = "none";
    to.estimated = false;
    to.subjects = {a.quick ? "subject1" : "subject2"};
    to.motions = {"throw"};
    to.compare_strategies = {"hierarchical"};
    to.progress = false;
    const BenchReport track = bench::BenchTrack(to);

    bench::BenchRenderOptions ro;
    ro.scene = scene;
    ro.frames = 2;
    ro.source_frames = a.quick ? 6 : 30;
    ro.model_dir = a.out / "no_estimated_model";
    const BenchReport render = bench::BenchRender(ro);

    auto ms = [](double v) { return nb::Fmt(v >= 1000 ? "%.0f" : "%.1f", v) + " ms"; };
    double turntable_ms = 0;
    for (const auto& [k, v] : hull.timings_ms)
      if (k == "model_total") turntable_ms = v;
    std::string md = "# 008 Timing table beside the paper's\n\n";
    md += "Scene `" + scene.string() + "`" + (a.quick ? " (the quick scene, 160x120: the rendering figures are not the paper's 640 x 480)" : "") +
          "; this machine, all its cores.\n\n";
    md += "| stage | paper (750 MHz, one CPU) | mmt |\n|---|---|---|\n";
    md += "| one frame's visual hull (octree) | not given | " + ms(hull.Metric("hull_ms")) + " |\n";
    md += "| turntable: alignment of every frame and the refined hull | not given | " + ms(turntable_ms) + " |\n";
    md += "| tracking, a frame (hierarchical, true model) | not given | " + ms(track.Metric("strategy.hierarchical.ms_per_frame")) + " |\n";
    md += "| rendering step 1 (item buffer) | about 2 s | " + ms(render.Metric("ms_step1")) + " |\n";
    md += "| rendering step 2 (stretch compensation) | about 9 s | " + ms(render.Metric("ms_step2")) + " |\n";
    md += "| rendering step 3 (visibility in the J x K sources) | about 4 min | " + ms(render.Metric("ms_step3")) + " |\n";
    md +=
        "| rendering step 4 (weights and blend; the paper's includes reading the sources) | about 4 min | " + ms(render.Metric("ms_step4")) + " |\n";
    md += "| rendering, a frame (fast) | about 8 min | " + ms(render.Metric("ms_per_frame")) + " |\n";
    md += "| rendering, a frame (the straightforward per-pixel reference) | | " + ms(render.Metric("reference_ms_per_frame")) + " (" +
          nb::Fmt("%.1f", render.Metric("reference_speedup")) + "x the fast one) |\n\n";
    viz::ChartSpec c;
    c.title = "rendering a 640 x 480 frame, step by step";
    c.x_label = "step";
    c.y_label = "ms (log)";
    c.log_y = true;
    viz::ChartSeries paper, ours;
    paper.name = "paper (750 MHz)";
    ours.name = "mmt (this machine)";
    ours.color = Eigen::Vector3d(0.84, 0.15, 0.16);
    const double paper_ms[4] = {2000, 9000, 240000, 240000};
    for (int k = 0; k < 4; ++k) {
      paper.x.push_back(k + 1);
      paper.y.push_back(paper_ms[k]);
      ours.x.push_back(k + 1);
      ours.y.push_back(std::max(1e-3, render.Metric("ms_step" + std::to_string(k + 1))));
    }
    c.series = {paper, ours};
    md += nb::Chart(a, "render_steps", c);
    md += "Rendering's source images: " + std::to_string(ro.source_frames) + " frames x the rig's cameras; loading them is in no figure.\n";
    nb::WriteReport(a, md);
  });
}
