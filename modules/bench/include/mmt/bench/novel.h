#pragma once
// `mmt bench novel`: leave-one-camera-out novel views of a capture (pipeline/novel_view.h).

#include <filesystem>
#include <string>

#include "mmt/core/report.h"
#include "mmt/pipeline/novel_view.h"

namespace mmt::bench {

struct BenchNovelOptions {
  std::filesystem::path capture;
  std::string sequence;  // default: the capture's first
  int frame = 0;
  pipeline::NovelViewOptions view;
  std::filesystem::path figure;  // every camera's tile in one PNG; empty: none
};

// Leave-one-camera-out over every camera of the rig: each camera rendered from the others (their
// hull, their images) and compared with its real image inside its silhouette. Metrics: psnr_db,
// ssim, psnr_mesh_db, ssim_mesh, coverage, psnr_covered_db, each per camera (<key>.<camera>) and as the mean over
// the cameras whose silhouette is not empty (cameras_scored); faces (median of the meshes).
// Timings: hull, mesh, render, textured (medians per camera). Needs at least three cameras.
BenchReport BenchNovel(const BenchNovelOptions& options);

}  // namespace mmt::bench
