// 004 - Joints from the exercise sequences.
//
// With the turntable's refined shape in hand, the subject moves one joint at a time. Shape from
// silhouette across time for articulated objects (the paper's [5]) aligns the still rest of the
// body and the moving part separately in every frame, segments the surface points between them
// by which motion explains each point's silhouettes and colours better, and solves for the joint
// centre the two motions share (for elbows and knees also the hinge axis). Alternating
// segmentation and alignment converges in a few rounds. The eight joints and the labelled shape
// make the 9-part, 22-DOF kinematic model.
//
// It runs `bench::BenchModel` (`mmt bench model`) on the scene's first subject: every joint's
// centre against the truth, hinge axes, labels, and the time; with the sweep (full size) of voxel
// size, points and iterations written here as model_sweep.csv and images/model_sweep.png.
//
// Usage: notebook_004_joint_estimation --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/bench/model.h"
#include "mmt/body/body_model.h"
#include "mmt/pipeline/demo.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/004_joint_estimation", [](const nb::Args& a) {
    bench::BenchModelOptions o;
    o.effects_scene = "none";
    o.subjects = {"subject1"};
    o.model_dir = a.out / "models";
    o.progress = false;
    if (a.quick) {
      // The main job's quick scene and model build: 12-frame exercises searched 80 degrees a
      // frame, one segmentation round, fewer points and iterations, an 8 mm refined hull.
      o.scene = nb::Scene("demo_quick");
      o.build = pipeline::QuickModelOptions();
    } else {
      o.scene = nb::Scene("paper");
      o.sweep_dir = a.out;
    }
    const BenchReport r = bench::BenchModel(o);
    std::string md = "# 004 Joints from the exercise sequences\n\n";
    md += "Scene `" + o.scene.string() + "`, subject1: the turntable's shape, then each of the eight exercises.\n\n";
    md += "| figure | value |\n|---|---|\n";
    md += "| joint centre error, mean / max | " + nb::Fmt("%.1f", r.Metric("joint_err_mm_mean")) + " / " +
          nb::Fmt("%.1f", r.Metric("joint_err_mm_max")) + " mm |\n";
    md += "| hinge axis error, mean | " + nb::Fmt("%.2f", r.Metric("hinge_err_deg_mean")) + " deg |\n";
    md += "| surface points labelled as the truth | " + nb::Fmt("%.4f", r.Metric("label_accuracy")) + " |\n";
    md += "| time (turntable and eight exercises) | " + nb::Fmt("%.0f", r.Metric("ms_total") / 1000) + " s |\n\n";
    md += "Per joint:\n\n" + nb::MetricsTable(r, "subject1.joint_err_mm.") + "\n" + nb::MetricsTable(r, "subject1.hinge_err_deg.") + "\n";
    viz::ChartSpec c;
    c.title = "joint centre error, subject1";
    c.x_label = "joint (shoulder l, elbow l, shoulder r, elbow r, hip l, knee l, hip r, knee r)";
    c.y_label = "error (mm)";
    viz::ChartSeries s;
    s.name = "estimated against true centre";
    for (int j = 0; j < body::kNumJoints; ++j) {
      s.x.push_back(j);
      s.y.push_back(r.Metric(std::string("subject1.joint_err_mm.") + body::JointTable(j).name));
    }
    c.series.push_back(s);
    md += nb::Chart(a, "joint_errors", c);
    if (!a.quick) md += "![accuracy against time](images/model_sweep.png)\n\n" + nb::CsvTable(a.out / "model_sweep.csv") + "\n";
    md += "The model folder: `models/" + o.scene.stem().string() + "/subject1/` (open it with `mmt view`).\n";
    nb::WriteReport(a, md);
  });
}
