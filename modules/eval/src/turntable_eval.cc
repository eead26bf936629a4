#include "mmt/eval/turntable_eval.h"

#include <cmath>

#include "mmt/align/strategy.h"
#include "mmt/capture/layout.h"
#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/text.h"
#include "mmt/raster/mesh_io.h"

namespace mmt::eval {
namespace fs = std::filesystem;

std::vector<Rigid3d> TrueTurntablePoses(const capture::CaptureFolder& cap, const std::string& sequence) {
  const fs::path csv = capture::TruthDir(cap.dir()) / sequence / "platform.csv";
  const std::string text = ReadTextFile(csv);
  std::vector<Rigid3d> poses;
  double a0 = 0;
  int line = 0;
  static const char* kColumns[5] = {"frame", "time_s", "angle_rad", "axis_x", "axis_y"};
  for (const auto l : SplitLines(text)) {
    if (++line == 1) {
      if (l.rfind("frame,time_s,angle_rad,axis_x,axis_y", 0) != 0)
        ThrowInputError(csv.string(), 1, "header", "expected frame,time_s,angle_rad,axis_x,axis_y");
      continue;
    }
    if (l.empty()) continue;
    const std::vector<std::string_view> cells = SplitFields(l);
    if (cells.size() != 5) ThrowInputError(csv.string(), line, "", "expected 5 values, found " + std::to_string(cells.size()));
    double v[5];
    for (int c = 0; c < 5; ++c) {
      if (ParseNumber(cells[c], &v[c]) != NumberStatus::kOk)
        ThrowInputError(csv.string(), line, kColumns[c], "'" + std::string(cells[c]) + "' is not a number");
    }
    if (v[0] != static_cast<double>(poses.size())) ThrowInputError(csv.string(), line, "frame", "expected frame " + std::to_string(poses.size()));
    if (poses.empty()) a0 = v[2];
    const Eigen::Vector3d centre(v[3], v[4], 0.0);
    poses.push_back(align::YawAbout(centre, v[2] - a0));
  }
  return poses;
}

TurntableAccuracy EvaluateTurntable(const capture::CaptureFolder& cap, const model::TurntableResult& r, const model::TurntableOptions& o) {
  TurntableAccuracy a;
  const std::vector<Rigid3d> truth = TrueTurntablePoses(cap, o.sequence);
  if (static_cast<int>(truth.size()) < r.frames) {
    ThrowInputError((capture::TruthDir(cap.dir()) / o.sequence / "platform.csv").string(), 0, "frame",
                    "has " + std::to_string(truth.size()) + " frames, the model " + std::to_string(r.frames));
  }
  const int pairs = static_cast<int>(r.pair_motions.size());
  auto true_pair = [&](int p) { return truth[(p + 1) % r.frames] * truth[p].Inverse(); };
  for (int p = 0; p < pairs; ++p) {
    const Rigid3d t = true_pair(p);
    const Rigid3d closed = model::PairFromPoses(r.poses, p);
    a.rot_err_deg.push_back(RotationErrorDeg(closed, t));
    a.rot_err_deg_chain.push_back(RotationErrorDeg(r.pair_motions[p], t));
    const double yaw_e = std::atan2(closed.rotation(1, 0), closed.rotation(0, 0));
    const double yaw_t = std::atan2(t.rotation(1, 0), t.rotation(0, 0));
    a.signed_yaw_err_deg.push_back(std::remainder(yaw_e - yaw_t, 2 * M_PI) * 180 / M_PI);
    a.trans_err_mm.push_back(DisplacementError(closed, t, r.centroid) * 1000.0);
  }
  for (int p = 0; p < pairs; ++p) {
    a.rot_err_deg_mean += a.rot_err_deg[p] / pairs;
    a.rot_err_deg_chain_mean += a.rot_err_deg_chain[p] / pairs;
    a.rot_err_deg_max = std::max(a.rot_err_deg_max, a.rot_err_deg[p]);
    a.trans_err_mm_mean += a.trans_err_mm[p] / pairs;
  }
  a.loop_drift_deg = r.loop_drift_deg;

  // Volumes against the true surface at frame 0.
  const fs::path surface = capture::TruthDir(cap.dir()) / o.sequence / "surface_000000.ply";
  const raster::TriangleMesh true_mesh = raster::ReadPly(surface);
  a.hull_iou = hull::Iou(r.frame0_hull, Voxelize(true_mesh, r.frame0_hull));
  a.refined_iou = hull::Iou(r.refined, Voxelize(true_mesh, r.refined));

  // The part of the surface silhouettes can see: the ideal refined hull, exact silhouettes and true
  // motions (exact masks are truth/<seq>/<cam>/mask when an effect changed the written ones).
  std::vector<capture::Camera> cams;
  std::vector<Image8> masks;
  for (int f = 0; f < r.frames; ++f) {
    for (const capture::Camera& c0 : cap.rig().cameras) {
      const fs::path exact = capture::TruthDir(cap.dir()) / o.sequence / c0.name / "mask" / (capture::FrameName(f) + ".png");
      std::error_code ec;
      masks.push_back(capture::ReadMaskImage(fs::exists(exact, ec) ? exact : capture::MaskPath(cap.dir(), o.sequence, c0.name, f)));
    }
  }
  // The true rig (calibration error only changes the written one).
  const fs::path true_rig = capture::TruthDir(cap.dir()) / "rig.yaml";
  std::error_code ec;
  const capture::Rig rig = fs::exists(true_rig, ec) ? capture::ReadRig(true_rig) : cap.rig();
  for (int f = 0; f < r.frames; ++f) {
    for (const capture::Camera& c0 : rig.cameras) {
      capture::Camera c = c0;
      c.cam_from_world = c0.cam_from_world * truth[f];
      cams.push_back(c);
    }
  }
  std::vector<const Image8*> mp;
  for (const auto& m : masks) mp.push_back(&m);
  hull::HullOptions ho = o.observe.hull;
  ho.volume = model::CaptureVolume(cap, ho.volume);
  ho.voxel_m = r.refined.voxel;
  ho.threads = o.threads;
  const hull::OccupancyGrid ideal = hull::CarveHull(cams, mp, ho);
  const hull::SurfaceCloud ideal_surface = hull::ExtractSurface(ideal, {}, {}, o.threads);
  const std::vector<Eigen::Vector3f> samples = SampleSurface(true_mesh, 60000, 7);
  const std::vector<float> to_ideal = NearestDistances(samples, ideal_surface.points);
  const std::vector<float> to_refined = NearestDistances(samples, r.refined_surface.points);
  std::vector<float> visible;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (to_ideal[i] <= 1.5 * ideal.voxel) visible.push_back(to_refined[i]);
  }
  a.visible_fraction = samples.empty() ? 0.0 : static_cast<double>(visible.size()) / samples.size();
  a.refined_dist_visible = Summarize(visible);
  a.refined_dist_all = Summarize(to_refined);
  return a;
}

}  // namespace mmt::eval
