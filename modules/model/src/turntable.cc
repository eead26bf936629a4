#include "mmt/model/turntable.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <unistd.h>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "mmt/core/atomic_file.h"
#include "mmt/core/error.h"
#include "mmt/core/finite.h"
#include "mmt/core/progress.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"
#include "mmt/hull/hull_io.h"

namespace mmt::model {
namespace {

// Edge of the loop: r = log(R_meas^T R_j R_i^T) / sigma_r, (t-part of M_meas^-1 P_j P_i^-1) / sigma_t,
// with poses as quaternions (Eigen order x, y, z, w) and translations.
struct LoopEdge {
  LoopEdge(const Rigid3d& meas, double sr, double st) : inv(meas.Inverse()), sr(sr), st(st) {}
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* qj, const T* tj, T* r) const {
    using Q = Eigen::Quaternion<T>;
    using V = Eigen::Matrix<T, 3, 1>;
    const Q Qi = Eigen::Map<const Q>(qi), Qj = Eigen::Map<const Q>(qj);
    const V Ti = Eigen::Map<const V>(ti), Tj = Eigen::Map<const V>(tj);
    // E = M^-1 * Pj * Pi^-1, which is the identity when the poses agree with the measurement.
    const Q Qm(inv.rotation.cast<T>());
    const Q Qe = Qm * Qj * Qi.conjugate();
    const V te = inv.rotation.cast<T>() * (Tj - (Qj * Qi.conjugate()) * Ti) + inv.translation.cast<T>();
    T q[4] = {Qe.w(), Qe.x(), Qe.y(), Qe.z()};
    T aa[3];
    ceres::QuaternionToAngleAxis(q, aa);
    for (int k = 0; k < 3; ++k) {
      r[k] = aa[k] / T(sr);
      r[3 + k] = te[k] / T(st);
    }
    return true;
  }
  Rigid3d inv;
  double sr, st;
};

}  // namespace

std::vector<Rigid3d> CloseLoop(const std::vector<Rigid3d>& pairs) {
  const int n = static_cast<int>(pairs.size());
  if (n < 2) throw Error("loop closure: needs at least two pair motions");
  std::vector<Rigid3d> chain(n, Rigid3d::Identity());
  for (int f = 1; f < n; ++f) chain[f] = pairs[f - 1] * chain[f - 1];
  std::vector<std::array<double, 4>> q(n);
  std::vector<std::array<double, 3>> t(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond qq(chain[i].rotation);
    q[i] = {qq.x(), qq.y(), qq.z(), qq.w()};
    t[i] = {chain[i].translation.x(), chain[i].translation.y(), chain[i].translation.z()};
  }
  ceres::Problem problem;
  for (int e = 0; e < static_cast<int>(pairs.size()); ++e) {
    const int i = e, j = (e + 1) % n;
    auto* cost = new ceres::AutoDiffCostFunction<LoopEdge, 6, 4, 3, 4, 3>(new LoopEdge(pairs[e], 1e-3, 1e-3));
    problem.AddResidualBlock(cost, nullptr, q[i].data(), t[i].data(), q[j].data(), t[j].data());
  }
  for (int i = 0; i < n; ++i) problem.SetManifold(q[i].data(), new ceres::EigenQuaternionManifold);
  problem.SetParameterBlockConstant(q[0].data());
  problem.SetParameterBlockConstant(t[0].data());
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  o.max_num_iterations = 50;
  o.logging_type = ceres::SILENT;
  ceres::Solver::Summary s;
  ceres::Solve(o, &problem, &s);
  std::vector<Rigid3d> out(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Quaterniond qq(q[i][3], q[i][0], q[i][1], q[i][2]);
    out[i] = Rigid3d(qq.normalized().toRotationMatrix(), Eigen::Vector3d(t[i][0], t[i][1], t[i][2]));
  }
  return out;
}

Rigid3d PairFromPoses(const std::vector<Rigid3d>& poses, int t) {
  const int n = static_cast<int>(poses.size());
  return poses[(t + 1) % n] * poses[t].Inverse();
}

hull::HullVolume CaptureVolume(const capture::CaptureFolder& cap, const hull::HullVolume& fallback) {
  if (!cap.has_volume()) return fallback;
  hull::HullVolume v;
  v.min = cap.volume_min();
  v.max = cap.volume_max();
  return v;
}

