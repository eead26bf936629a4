// How the tracker judges a frame's fit and where it starts (recovery.h).

#include "recovery.h"

#include <algorithm>
#include <cmath>

#include "mmt/align/nearest.h"
#include "mmt/core/parallel.h"

namespace mmt::track {

using Vec3 = Eigen::Vector3d;

namespace {

struct ResidualSums {
  double sil = 0, col = 0;
  int nsil = 0, ncol = 0, nviews = 0, agree = 0;
};

// The silhouette distance and (where the point is seen) the colour difference of every sample
// point in every camera.
ResidualSums SilhouetteAndColour(const Objective& objective, const Posed& posed, const std::vector<uint32_t>& visible) {
  const TrackModel& model = objective.model();
  const TrackOptions& o = objective.options();
  const FrameCues& cues = objective.cues();
  const std::vector<int>& sample = objective.sample();
  ResidualSums r;
  for (size_t n = 0; n < sample.size(); ++n) {
    const int i = sample[n];
    const Vec3 x = posed.parts[model.parts[i]] * model.points[i].cast<double>();
    for (size_t k = 0; k < cues.cams.size(); ++k) {
      const CameraCue& cc = cues.cams[k];
      Eigen::Vector2d uv;
      if (!cc.cam.Project(x, &uv)) continue;
      double v;
      if (!SampleBilinear(cc.dist, uv.x(), uv.y(), 0, &v, nullptr, nullptr)) continue;
      r.sil += v / cues.scale;
      ++r.nsil;
      if (objective.UseColor() && (visible[n] >> k & 1u)) {
        double d2 = 0;
        bool in = true;
        for (int ch = 0; ch < 3 && in; ++ch) {
          double iv;
          in = SampleBilinear(cc.color, uv.x(), uv.y(), ch, &iv, nullptr, nullptr);
          d2 += (iv - model.colors[i][ch]) * (iv - model.colors[i][ch]);
        }
        if (in) {
          r.col += d2;
          r.ncol += 3;
          ++r.nviews;
          r.agree += d2 < 3 * 4 * o.color_sigma * o.color_sigma;  // within 2 sigma a channel
        }
      }
    }
  }
  return r;
}

// The mean squared distance of the hull voxels to the nearest model point, capped at the trim
// distance: against the denser visibility set, so the model's point spacing hardly adds to it.
double HullMeanSquare(const Objective& objective, const Posed& posed) {
  const TrackModel& model = objective.model();
  const FrameCues& cues = objective.cues();
  const std::vector<int>& vis_sample = objective.vis_sample();
  if (cues.hull_points.empty()) return 0;
  std::vector<Eigen::Vector3f> pts(vis_sample.size());
  for (size_t n = 0; n < vis_sample.size(); ++n)
    pts[n] = (posed.parts[model.parts[vis_sample[n]]] * model.points[vis_sample[n]].cast<double>()).cast<float>();
  align::NearestIndex index(pts);
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(cues.hull_points, &nn, &d2);
  const double trim2 = objective.options().hull_trim_m * objective.options().hull_trim_m;
  double h2 = 0;
  for (float d : d2) h2 += std::min<double>(d, trim2);
  return h2 / d2.size();
}

// Silhouette not explained: cells of ~8 full-resolution pixels inside a silhouette that no posed
// model point covers (with a one-cell margin), over all cameras.
double Unexplained(const Objective& objective, const Posed& posed) {
  const TrackModel& model = objective.model();
  const FrameCues& cues = objective.cues();
  const std::vector<int>& vis_sample = objective.vis_sample();
  const double cell = std::max(1.0, 8.0 * cues.scale);
  int64_t inside = 0, uncovered = 0;
  for (const CameraCue& cc : cues.cams) {
    const int gw = static_cast<int>(cc.cam.width / cell), gh = static_cast<int>(cc.cam.height / cell);
    if (gw < 3 || gh < 3) continue;
    std::vector<uint8_t> cover(static_cast<size_t>(gw) * gh, 0);
    for (int i : vis_sample) {
      Eigen::Vector2d uv;
      if (!cc.cam.Project(posed.parts[model.parts[i]] * model.points[i].cast<double>(), &uv)) continue;
      const int cx = static_cast<int>(std::floor((uv.x() + 0.5) / cell)), cy = static_cast<int>(std::floor((uv.y() + 0.5) / cell));
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (cx + dx >= 0 && cy + dy >= 0 && cx + dx < gw && cy + dy < gh) cover[(cy + dy) * gw + cx + dx] = 1;
    }
    for (int y = 0; y < gh; ++y)
      for (int x = 0; x < gw; ++x) {
        const int px = static_cast<int>((x + 0.5) * cell), py = static_cast<int>((y + 0.5) * cell);
        if (cc.dist.at(std::min(px, cc.dist.width - 1), std::min(py, cc.dist.height - 1)) > 0) continue;
        ++inside;
        uncovered += !cover[y * gw + x];
      }
  }
  return inside ? static_cast<double>(uncovered) / inside : 0.0;
}

}  // namespace

void ScoreFit(const Objective& objective, const body::Pose& q, FrameFit* f) {
  const TrackOptions& o = objective.options();
  Posed posed;
  PoseModel(objective.model().body, q, &posed);
  const std::vector<uint32_t> visible = objective.Visibility(posed);
  f->confidence = objective.Confidence(visible);
  // The three statistics side by side, each summed by one thread in its own order (the same
  // figures on any number of threads).
  ResidualSums r;
  double h2 = 0, unexplained = 0;
  ParallelFor(
      3,
      [&](int task) {
        if (task == 0) h2 = HullMeanSquare(objective, posed);  // the longest first
        if (task == 1) r = SilhouetteAndColour(objective, posed, visible);
        if (task == 2) unexplained = Unexplained(objective, posed);
      },
      o.threads);
  f->unexplained = unexplained;
  f->silhouette_px = r.nsil ? r.sil / r.nsil : 0.0;
  f->hull_rms_m = std::sqrt(h2);
  f->color_rms = r.ncol ? std::sqrt(r.col / r.ncol) : 0.0;
  f->color_agree = r.nviews ? static_cast<double>(r.agree) / r.nviews : 0.0;
  // Starts are compared by this cost: the silhouette cues, and colour where there is colour
  // (a body turned front to back fits the silhouettes nearly as well; its colours do not).
  f->cost = f->silhouette_px / o.fail_silhouette_px + f->unexplained / o.fail_unexplained + f->color_rms / (4 * o.color_sigma);
}

bool Passes(const TrackOptions& o, const FrameFit& f) { return f.silhouette_px <= o.fail_silhouette_px && f.unexplained <= o.fail_unexplained; }

bool Better(const Objective& objective, const FrameFit& a, const FrameFit& b) {
  const TrackOptions& o = objective.options();
  const bool pa = Passes(o, a), pb = Passes(o, b);
  if (pa != pb) return pa;
  if (pa && objective.UseColor() && std::abs(a.color_agree - b.color_agree) > 0.02) return a.color_agree > b.color_agree;
  return a.cost < b.cost;
}

std::vector<body::Pose> InitialStarts(const Objective& objective) {
  const TrackModel& model = objective.model();
  const FrameCues& cues = objective.cues();
  const std::vector<int>& vis_sample = objective.vis_sample();
  std::vector<body::Pose> out;
  const int hip_l = body::JointTable(body::kHipL).pose_offset, hip_r = body::JointTable(body::kHipR).pose_offset;
  for (int k = 0; k < 12; ++k) {
    body::Pose q = body::RestPose(model.body);
    const double stride = k % 3 == 0 ? 0.0 : k % 3 == 1 ? 0.35 : -0.35;
    q[hip_l] = stride;
    q[hip_r] = -stride;
    objective.Clamp(&q);
    const Vec3 root = model.body.root_in_rest;
    q[0] = cues.hull_centre.x();
    q[1] = cues.hull_centre.y();
    q[2] = root.z() - objective.model_min_z() + cues.hull_min_z;
    q[5] = (k / 3) * M_PI / 2;
    // The hull's centre is the body's, not the root's: shift the root by the rotated offset.
    const Eigen::Matrix3d R = AngleAxisToRotation<double>(Vec3(q[3], q[4], q[5]));
    Vec3 centre = Vec3::Zero();
    for (int i : vis_sample) centre += model.points[i].cast<double>();
    centre /= std::max<size_t>(1, vis_sample.size());
    const Vec3 off = R * (centre - root);
    q[0] -= off.x();
    q[1] -= off.y();
    out.push_back(q);
  }
  return out;
}

std::vector<body::Pose> RetryStarts(const Objective& objective, const std::vector<body::Pose>& history, const body::Pose& failed) {
  if (history.empty()) return InitialStarts(objective);
  std::vector<body::Pose> retry{history.back()};
  body::Pose rest = failed;
  for (int d = 6; d < kNumDof; ++d) rest[d] = 0;
  retry.push_back(rest);
  return retry;
}

}  // namespace mmt::track
