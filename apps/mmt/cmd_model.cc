// mmt model turntable: shape from silhouette across time on the turntable.

#include <cstdio>
#include <memory>

#include "commands.h"
#include "mmt/core/report.h"
#include "mmt/core/units.h"
#include "mmt/model/turntable.h"

namespace mmt::cli {

void AddModelCommands(CLI::App& app) {
  auto* model = app.add_subcommand("model", "Kinematic model acquisition: turntable shape (and later joints)");
  model->require_subcommand(1);
  struct Args {
    model::TurntableOptions options;
    std::string capture, out, voxel = "7.8125mm", refined = "5mm", json;
    bool no_loop = false;
  };
  auto a = std::make_shared<Args>();
  auto* tt = model->add_subcommand("turntable", "Recover the turntable's motion (SFSAT) and carve the refined hull");
  tt->add_option("--capture", a->capture, "capture folder")->required();
  tt->add_option("--out", a->out, "model folder (writes <out>/turntable/)")->required();
  tt->add_option("--sequence", a->options.sequence, "turntable sequence")->capture_default_str();
  tt->add_option("--strategy", a->options.strategy, "alignment strategy: icp_point, icp_plane, silhouette, csp, gicp")->capture_default_str();
  tt->add_option("--voxel", a->voxel, "per-frame hull voxel")->capture_default_str();
  tt->add_option("--refined-voxel", a->refined, "refined hull voxel")->capture_default_str();
  tt->add_option("--frames", a->options.frames, "use the first N frames (0: all)")->capture_default_str();
  tt->add_option("--refined-miss-fraction", a->options.refined_miss_fraction,
                 "the refined hull keeps voxels outside at most this share of the J x K silhouettes (0: strict; ~0.02 against "
                 "silhouette and calibration errors)")->capture_default_str();
  tt->add_flag("--no-loop-closure", a->no_loop, "the sequence is not a full revolution");
  tt->add_option("--threads", a->options.threads, "worker threads (0: all)")->capture_default_str();
  tt->add_option("--json", a->json, "write {stage, scene, config, metrics, timings_ms} to this file");
  tt->callback([a] {
    model::TurntableOptions o = a->options;
    o.observe.hull.voxel_m = ParseLength(a->voxel);
    o.refined_voxel_m = ParseLength(a->refined);
    o.loop_closure = !a->no_loop;
    const capture::CaptureFolder cap(a->capture);
    const model::TurntableResult r = model::BuildTurntableModel(cap, o);
    model::WriteTurntableModel(r, o, a->out);
    int ambiguous = 0;
    for (const auto& s : r.pair_summaries) ambiguous += s.ambiguous;
    std::printf("turntable: %d frames, %zu pairs aligned with %s; loop drift %.3f deg / %.2f mm before closure; refined hull %zu voxels "
                "(%.4f m^3); %d ambiguous pairs\n",
                r.frames, r.pair_motions.size(), o.strategy.c_str(), r.loop_drift_deg, r.loop_drift_mm, r.refined.Count(), r.refined.Volume(),
                ambiguous);
    Wrote((std::filesystem::path(a->out) / "turntable").string());
    if (!a->json.empty()) {
      BenchReport rep;
      rep.stage = "model_turntable";
      rep.scene = a->capture;
      rep.SetConfig("strategy", o.strategy);
      rep.SetConfig("voxel_m", o.observe.hull.voxel_m);
      rep.SetConfig("refined_voxel_m", o.refined_voxel_m);
      rep.SetConfig("refined_miss_fraction", o.refined_miss_fraction);
      rep.SetMetric("frames", r.frames);
      rep.SetMetric("loop_drift_deg", r.loop_drift_deg);
      rep.SetMetric("loop_drift_mm", r.loop_drift_mm);
      rep.SetMetric("refined_volume_m3", r.refined.Volume());
      rep.SetMetric("ambiguous_pairs", ambiguous);
      for (const auto& [k, v] : r.timings_ms) rep.SetTiming(k, v);
      WriteJson(rep, a->json);
      Wrote(a->json);
    }
  });
}

}  // namespace mmt::cli