TurntableResult BuildTurntableModel(const capture::CaptureFolder& cap, const TurntableOptions& o) {
  Timer total;
  TurntableResult r;
  const capture::SequenceInfo& seq = cap.Sequence(o.sequence);
  const int J = o.frames > 0 ? std::min(o.frames, seq.frames) : seq.frames;
  if (J < 2) throw Error("turntable: needs at least two frames, '" + o.sequence + "' has " + std::to_string(seq.frames));
  if (o.loop_closure && J < seq.frames) {
    throw Error("turntable: " + std::to_string(J) + " of the " + std::to_string(seq.frames) + " frames of '" + o.sequence +
                "' are not a revolution; loop closure needs them all (or turn it off: --no-loop-closure)");
  }
  r.frames = J;
  const auto strategy = align::MakeStrategy(o.strategy);
  align::ObserveOptions oo = o.observe;
  oo.hull.threads = o.threads;
  oo.hull.volume = CaptureVolume(cap, oo.hull.volume);
  oo.csps = strategy->uses_csps();
  align::AlignOptions ao = o.align;
  ao.threads = o.threads;
  const std::vector<capture::Camera>& cams = cap.rig().cameras;

  // Frame by frame, two observations alive at a time; the masks (and colours, for the refined
  // surface) of every frame are kept.
  std::vector<std::vector<Image8>> masks(J), colors(J);
  double ms_observe = 0, ms_align = 0;
  Timer t;
  const align::FrameObservation first = align::Observe(cams, cap.LoadFrame(o.sequence, 0, true), oo);
  ms_observe += t.ElapsedMs();
  masks[0] = first.masks;
  if (o.refined_colors) colors[0] = first.colors;
  r.frame0_hull = first.hull;
  r.frame0_surface = first.surface;
  r.centroid = hull::SurfaceCentroid(first.surface);
  const int pairs = o.loop_closure ? J : J - 1;
  Progress progress("turntable " + o.strategy, pairs, nullptr);
  align::FrameObservation held[2];
  const align::FrameObservation* prev = &first;
  Rigid3d guess = Rigid3d::Identity();
  for (int p = 0; p < pairs; ++p) {
    const int next = (p + 1) % J;
    t.Reset();
    const align::FrameObservation* cur = &first;
    if (next != 0) {
      held[p % 2] = align::Observe(cams, cap.LoadFrame(o.sequence, next, true), oo);
      cur = &held[p % 2];
      masks[next] = cur->masks;
      if (o.refined_colors) colors[next] = cur->colors;
    }
    ms_observe += t.ElapsedMs();
    t.Reset();
    ao.initial = guess;  // constant velocity: the last pair's motion
    align::AlignOptions first_pair = ao;
    if (p == 0 && o.loop_closure) {
      // No velocity yet, but the sequence is one revolution: a step of 360 / J degrees, either way
      // round, joins the starts.
      const double step = 360.0 / J;
      for (const double y : {step, -step}) {
        bool near = false;
        for (const double s0 : first_pair.start_yaws_deg) near = near || std::abs(std::remainder(s0 - y, 360.0)) < 3.0;
        if (!near) first_pair.start_yaws_deg.push_back(y);
      }
    }
    align::AlignSummary s = strategy->Align(*prev, *cur, p == 0 ? first_pair : ao);
    ms_align += t.ElapsedMs();
    r.pair_motions.push_back(s.motion);
    r.pair_summaries.push_back(std::move(s));
    guess = r.pair_motions.back();
    prev = cur;
    if (o.progress) progress.Advance();
  }
  progress.Finish();

  // The chain of pairs, its drift over the revolution, and the loop closed.
  r.chain_poses.assign(J, Rigid3d::Identity());
  for (int f = 1; f < J; ++f) r.chain_poses[f] = r.pair_motions[f - 1] * r.chain_poses[f - 1];
  if (o.loop_closure) {
    const Rigid3d drift = r.pair_motions[J - 1] * r.chain_poses[J - 1];
    r.loop_drift_deg = RotationToAngleAxis(drift.rotation).norm() * 180.0 / M_PI;
    r.loop_drift_mm = ((drift * r.centroid) - r.centroid).norm() * 1000.0;
    t.Reset();
    r.poses = CloseLoop(r.pair_motions);
    r.timings_ms.emplace_back("loop_closure", t.ElapsedMs());
  } else {
    r.poses = r.chain_poses;
  }
  for (size_t p = 0; p < r.pair_motions.size(); ++p)
    CheckFinite(r.pair_motions[p], "model turntable: " + o.sequence, "motion from frame", static_cast<long long>(p));
  for (int f = 0; f < J; ++f) CheckFinite(r.poses[f], "model turntable: " + o.sequence, "pose of frame", f);

  // The refined hull: every camera of every frame, looking at frame 0's coordinates.
  t.Reset();
  std::vector<capture::Camera> all;
  std::vector<const Image8*> all_masks;
  for (int f = 0; f < J; ++f) {
    for (size_t k = 0; k < cams.size(); ++k) {
      capture::Camera c = cams[k];
      c.cam_from_world = cams[k].cam_from_world * r.poses[f];
      c.name = cams[k].name + "_f" + std::to_string(f);
      all.push_back(c);
      all_masks.push_back(&masks[f][k]);
    }
  }
  hull::HullOptions ho = oo.hull;
  ho.voxel_m = o.refined_voxel_m;
  ho.max_miss_fraction = o.refined_miss_fraction;
  r.refined = hull::CarveHull(all, all_masks, ho);
  r.timings_ms.emplace_back("refined_hull", t.ElapsedMs());
  t.Reset();
  if (o.refined_colors) {
    std::vector<const Image8*> cp;
    for (int f = 0; f < J; ++f) {
      for (const auto& c : colors[f]) cp.push_back(&c);
    }
    r.refined_surface = hull::ExtractSurface(r.refined, all, cp, o.threads, all_masks);
  } else {
    r.refined_surface = hull::ExtractSurface(r.refined, {}, {}, o.threads);
  }
  r.timings_ms.emplace_back("refined_surface", t.ElapsedMs());
  r.timings_ms.insert(r.timings_ms.begin(), {{"observe", ms_observe}, {"align", ms_align}});
  r.timings_ms.emplace_back("total", total.ElapsedMs());
  return r;
}

