#include "mmt/bench/align.h"

#include <cstdio>
#include <memory>
#include <sstream>

#include "mmt/align/strategy.h"
#include "mmt/capture/capture_folder.h"
#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/progress.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"
#include "mmt/eval/turntable_eval.h"
#include "mmt/pipeline/synthetic_capture.h"
#include "mmt/synth/synthesize.h"

namespace mmt::bench {
namespace fs = std::filesystem;

BenchReport BenchAlign(const BenchAlignOptions& o) {
  if (o.pairs < 1) throw Error("bench align: pairs must be at least 1");
  const fs::path scene_path = o.scene.empty() ? synth::DefaultScenePath("paper") : o.scene;
  const synth::Scene scene = synth::LoadScene(scene_path);
  const std::string seq = pipeline::TurntableSequences(scene).front();
  const std::string subject =
      pipeline::ChooseSubjects(scene, o.subject.empty() ? std::vector<std::string>{} : std::vector<std::string>{o.subject}).front();
  std::vector<std::string> names = o.strategies;
  if (names.empty()) {
    for (const auto& [n, d] : align::ListStrategies()) names.push_back(n);
  }
  std::vector<std::unique_ptr<align::Strategy>> strategies;
  for (const auto& n : names) strategies.push_back(align::MakeStrategy(n));

  const capture::CaptureFolder cap(pipeline::SyntheticCapture(scene, subject, {seq}, o.cache, o.threads, o.progress));
  const std::vector<Rigid3d> truth = eval::TrueTurntablePoses(cap, seq);
  const int frames = std::min<int>(o.pairs + 1, static_cast<int>(truth.size()));
  if (frames < 2) throw Error("bench align: the turntable sequence has fewer than two frames");
  const int pairs = frames - 1;

  // Every frame observed once (hull, surface, CSPs, distance transforms); the strategies share them.
  align::ObserveOptions oo;
  oo.hull.threads = o.threads;
  oo.csp.threads = o.threads;
  std::vector<align::FrameObservation> obs;
  {
    Progress progress("bench align: observing", frames, nullptr);
    for (int f = 0; f < frames; ++f) {
      obs.push_back(align::Observe(cap.rig().cameras, cap.LoadFrame(seq, f, true), oo));
      if (o.progress) progress.Advance();
    }
  }
  const Eigen::Vector3d centre = hull::SurfaceCentroid(obs[0].surface);

  align::AlignOptions ao;
  ao.threads = o.threads;
  struct Row {
    std::vector<double> rot, trans, ms, iters;
    int ambiguous = 0;
  };
  std::vector<Row> rows(strategies.size());
  std::ostringstream per_pair;
  per_pair << "strategy,pair,rot_err_deg,trans_err_mm,ms,iterations,ambiguous,final_cost\n";
  Progress progress("bench align", static_cast<int64_t>(pairs) * strategies.size(), nullptr);
  Timer t;
  // Pair by pair, every strategy in turn (rotating the order), so machine noise falls on all alike.
  for (int p = 0; p < pairs; ++p) {
    const Rigid3d true_pair = truth[p + 1] * truth[p].Inverse();
    for (size_t q = 0; q < strategies.size(); ++q) {
      const size_t s = (q + p) % strategies.size();
      t.Reset();
      const align::AlignSummary sum = strategies[s]->Align(obs[p], obs[p + 1], ao);
      const double ms = t.ElapsedMs();
      Row& r = rows[s];
      r.rot.push_back(eval::RotationErrorDeg(sum.motion, true_pair));
      r.trans.push_back(eval::DisplacementError(sum.motion, true_pair, centre) * 1e3);
      r.ms.push_back(ms);
      r.iters.push_back(sum.iterations);
      r.ambiguous += sum.ambiguous;
      char line[256];
      std::snprintf(line, sizeof(line), "%s,%d,%.5f,%.4f,%.2f,%d,%d,%.6g\n", names[s].c_str(), p, r.rot.back(), r.trans.back(), ms, sum.iterations,
                    sum.ambiguous ? 1 : 0, sum.final_cost);
      per_pair << line;
      if (o.progress) progress.Advance();
    }
  }
  progress.Finish();

  BenchReport rep;
  rep.stage = "align";
  rep.scene = scene_path.string();
  rep.SetConfig("subject", subject);
  rep.SetConfig("sequence", seq);
  rep.SetConfig("pairs", static_cast<int64_t>(pairs));
  rep.SetConfig("initial_guess", std::string("identity"));
  std::string starts;
  for (double y : ao.start_yaws_deg) starts += (starts.empty() ? "" : ",") + std::to_string(static_cast<int>(y));
  rep.SetConfig("start_yaws_deg", starts);
  rep.SetConfig("max_points", static_cast<int64_t>(ao.max_points));
  rep.SetConfig("threads", static_cast<int64_t>(o.threads));
  std::ostringstream md;
  md << "| strategy | rotation error mean (deg) | median | max | translation error mean (mm) | time per pair, median (ms) | iterations, mean | "
        "ambiguous pairs |\n"
     << "|---|---|---|---|---|---|---|---|\n";
  for (size_t s = 0; s < strategies.size(); ++s) {
    const Row& r = rows[s];
    double rot_mean = 0, rot_max = 0, trans_mean = 0, it = 0;
    for (size_t i = 0; i < r.rot.size(); ++i) {
      rot_mean += r.rot[i] / r.rot.size();
      rot_max = std::max(rot_max, r.rot[i]);
      trans_mean += r.trans[i] / r.rot.size();
      it += r.iters[i] / r.rot.size();
    }
    const std::string k = names[s] + ".";
    rep.SetMetric(k + "rot_err_deg_mean", rot_mean);
    rep.SetMetric(k + "rot_err_deg_median", Median(r.rot));
    rep.SetMetric(k + "rot_err_deg_max", rot_max);
    rep.SetMetric(k + "trans_err_mm_mean", trans_mean);
    rep.SetMetric(k + "ms_per_pair", Median(r.ms));
    rep.SetMetric(k + "iterations_mean", it);
    rep.SetMetric(k + "ambiguous_pairs", r.ambiguous);
    char line[512];
    std::snprintf(line, sizeof(line), "| %s | %.3f | %.3f | %.3f | %.2f | %.0f | %.1f | %d |\n", names[s].c_str(), rot_mean, Median(r.rot), rot_max,
                  trans_mean, Median(r.ms), it, r.ambiguous);
    md << line;
  }
  if (!o.table.empty()) {
    std::ostringstream doc;
    doc << "<!-- Written by `mmt bench align`; rerun it to refresh. -->\n"
        << "Scene `" << scene_path.filename().string() << "`" << (scene.effects.any() ? " (with effects)" : " (clean)") << ", " << subject
        << ", sequence `" << seq << "`, pairs (t, t+1) for t = 0.." << pairs - 1 << ", every pair from no initial guess (starts at " << starts
        << " degrees about the vertical), " << ao.max_points << " points per direction, "
        << (o.threads ? std::to_string(o.threads) : std::string("all"))
        << " threads. Errors against the true platform motion; translation error is the displacement error at frame 0's hull centroid.\n\n"
        << md.str();
    WriteFileAtomic(o.table, doc.str());
    fs::path csv = o.table;
    csv.replace_extension(".csv");
    WriteFileAtomic(csv, per_pair.str());
    std::printf("wrote %s\nwrote %s\n", o.table.string().c_str(), csv.string().c_str());
  }
  std::printf("%s", md.str().c_str());
  return rep;
}

}  // namespace mmt::bench
