#pragma once
// `mmt hull`: the visual hull of one frame of a capture: its surface voxels (PLY, coloured, with
// normals), and when asked the occupancy grid, the Colored Surface Points, each view's
// reprojection coverage (CSV, and a mosaic), a headless snapshot and the report
// ({stage: hull, scene, config, metrics, timings_ms}). Options are checked before anything is
// written; a frame whose hull fails is named in the error.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "mmt/core/report.h"
#include "mmt/hull/visual_hull.h"

namespace mmt::pipeline {

struct HullJobOptions {
  std::filesystem::path capture;
  std::string sequence;
  int frame = 0;
  // voxel_m, min_views, max_miss_fraction, threads; the volume when `volume` is set, else the
  // capture's (capture.json's, or the cameras' common field of view above the floor).
  hull::HullOptions hull;
  std::optional<hull::HullVolume> volume;
  std::filesystem::path out;  // surface voxels (required)
  std::filesystem::path grid;  // occupancy grid (.occ); empty: none
  std::filesystem::path csp;  // CSPs (PLY); empty: none
  int csp_stride = 1;  // every n-th silhouette boundary pixel
  std::filesystem::path coverage;  // per-view coverage (CSV); empty: none
  std::filesystem::path coverage_png;  // with coverage: the views with the hull over them
  std::filesystem::path snapshot;  // a headless render of the hull (needs an X display)
  int snapshot_camera = 0;  // the snapshot looks from this camera's side
  bool snapshot_colors = false;  // colour its voxels from the images
  std::filesystem::path json;  // the report; empty: none
  std::function<void(const std::filesystem::path&)> on_written;  // called as each file is written
};

// The report's metrics: voxels, volume_m3, surface_voxels, height_m, cameras_ignored, csps (with
// a CSP file), coverage_min, coverage_mean, spill_fraction_mean (with a coverage file); timings
// load, hull, surface, csp.
BenchReport RunHullJob(const HullJobOptions& options);

// "xmin,ymin,zmin,xmax,ymax,zmax" in metres, four decimals.
std::string VolumeText(const hull::HullVolume& volume);

}  // namespace mmt::pipeline
