#pragma once
// `mmt bench render`: image-based rendering against the synthetic world's exact image of the
// subject in the target pose from the same camera (docs/rendering.md): the paper's weights at
// n = 1, 5, 9, ULR's, both baselines of figure 5, the estimated model; the fast renderer timed per
// step and against the straightforward reference in the same run; figure 5 as an image grid.

#include <filesystem>
#include <string>

#include "mmt/core/image.h"
#include "mmt/core/report.h"
#include "mmt/ibr/superres.h"

namespace mmt::bench {

struct BenchRenderOptions {
  std::filesystem::path scene;  // default: datasets_synthetic/scenes/paper.yaml
  std::string subject;  // default: the scene's first
  std::string motion = "kungfu";  // a sequence of the scene whose motion the subject performs
  int frames = 4;  // target frames spread over the motion
  int source_frames = 30;  // J (x 8 cameras)
  std::filesystem::path cache = "runs/cache";
  std::filesystem::path model_dir = "runs/bench_model";  // estimated models, <dir>/<scene>/<subject> (skipped when missing)
  std::filesystem::path figure_dir;  // figure 5 grid and table (docs/); empty: none
  int threads = 0;
  // The super-resolved albedo beside the paper's blend (psnr_superres_db; its psf_sigma_px is the
  // scene's sensor's, its threads these).
  bool superres = true;
  ibr::SuperResOptions superres_options;
};

// Metrics (mean over target frames and the two viewpoints, a rig camera and a novel one between
// two rig cameras; PSNR and SSIM inside the true body mask): psnr_db and ssim (true mesh and
// motion, n = 5), psnr_db_interior (the same inside the mask eroded by 2 pixels),
// psnr_db_supersampled and ms_per_frame_supersampled (RenderOptions::supersample), psnr_n1_db, psnr_n9_db, psnr_ulr_db, psnr_voxel_db, psnr_mesh_db
// (figure 5's baselines), psnr_db_estimated (the estimated model and its motion tracked by mmt track's default strategy;
// psnr_db_estimated_true_motion with the true motion), hole_fraction (body pixels no source saw, before filling), ms_per_frame and ms_step1..4
// (medians), reference_ms_per_frame, reference_speedup, reference_max_diff (grey levels between the two renderers' images); psnr_truth_sampling_db
// (the true images against the same views converged: the scene's camera at 256 samples a pixel, the pixel's box alone for the point-sample camera)
// and psnr_db_vs_integral (n = 5 against those); psnr_superres_db (ibr::SuperResTexture from the same sources, the true mesh and motion;
// psnr_superres_db.<part> per body part) with ms_superres_setup / ms_superres_solve (once a subject), ms_per_frame_superres (its render with the
// blend it falls back on; _texture: the texture's render alone), superres_texels, superres_observed_fraction, superres_fallback_fraction (body pixels
// that took the blend), superres_rms_start / _end (the solve's residual, grey levels), and psnr_superres_db_estimated on the estimated pipeline.
BenchReport BenchRender(const BenchRenderOptions& options);

// SSIM (Wang et al. 2004: 11 x 11 Gaussian window, sigma 1.5) of two RGB images, averaged over
// the channels and the pixels where `mask` is set.

}  // namespace mmt::bench
