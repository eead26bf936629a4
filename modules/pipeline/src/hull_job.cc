#include "mmt/pipeline/hull_job.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mmt/capture/capture_folder.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/timer.h"
#include "mmt/hull/coverage.h"
#include "mmt/hull/csp.h"
#include "mmt/hull/hull_io.h"
#include "mmt/viz/display.h"
#include "mmt/viz/hull_view.h"
#include "mmt/viz/offscreen.h"

namespace mmt::pipeline {

std::string VolumeText(const hull::HullVolume& v) {
  char b[160];
  std::snprintf(b, sizeof b, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f", v.min.x(), v.min.y(), v.min.z(), v.max.x(), v.max.y(), v.max.z());
  return b;
}

namespace {

// The per-view coverage as CSV, each view's line also on stdout.
std::string CoverageCsv(const std::vector<hull::SilhouetteCoverage>& cov) {
  std::string csv = "camera,silhouette_pixels,covered,coverage,spill_pixels,spill_fraction\n";
  for (const auto& c : cov) {
    char line[256];
    std::snprintf(line, sizeof(line), "%s,%lld,%lld,%.6f,%lld,%.6f\n", c.camera.c_str(), static_cast<long long>(c.silhouette_pixels),
                  static_cast<long long>(c.covered), c.coverage(), static_cast<long long>(c.spill), c.spill_fraction());
    csv += line;
    std::printf("  %-12s silhouette %7lld px, covered %6.2f %%, spill %5.2f %%\n", c.camera.c_str(), static_cast<long long>(c.silhouette_pixels),
                100 * c.coverage(), 100 * c.spill_fraction());
  }
  return csv;
}

}  // namespace

BenchReport RunHullJob(const HullJobOptions& a) {
  auto wrote = [&](const std::filesystem::path& p) {
    if (a.on_written) a.on_written(p);
  };
  const capture::CaptureFolder cap(a.capture);
  // Every option checked before anything is written.
  if (!a.snapshot.empty()) {
    if (a.snapshot_camera < 0 || a.snapshot_camera >= cap.rig().size()) {
      throw Error("--snapshot-camera: " + std::to_string(a.snapshot_camera) + " is not a camera of the rig (0.." +
                  std::to_string(cap.rig().size() - 1) + ")");
    }
    viz::RequireDisplay();
  }
  Timer t;
  const capture::FrameImages frame = cap.LoadFrame(a.sequence, a.frame, true);
  const double load_ms = t.ElapsedMs();
  std::vector<const Image8*> masks, colors;
  for (const auto& m : frame.mask) masks.push_back(&m);
  for (const auto& im : frame.color) colors.push_back(&im);
  hull::HullOptions o = a.hull;
  if (a.volume) {
    o.volume = *a.volume;
  } else {
    bool field_of_view = false;
    o.volume = hull::CaptureVolume(cap, o.min_views, &field_of_view);
    if (field_of_view)
      std::printf("volume: %s (the cameras' common field of view above the floor; capture.json names none)\n", VolumeText(o.volume).c_str());
  }
  hull::HullStats st;
  auto in_frame = [&](const Error& e) { return Error(std::string(e.what()) + " (frame " + std::to_string(a.frame) + " of " + a.sequence + ")"); };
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
    surface = hull::ExtractSurface(grid, cap.rig().cameras, colors, o.threads, masks);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {  // which frame failed
    throw in_frame(e);
  }
  const double surface_ms = t.ElapsedMs();
  hull::WriteSurfacePly(surface, a.out);
  std::printf("hull: %zu voxels (%.4f m^3), %zu on the surface, %.1f ms carving (%lld cells)\n", grid.Count(), grid.Volume(), surface.points.size(),
              st.ms, static_cast<long long>(st.cells_visited));
  wrote(a.out);
  if (!a.grid.empty()) {
    hull::WriteOccupancy(grid, a.grid);
    wrote(a.grid);
  }
  hull::CspStats cs;
  if (!a.csp.empty()) {
    hull::CspOptions co;
    co.pixel_stride = a.csp_stride;
    co.threads = o.threads;
    const auto csps = hull::ComputeCsps(cap.rig().cameras, masks, colors, grid, co, &cs);
    hull::WriteCspPly(csps, a.csp);
    std::printf("CSPs: %d from %d boundary pixels, %.1f ms\n", cs.csps, cs.boundary_pixels, cs.ms);
    wrote(a.csp);
  }
  std::vector<hull::SilhouetteCoverage> cov;
  if (!a.coverage.empty()) {
    std::vector<Image8> labels;
    cov = hull::ReprojectionCoverage(grid, cap.rig().cameras, masks, o.threads, a.coverage_png.empty() ? nullptr : &labels);
    if (!a.coverage_png.empty()) {
      std::vector<std::string> names;
      for (const auto& cam : cap.rig().cameras) names.push_back(cam.name);
      viz::WritePng(viz::CoverageMosaic(frame.color, labels, names), a.coverage_png);
      wrote(a.coverage_png);
    }
    WriteFileAtomic(a.coverage, CoverageCsv(cov));
    wrote(a.coverage);
  }
  if (!a.snapshot.empty()) {
    const viz::HullView view = viz::BuildHullView(grid, a.snapshot_colors ? &surface : nullptr, cap.rig(), a.snapshot_camera);
    viz::RenderSnapshot(view.scene, view.camera, 900, 700, a.snapshot);
    wrote(a.snapshot);
  }

  BenchReport r;
  r.stage = "hull";
  r.scene = a.capture.string();
  r.SetConfig("sequence", a.sequence);
  r.SetConfig("frame", static_cast<int64_t>(a.frame));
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
  if (!a.csp.empty()) r.SetMetric("csps", cs.csps);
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
  if (!a.csp.empty()) r.SetTiming("csp", cs.ms);
  if (!a.json.empty()) {
    WriteJson(r, a.json);
    wrote(a.json);
  }
  return r;
}

}  // namespace mmt::pipeline
