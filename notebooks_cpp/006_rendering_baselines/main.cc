// 006 - Image-based rendering against the baselines (the paper's figure 5).
//
// The paper renders a subject in a new pose from the turntable images themselves: per target
// pixel, (1) the item buffer gives the mesh face and the point on it, (2) the point is carried to
// the reference frame by the part's motion (barycentric stretch compensation) and from there to
// every source frame, (3) projected into all J x K source images where a depth map says it is
// visible, and (4) the n best views by viewing angle (weights 1 / (1 - cos theta)) are averaged.
// Against it: (a) the coloured voxel model rendered directly and (b) the mesh texture-mapped from
// the reference frame alone, and Unstructured Lumigraph Rendering's blending as another weighting.
// The synthetic world renders the exact image of the subject in the same pose from the same
// camera, so every variant is measured inside the true body mask (PSNR, SSIM).
//
// It runs `bench::BenchRender` (`mmt bench render`), which also draws figure 5 here:
// images/render_fig5.png (truth, voxels, textured mesh, n = 1, 5, 9, face enlarged) and
// render_fig5.csv.
//
// Usage: notebook_006_rendering_baselines --out DIR [--quick]

#include "../common/notebook.h"
#include "mmt/bench/render.h"

using namespace mmt;

int main(int argc, char** argv) {
  return nb::Main(argc, argv, "runs/notebooks/006_rendering_baselines", [](const nb::Args& a) {
    bench::BenchRenderOptions o;
    o.scene = nb::Scene(a.quick ? "quick" : "paper");
    o.frames = a.quick ? 2 : 4;
    o.source_frames = a.quick ? 6 : 30;
    o.figure_dir = a.out;
    o.model_dir = a.out / "no_estimated_model";  // the true mesh and motion only
    const BenchReport r = bench::BenchRender(o);
    std::string md = "# 006 Image-based rendering against the baselines (figure 5)\n\n";
    md += "Scene `" + o.scene.string() + "`, subject1 doing kung fu from its turntable images (" + std::to_string(o.source_frames) +
          " frames x the rig's cameras), true mesh and motion, from rig camera 0 and a novel viewpoint.\n\n";
    md += "![figure 5](images/render_fig5.png)\n\n";
    md += "| rendering | PSNR | SSIM |\n|---|---|---|\n";
    const char* rows[][3] = {{"(a) coloured voxels", "psnr_voxel_db", "ssim_voxel"},
                             {"(b) texture-mapped mesh", "psnr_mesh_db", "ssim_mesh"},
                             {"paper, n = 1", "psnr_n1_db", "ssim_n1"},
                             {"paper, n = 5", "psnr_db", "ssim"},
                             {"paper, n = 9", "psnr_n9_db", "ssim_n9"},
                             {"ULR blending, n = 5", "psnr_ulr_db", "ssim_ulr"}};
    for (const auto& row : rows)
      md += std::string("| ") + row[0] + " | " + nb::Fmt("%.2f", r.Metric(row[1])) + " dB | " + nb::Fmt("%.3f", r.Metric(row[2])) + " |\n";
    md += "\nTime a frame: " + nb::Fmt("%.1f", r.Metric("ms_per_frame")) + " ms (steps " + nb::Fmt("%.1f", r.Metric("ms_step1")) + " / " +
          nb::Fmt("%.1f", r.Metric("ms_step2")) + " / " + nb::Fmt("%.1f", r.Metric("ms_step3")) + " / " + nb::Fmt("%.1f", r.Metric("ms_step4")) +
          "); the straightforward per-pixel reference " + nb::Fmt("%.0f", r.Metric("reference_ms_per_frame")) + " ms, largest difference " +
          nb::Fmt("%.0f", r.Metric("reference_max_diff")) + " grey levels.\n\n";
    md += "The ceiling: the true images (4 samples a pixel) against the same views' pixel integral (64 samples) score " +
          nb::Fmt("%.2f", r.Metric("psnr_truth_sampling_db")) + " dB.\n\nFigure 5's table:\n\n" + nb::CsvTable(a.out / "render_fig5.csv") + "\n";
    nb::WriteReport(a, md);
  });
}
