#pragma once
// Novel views of one frame of a capture: the paper's rendering without a motion (docs/rendering.md,
// "Novel views of a capture"). The frame's visual hull is carved from the source cameras'
// silhouettes, meshed by the mesh module (iso-surface, CGAL remeshing), and rendered from a virtual
// camera by the ibr module with the paper's view-dependent weights over the source cameras that
// see each point; the textured-mesh baseline (each face from its most frontal camera) beside it.
// `mmt render --capture` renders one view; `mmt bench novel` leaves each camera out in turn and
// compares the render with that camera's real image inside its silhouette.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "mmt/capture/capture_folder.h"
#include "mmt/core/report.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/ibr/render.h"
#include "mmt/mesh/surface.h"

namespace mmt::pipeline {

struct NovelViewOptions {
  double voxel_m = 0;  // the hull's voxel; 0: the carving volume's longest side / 200
  int min_views = hull::HullOptions{}.min_views;
  double miss_fraction = 0;  // hull::HullOptions::max_miss_fraction
  double target_edge_voxels = 1.25;  // the mesh's remeshing edge, in voxels
  double depth_tolerance_voxels = 2.0;  // the renderer's visibility tolerance, in voxels
  ibr::RenderOptions render;  // n, weighting, hole filling; no floor shadow is drawn
  int threads = 0;  // 0: every core

  // Throws mmt::Error naming the first setting out of its range.
  void Check() const;
};

struct NovelView {
  ibr::RenderedFrame blended;  // the paper's weights (or ULR's, by options.render.weighting)
  ibr::RenderedFrame textured;  // baseline (b) of the paper's figure 5
  raster::TriangleMesh mesh;  // the hull's surface, world coordinates
  double voxel_m = 0;
  int64_t voxels = 0;
  mesh::SurfaceReport surface;
  std::vector<std::string> notes;  // the carving's (e.g. a camera with an empty silhouette, ignored)
  double ms_hull = 0, ms_mesh = 0, ms_setup = 0, ms_render = 0, ms_textured = 0;
  // Share of the blended view's body pixels no source saw (before filling).
  double HoleFraction() const { return blended.body_pixels ? static_cast<double>(blended.hole_pixels) / blended.body_pixels : 0.0; }
};

// The voxel `options` asks for in `volume` (NovelViewOptions::voxel_m, or its default).
double NovelVoxel(const hull::HullVolume& volume, const NovelViewOptions& options);

// Renders `target` from cameras `sources` (indices into `rig`) of one frame: their silhouettes
// carve the hull in `volume`, their colour images texture it. Throws Error when fewer than two
// sources are given, an index is outside the rig, or the hull is empty.
NovelView RenderNovelView(const capture::Rig& rig, const capture::FrameImages& frame, const std::vector<int>& sources, const capture::Camera& target,
                          const hull::HullVolume& volume, const NovelViewOptions& options);

// A render against the real image of the same camera, inside its silhouette (0 / 255): PSNR and
// SSIM of the blended view and of the textured baseline, and the share of the silhouette the
// rendered hull covers (pixels it misses keep the render's background and count as errors).
// psnr_covered_db: the blended view's PSNR where the rendered hull covers the silhouette, which
// tells the colours' error from the hull's.
struct NovelScore {
  double psnr_db = 0, ssim = 0, psnr_mesh_db = 0, ssim_mesh = 0, coverage = 0, psnr_covered_db = 0;
  int64_t silhouette_pixels = 0;  // 0: nothing to compare (the other figures are then 0)
};
NovelScore ScoreNovelView(const NovelView& view, const Image8& real, const Image8& silhouette);

// Real image | blended | textured, each cropped to the silhouette's and the render's box (with a
// margin) and scaled to `height` pixels, labelled: one tile of a figure, RGB.
Image8 NovelTile(const NovelView& view, const Image8* real, const Image8* silhouette, const std::string& label, int height = 200);

// `mmt render --capture`: one frame of a capture seen from `camera` (rig:K, or a rig YAML file:
// its first camera) with every camera as a source, or from the camera named `leave_out` with the
// others only, compared with its real image. Writes into `out`: render.png (the paper's weights),
// textured.png (the baseline), compare.png (real | paper | textured, or paper | textured), mesh.ply
// (the hull's surface) and novel.json ({stage, scene, config, metrics, timings_ms}; with
// leave_out: psnr_db, ssim, psnr_mesh_db, ssim_mesh, coverage). Every option is checked, and the
// camera found, before anything is written.
struct NovelRenderOptions {
  std::filesystem::path capture;
  std::string sequence;  // default: the capture's first
  int frame = 0;
  std::string camera;  // exactly one of camera and leave_out
  std::string leave_out;
  NovelViewOptions view;
  std::filesystem::path out;
};
struct NovelRenderResult {
  NovelView view;
  std::string camera;  // the rendered camera's name
  int sources = 0;
  bool scored = false;  // leave_out with a silhouette that is not empty
  NovelScore score;
  std::vector<std::filesystem::path> written;
};
NovelRenderResult RunNovelRender(const NovelRenderOptions& options);

// A novel view's settings and scores into a report (mmt render --capture, bench novel): settings
// voxel_m, min_views, miss_fraction, target_edge_voxels, n, weighting, antialias_edges,
// psf_sigma_px, avoid_source_edges; metrics psnr_db, ssim, psnr_mesh_db, ssim_mesh, coverage,
// psnr_covered_db, each with `suffix`.
void AddNovelViewConfig(const NovelViewOptions& options, double voxel_m, BenchReport* report);
void AddNovelScore(const NovelScore& score, const std::string& suffix, BenchReport* report);

}  // namespace mmt::pipeline
