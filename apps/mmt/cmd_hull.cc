// mmt hull: the visual hull (and CSPs) of one frame of a capture.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/error.h"
#include "mmt/core/report.h"
#include "mmt/core/timer.h"
#include "mmt/core/units.h"
#include "mmt/hull/csp.h"
#include "mmt/hull/hull_io.h"

namespace mmt::cli {

void AddHullCommand(CLI::App& app) {
  struct Args {
    std::string capture, sequence, voxel = "7.8125mm", out, csp, grid, json;
    int frame = 0, threads = 0, csp_stride = 1;
  };
  auto a = std::make_shared<Args>();
  auto* c = app.add_subcommand("hull", "Visual hull of one frame: surface voxels (PLY), occupancy grid, CSPs");
  c->add_option("--capture", a->capture, "capture folder")->required();
  c->add_option("--sequence", a->sequence, "sequence")->required();
  c->add_option("--frame", a->frame, "frame")->capture_default_str();
  c->add_option("--voxel", a->voxel, "voxel size, e.g. 5mm")->capture_default_str();
  c->add_option("--out", a->out, "surface voxels with colour and normals (PLY)")->required();
  c->add_option("--grid", a->grid, "also write the occupancy grid (.occ)");
  c->add_option("--csp", a->csp, "also compute Colored Surface Points and write them (PLY)");
  c->add_option("--csp-stride", a->csp_stride, "every n-th silhouette boundary pixel")->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads (0: all)")->capture_default_str();
  c->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  c->callback([a] {
    const capture::CaptureFolder cap(a->capture);
    Timer t;
    const capture::FrameImages frame = cap.LoadFrame(a->sequence, a->frame, true);
    const double load_ms = t.ElapsedMs();
    std::vector<const Image8*> masks, colors;
    for (const auto& m : frame.mask) masks.push_back(&m);
    for (const auto& im : frame.color) colors.push_back(&im);
    hull::HullOptions o;
    o.voxel_m = ParseLength(a->voxel);
    o.threads = a->threads;
    hull::HullStats st;
    const hull::OccupancyGrid grid = hull::CarveHull(cap.rig().cameras, masks, o, &st);
    for (const auto& n : st.notes) std::printf("note: %s\n", n.c_str());
    t.Reset();
    const hull::SurfaceCloud surface = hull::ExtractSurface(grid, cap.rig().cameras, colors, a->threads, masks);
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
    if (!a->json.empty()) {
      BenchReport r;
      r.stage = "hull";
      r.scene = a->capture;
      r.SetConfig("sequence", a->sequence);
      r.SetConfig("frame", static_cast<int64_t>(a->frame));
      r.SetConfig("voxel_m", o.voxel_m);
      r.SetMetric("voxels", static_cast<double>(grid.Count()));
      r.SetMetric("volume_m3", grid.Volume());
      r.SetMetric("surface_voxels", static_cast<double>(surface.points.size()));
      r.SetMetric("cameras_ignored", static_cast<double>(st.cameras_ignored.size()));
      if (!a->csp.empty()) r.SetMetric("csps", cs.csps);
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
