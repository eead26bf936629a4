// mmt hull: the visual hull (and CSPs) of one frame of a capture.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/core/timer.h"
#include "mmt/core/units.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/text.h"
#include "mmt/hull/coverage.h"
#include "mmt/hull/csp.h"
#include "mmt/hull/hull_io.h"
#include "mmt/viz/display.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"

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
  if (v.size() != 6 || SplitFields(text).size() != 6) throw Error("--volume: '" + text + "' is not six numbers xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  hull::HullVolume vol;
  vol.min = Eigen::Vector3d(v[0], v[1], v[2]);
  vol.max = Eigen::Vector3d(v[3], v[4], v[5]);
  if (!(vol.max.array() > vol.min.array()).all()) throw Error("--volume: max must exceed min on every axis");
  return vol;
}

std::string VolumeText(const hull::HullVolume& v) {
  char b[160];
  std::snprintf(b, sizeof b, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", v.min.x(), v.min.y(), v.min.z(), v.max.x(), v.max.y(), v.max.z());
  return b;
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
  c->add_option("--snapshot-camera", a->snapshot_camera, "the snapshot looks from this camera's side")->check(Bounded(0, 1000))->capture_default_str();
  c->add_flag("--snapshot-colors", a->snapshot_colors, "colour the snapshot's voxels from the images (default: plain, to show the shape)");
  c->add_option("--threads", a->threads, "worker threads (0: all)")->check(Bounded(0, 256))->capture_default_str();
  c->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  c->callback([a] {
    const capture::CaptureFolder cap(a->capture);
    // Every option checked before anything is written.
    if (!a->snapshot.empty()) {
      if (a->snapshot_camera < 0 || a->snapshot_camera >= cap.rig().size()) {
        throw Error("--snapshot-camera: " + std::to_string(a->snapshot_camera) + " is not a camera of the rig (0.." + std::to_string(cap.rig().size() - 1) + ")");
      }
      viz::RequireDisplay();
    }
    Timer t;
    const capture::FrameImages frame = cap.LoadFrame(a->sequence, a->frame, true);
    const double load_ms = t.ElapsedMs();
    std::vector<const Image8*> masks, colors;
    for (const auto& m : frame.mask) masks.push_back(&m);
    for (const auto& im : frame.color) colors.push_back(&im);
    hull::HullOptions o;
    o.voxel_m = ParseLength(a->voxel);
    o.threads = a->threads;
    o.min_views = a->min_views;
    o.max_miss_fraction = a->miss_fraction;
    if (!a->volume.empty()) {
      o.volume = ParseVolume(a->volume);
    } else {
      bool field_of_view = false;
      o.volume = hull::CaptureVolume(cap, o.min_views, &field_of_view);
      if (field_of_view) std::printf("volume: %s (the cameras' common field of view above the floor; capture.json names none)\n", VolumeText(o.volume).c_str());
    }
    hull::HullStats st;
    auto in_frame = [&](const Error& e) { return Error(std::string(e.what()) + " (frame " + std::to_string(a->frame) + " of " + a->sequence + ")"); };
    hull::OccupancyGrid grid;
    try {
      grid = hull::CarveHull(cap.rig().cameras, masks, o, &st);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {
      throw in_frame(e);
    }
    for (const auto& n : st.notes) std::printf("note: %s\n", n.c_str());
    t.Reset();
    hull::SurfaceCloud surface;
    try {
      surface = hull::ExtractSurface(grid, cap.rig().cameras, colors, a->threads, masks);
    } catch (const InputError&) {
      throw;
    } catch (const Error& e) {  // which frame failed
      throw in_frame(e);
    }
    const double surface_ms = t.ElapsedMs();
    hull::WriteSurfacePly(surface, a->out);
    std::printf("hull: %zu voxels (%.4f m^3), %zu on the surface, %.1f ms carving (%lld cells)\n", grid.Count(), grid.Volume(),
                surface.points.size(), st.ms, static_cast<long long>(st.cells_visited));
    Wrote(a->out);
    if (!a->grid.empty()) {
      hull::WriteOccupancy(grid, a->grid);
      Wrote(a->grid);
    }
    hull::CspStats cs;
    if (!a->csp.empty()) {
      hull::CspOptions co;
      co.pixel_stride = a->csp_stride;
      co.threads = a->threads;
      const auto csps = hull::ComputeCsps(cap.rig().cameras, masks, colors, grid, co, &cs);
      hull::WriteCspPly(csps, a->csp);
      std::printf("CSPs: %d from %d boundary pixels, %.1f ms\n", cs.csps, cs.boundary_pixels, cs.ms);
      Wrote(a->csp);
    }
    std::vector<hull::SilhouetteCoverage> cov;
    if (!a->coverage.empty()) {
      std::vector<Image8> labels;
      cov = hull::ReprojectionCoverage(grid, cap.rig().cameras, masks, a->threads, a->coverage_png.empty() ? nullptr : &labels);
      if (!a->coverage_png.empty()) {
        std::vector<std::string> names;
        for (const auto& cam : cap.rig().cameras) names.push_back(cam.name);
        viz::WritePng(viz::CoverageMosaic(frame.color, labels, names), a->coverage_png);
        Wrote(a->coverage_png);
      }
      std::string csv = "camera,silhouette_pixels,covered,coverage,spill_pixels,spill_fraction\n";
      for (const auto& c : cov) {
        char line[256];
        std::snprintf(line, sizeof(line), "%s,%lld,%lld,%.6f,%lld,%.6f\n", c.camera.c_str(), static_cast<long long>(c.silhouette_pixels),
                      static_cast<long long>(c.covered), c.coverage(), static_cast<long long>(c.spill), c.spill_fraction());
        csv += line;
        std::printf("  %-12s silhouette %7lld px, covered %6.2f %%, spill %5.2f %%\n", c.camera.c_str(), static_cast<long long>(c.silhouette_pixels),
                    100 * c.coverage(), 100 * c.spill_fraction());
      }
      WriteFileAtomic(a->coverage, csv);
      Wrote(a->coverage);
    }
    if (!a->snapshot.empty()) {
      const viz::HullView view = viz::BuildHullView(grid, a->snapshot_colors ? &surface : nullptr, cap.rig(), a->snapshot_camera);
      viz::RenderSnapshot(view.scene, view.camera, 900, 700, a->snapshot);
      Wrote(a->snapshot);
    }
    if (!a->json.empty()) {
      BenchReport r;
      r.stage = "hull";
      r.scene = a->capture;
      r.SetConfig("sequence", a->sequence);
      r.SetConfig("frame", static_cast<int64_t>(a->frame));
      r.SetConfig("voxel_m", o.voxel_m);
      r.SetConfig("min_views", static_cast<int64_t>(o.min_views));
      r.SetConfig("miss_fraction", o.max_miss_fraction);
      r.SetConfig("volume", VolumeText(o.volume));
      r.SetMetric("voxels", static_cast<double>(grid.Count()));
      r.SetMetric("volume_m3", grid.Volume());
      r.SetMetric("surface_voxels", static_cast<double>(surface.points.size()));
      double z0 = INFINITY, z1 = -INFINITY;
      for (const auto& p : surface.points) {
        z0 = std::min(z0, static_cast<double>(p.z()));
        z1 = std::max(z1, static_cast<double>(p.z()));
      }
      r.SetMetric("height_m", surface.points.empty() ? NAN : z1 - z0 + o.voxel_m);  // voxel centres: half a voxel each end
      r.SetMetric("cameras_ignored", static_cast<double>(st.cameras_ignored.size()));
      if (!a->csp.empty()) r.SetMetric("csps", cs.csps);
      if (!cov.empty()) {
        double lo = 1, mean = 0, spill = 0;
        int n = 0;
        for (const auto& c : cov) {
          if (c.silhouette_pixels == 0) continue;
          lo = std::min(lo, c.coverage());
          mean += c.coverage();
          spill += c.spill_fraction();
          ++n;
        }
        r.SetMetric("coverage_min", n ? lo : NAN);
        r.SetMetric("coverage_mean", n ? mean / n : NAN);
        r.SetMetric("spill_fraction_mean", n ? spill / n : NAN);
      }
      r.SetTiming("load", load_ms);
      r.SetTiming("hull", st.ms);
      r.SetTiming("surface", surface_ms);
      if (!a->csp.empty()) r.SetTiming("csp", cs.ms);
      WriteJson(r, a->json);
      Wrote(a->json);
    }
  });
}

}  // namespace mmt::cli
