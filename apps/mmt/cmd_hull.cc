// mmt hull: the visual hull (and CSPs) of one frame of a capture (pipeline/hull_job.h does the work).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "mmt/core/error.h"
#include "mmt/core/text.h"
#include "mmt/core/units.h"
#include "mmt/hull/visual_hull.h"
#include "mmt/pipeline/hull_job.h"

namespace mmt::cli {
namespace {

// "xmin,ymin,zmin,xmax,ymax,zmax" in metres.
hull::HullVolume ParseVolume(const std::string& text) {
  std::vector<double> v;
  for (const auto cell : SplitFields(text)) {
    double x;
    if (ParseNumber(cell, &x) != NumberStatus::kOk) break;
    v.push_back(x);
  }
  if (v.size() != 6 || SplitFields(text).size() != 6)
    throw Error("--volume: '" + text + "' is not six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  hull::HullVolume vol;
  vol.min = Eigen::Vector3d(v[0], v[1], v[2]);
  vol.max = Eigen::Vector3d(v[3], v[4], v[5]);
  if (!(vol.max.array() > vol.min.array()).all()) throw Error("--volume: max must exceed min on every axis");
  return vol;
}

}  // namespace

void AddHullCommand(CLI::App& app) {
  struct Args {
    std::string capture, sequence, voxel = "7.8125mm", out, csp, grid, json, volume, coverage, coverage_png, snapshot;
    int frame = 0, threads = 0, csp_stride = 1, snapshot_camera = 0, min_views = hull::HullOptions{}.min_views;
    double miss_fraction = 0;
    bool snapshot_colors = false;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("hull", "Visual hull of one frame: surface voxels (PLY), occupancy grid, CSPs");
  c->add_option("--capture", a->capture, "capture folder")->required();
  c->add_option("--sequence", a->sequence, "sequence")->required();
  c->add_option("--frame", a->frame, "frame")->check(Bounded(0, 10000000))->capture_default_str();
  c->add_option("--voxel", a->voxel, "voxel size, e.g. 5mm")->check(BoundedLength(0.0005, 0.5))->capture_default_str();
  c->add_option("--out", a->out, "surface voxels with colour and normals (PLY)")->required();
  c->add_option("--grid", a->grid, "also write the occupancy grid (.occ)");
  c->add_option("--csp", a->csp, "also compute Colored Surface Points and write them (PLY)");
  c->add_option("--csp-stride", a->csp_stride, "every n-th silhouette boundary pixel")->check(Bounded(1, 1000))->capture_default_str();
  c->add_option("--volume", a->volume,
                "box to carve, metres: xmin,ymin,zmin,xmax,ymax,zmax (default: capture.json's volume, else the part of the cameras' "
                "common field of view above the floor that --min-views of them see)");
  c->add_option("--min-views", a->min_views, "a voxel fewer cameras than this see is empty")->check(Bounded(1, 1000))->capture_default_str();
  c->add_option("--miss-fraction", a->miss_fraction,
                "a voxel may lie outside this share of the silhouettes (rounded down) and stay: 0.25 of 4 cameras forgives one bad mask")
      ->check(Bounded(0, 0.99))
      ->capture_default_str();
  c->add_option("--coverage", a->coverage, "reproject the hull into every view and write how much of each silhouette it covers (CSV)");
  auto* coverage = c->get_option("--coverage");
  c->add_option("--coverage-png", a->coverage_png, "with --coverage: every view with the reprojected hull over it (PNG mosaic)")->needs(coverage);
  c->add_option("--snapshot", a->snapshot, "render the hull headless to this PNG (needs xvfb-run -a)");
  c->add_option("--snapshot-camera", a->snapshot_camera, "the snapshot looks from this camera's side")
      ->check(Bounded(0, 1000))
      ->capture_default_str();
  c->add_flag("--snapshot-colors", a->snapshot_colors, "colour the snapshot's voxels from the images (default: plain, to show the shape)");
  c->add_option("--threads", a->threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  c->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  c->callback([a] {
    pipeline::HullJobOptions o;
    o.capture = a->capture;
    o.sequence = a->sequence;
    o.frame = a->frame;
    o.hull.voxel_m = ParseLength(a->voxel);
    o.hull.threads = a->threads;
    o.hull.min_views = a->min_views;
    o.hull.max_miss_fraction = a->miss_fraction;
    if (!a->volume.empty()) o.volume = ParseVolume(a->volume);
    o.out = a->out;
    o.grid = a->grid;
    o.csp = a->csp;
    o.csp_stride = a->csp_stride;
    o.coverage = a->coverage;
    o.coverage_png = a->coverage_png;
    o.snapshot = a->snapshot;
    o.snapshot_camera = a->snapshot_camera;
    o.snapshot_colors = a->snapshot_colors;
    o.json = a->json;
    o.on_written = [](const std::filesystem::path& p) { Wrote(p.string()); };
    pipeline::RunHullJob(o);
  });
}

}  // namespace mmt::cli