void WriteTurntableModel(const TurntableResult& r, const TurntableOptions& o, const std::filesystem::path& dir) {
  // Written into a temporary folder renamed into place at the end: a failed run leaves the old
  // model (or none), never half of a new one.
  const std::filesystem::path final_dir = dir / "turntable";
  const std::filesystem::path d = dir / (".turntable.tmp-" + std::to_string(::getpid()));
  std::error_code ec;
  std::filesystem::remove_all(d, ec);
  struct Cleanup {
    std::filesystem::path p;
    ~Cleanup() {
      std::error_code e;
      if (!p.empty()) std::filesystem::remove_all(p, e);
    }
  } cleanup{d};
  std::string motions = "pair,from,to,angle_deg,axis_x,axis_y,axis_z,tx,ty,tz,cost,ambiguous\n";
  for (size_t p = 0; p < r.pair_motions.size(); ++p) {
    const Rigid3d m = PairFromPoses(r.poses, static_cast<int>(p));
    const Eigen::Vector3d w = RotationToAngleAxis(m.rotation);
    const Eigen::Vector3d axis = w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitZ();
    motions += std::to_string(p) + "," + std::to_string(p) + "," + std::to_string((p + 1) % r.frames) + "," + FormatDouble(w.norm() * 180 / M_PI) +
               "," + FormatDouble(axis.x()) + "," + FormatDouble(axis.y()) + "," + FormatDouble(axis.z()) + "," + FormatDouble(m.translation.x()) +
               "," + FormatDouble(m.translation.y()) + "," + FormatDouble(m.translation.z()) + "," + FormatDouble(r.pair_summaries[p].final_cost) +
               "," + (r.pair_summaries[p].ambiguous ? "1" : "0") + "\n";
  }
  WriteFileAtomic(d / "motions.csv", motions);
  std::string poses = "frame,r00,r01,r02,r10,r11,r12,r20,r21,r22,tx,ty,tz\n";
  for (int f = 0; f < r.frames; ++f) {
    poses += std::to_string(f);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) poses += "," + FormatDouble(r.poses[f].rotation(i, j));
    }
    for (int i = 0; i < 3; ++i) poses += "," + FormatDouble(r.poses[f].translation[i]);
    poses += "\n";
  }
  WriteFileAtomic(d / "poses.csv", poses);
  nlohmann::ordered_json j;
  j["sequence"] = o.sequence;
  j["strategy"] = o.strategy;
  j["frames"] = r.frames;
  j["loop_closure"] = o.loop_closure;
  j["loop_drift_deg"] = r.loop_drift_deg;
  j["loop_drift_mm"] = r.loop_drift_mm;
  j["hull_voxel_m"] = r.frame0_hull.voxel;
  j["refined_voxel_m"] = r.refined.voxel;
  j["refined_miss_fraction"] = o.refined_miss_fraction;
  j["refined_volume_m3"] = r.refined.Volume();
  j["pairs"] = nlohmann::ordered_json::array();
  for (const auto& s : r.pair_summaries) j["pairs"].push_back(s.BriefReport());
  for (const auto& [k, v] : r.timings_ms) j["timings_ms"][k] = v;
  WriteFileAtomic(d / "summary.json", j.dump(2) + "\n");
  hull::WriteSurfacePly(r.frame0_surface, d / "hull_frame0.ply");
  hull::WriteSurfacePly(r.refined_surface, d / "refined_hull.ply");
  hull::WriteOccupancy(r.refined, d / "refined_hull.occ");
  std::filesystem::remove_all(final_dir, ec);
  std::filesystem::rename(d, final_dir, ec);
  if (ec) throw Error("cannot move " + d.string() + " to " + final_dir.string() + ": " + ec.message());
  cleanup.p.clear();
}

}  // namespace mmt::model
