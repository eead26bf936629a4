// 007 - Motion transfer (the paper's figure 6) and its first artefact, foot skate.
//
// Subject 1 performs subject 2's throw: subject 2's joint angles are played on subject 1's bones
// and rendered from subject 1's own turntable images. The paper played the captured angles as
// they were, so feet slide: a planted foot of the performer travels on the floor when the bones
// that carry it have other lengths. This notebook measures the skate (mm of planted-foot travel per
// second of contact, contacts found on the performer's own bones), then retargets the motion so
// planted feet stay planted (leg inverse kinematics per frame, corrections faded in and out), and
// renders the retargeted motion beside the performer's images.
//
// With the synthetic world's true models and motion (`--truth`), so the transfer alone is on
// show; `mmt demo` runs the same with estimated models and tracked motions. It runs
// `pipeline::RunTransfer` (`mmt transfer`) into transfer/.
//
// Usage: notebook_007_motion_transfer --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/capture/layout.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/pipeline/transfer.h"
#include "mmt/synth/scene.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/007_motion_transfer", [](const nb::Args& a) {
    const synth::Scene scene = synth::LoadScene(nb::Scene("paper"));
    const auto target = pipeline::SyntheticCapture(scene, "subject1", {"turntable"}, "runs/cache", 0, false);
    const auto performer = pipeline::SyntheticCapture(scene, "subject2", {"throw"}, "runs/cache", 0, false);
    pipeline::TransferOptions o;
    o.truth = true;
    o.capture = target;
    o.sequence = "turntable";
    o.motion = capture::TruthDir(performer) / "throw" / "motion.bvh";
    o.performer_model = capture::TruthDir(performer);
    o.performance = performer;
    o.performance_sequence = "throw";
    o.cameras = a.quick ? std::vector<std::string>{"rig:0"} : std::vector<std::string>{"rig:0", "orbit"};
    o.source_frames = a.quick ? 10 : 30;
    o.max_frames = a.quick ? 24 : 0;
    o.out = a.out / "transfer";
    const pipeline::TransferResult t = pipeline::RunTransfer(o);
    const BenchReport& r = t.report;
    std::string md = "# 007 Motion transfer (figure 6) and foot skate\n\n";
    md += "Subject 1 (scene `paper`, true mesh and turntable poses) performing subject 2's throw (its true motion), " +
          std::to_string(static_cast<int>(r.Metric("frames"))) + " frames, " + std::to_string(o.source_frames) + " source frames x 8 cameras.\n\n";
    md += "![performer (top) and subject 1](transfer/figure6.png)\n\n";
    md += "| figure | value |\n|---|---|\n";
    md += "| planted time (both feet) | " + nb::Fmt("%.2f", r.Metric("planted_s")) + " s |\n";
    md += "| foot skate as captured (the paper's transfer) | " + nb::Fmt("%.1f", r.Metric("foot_skate_mm_s")) + " mm/s |\n";
    md += "| foot skate retargeted | " + nb::Fmt("%.1f", r.Metric("foot_skate_mm_s_retargeted")) + " mm/s (ratio " +
          nb::Fmt("%.3f", r.Metric("foot_skate_ratio")) + ") |\n";
    md += "| largest planted heel/toe distance from its target after the solve | " + nb::Fmt("%.2f", r.Metric("plant_residual_mm_max")) + " mm |\n";
    md += "| PSNR / SSIM against the exact images, rig camera 0 | " + nb::Fmt("%.2f", r.Metric("psnr_db.rig0")) + " dB / " +
          nb::Fmt("%.3f", r.Metric("ssim.rig0")) + " |\n";
    if (!a.quick)
      md += "| PSNR / SSIM, the orbiting camera | " + nb::Fmt("%.2f", r.Metric("psnr_db.orbit")) + " dB / " +
            nb::Fmt("%.3f", r.Metric("ssim.orbit")) + " |\n";
    md += "\n![planted-foot travel before and after](transfer/skate.png)\n\nVideos: `transfer/transfer_rig0.mp4`" +
          std::string(a.quick ? "" : ", `transfer/transfer_orbit.mp4`") + " (performer | rendering); per frame `transfer/contacts.csv`.\n";
    nb::WriteReport(a, md);
  });
}
