// The motions of a joint exercise (exercise_estimator.h): the model placed into frame 0, the
// rest's motion per frame, and the moving part's motion relative to the rest, with the terms and
// scores they are fitted by.

#include "exercise_estimator.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "mmt/core/error.h"
#include "mmt/core/motion_about.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"

namespace mmt::model {

using Vec3 = Eigen::Vector3d;

// The rigid placement of the model into frame 0: starts every 30 degrees about the vertical
// through the hull's centroid, a short solve each, the best refined.
Rigid3d ExerciseEstimator::Place() {
  const ExerciseFrame& f0 = frames_[0];
  if (f0.hull.size() < 10) throw Error("exercise: the first frame's visual hull is empty (no subject in the silhouettes?)");
  Vec3 ch = Vec3::Zero(), cm = Vec3::Zero();
  for (const auto& p : f0.hull) ch += p.cast<double>();
  ch /= f0.hull.size();
  for (const auto& p : model_.points) cm += p.cast<double>();
  cm /= model_.points.size();
  const std::vector<int> sub = Spread(AllIndices(model_.points.size()), 1200);
  std::vector<int> hull_idx = Spread(AllIndices(f0.hull.size()), 400);
  const align::NearestIndex& index = *index_all_;

  auto solve = [&](Rigid3d m, int rounds, int iterations) {
    for (int round = 0; round < rounds; ++round) {
      double w[3], t[3];
      MotionAboutParams(m, cm, w, t);
      ceres::Problem problem;
      const MotionBlocks blocks = MotionBlocks::Free(&problem, cm, w, t);
      for (int i : sub) {
        for (size_t k = 0; k < cams_.size(); ++k) {
          SilhouetteResidual r;
          r.cam = &cams_[k];
          r.dt = f0.dt_interp[k].get();
          r.y = model_.points[i].cast<double>();
          blocks.Add(r, new ceres::CauchyLoss(2.0));
        }
      }
      // The hull points must lie on the model: matches at the current placement (only when the
      // term has a weight; by default it has none).
      const double wr = options_.placement_hull_weight * std::sqrt(static_cast<double>(cams_.size()) * sub.size() / hull_idx.size()) / metres_per_px_;
      std::vector<int> nn;
      std::vector<float> d2;
      if (wr > 0) {
        const Rigid3d inv = m.Inverse();
        std::vector<Eigen::Vector3f> q;
        for (int h : hull_idx) q.push_back((inv * f0.hull[h].cast<double>()).cast<float>());
        index.Nearest(q, &nn, &d2);
      }
      for (size_t j = 0; j < nn.size(); ++j) {
        if (nn[j] < 0) continue;
        SurfaceResidual r;
        r.h0 = f0.hull[hull_idx[j]].cast<double>();
        r.m = model_.points[nn[j]].cast<double>();
        r.n = model_.normals[nn[j]].cast<double>();
        r.weight = wr;
        blocks.Add(r, new ceres::HuberLoss(3.0));
      }
      ceres::Solver::Summary s;
      ceres::Solve(ExerciseSolverOptions(iterations), &problem, &s);
      m = MotionAbout(Vec3(w[0], w[1], w[2]), cm, Vec3(t[0], t[1], t[2]));
    }
    double cost = 0;
    for (int i : sub) cost += PointCost(cams_, f0, m * model_.points[i].cast<double>(), cap_px_);
    return std::make_pair(m, cost / sub.size());
  };

  std::vector<std::pair<Rigid3d, double>> starts(12);
  ParallelFor(
      12,
      [&](int s) {
        const Rigid3d yaw = MotionAbout(Vec3(0, 0, s * M_PI / 6), cm, ch - cm);
        starts[s] = solve(yaw, 1, 8);
      },
      options_.threads);
  int best = 0;
  for (int s = 1; s < 12; ++s) {
    if (starts[s].second < starts[best].second) best = s;
  }
  const auto [m, cost] = solve(starts[best].first, 3, options_.solver_iterations);
  result_.placement_cost_px = cost;
  return m;
}

// The rest's motion B_t in frame t from its points' silhouette terms, about their centroid.
Rigid3d ExerciseEstimator::AlignBase(int t, const Rigid3d& start, const std::vector<int>& points) const {
  Vec3 c = Vec3::Zero();
  for (int i : points) c += points_[i];
  c /= std::max<size_t>(points.size(), 1);
  double w[3], tt[3];
  MotionAboutParams(start, c, w, tt);
  ceres::Problem problem;
  AddSilhouetteTerms(t, Rigid3d::Identity(), points, MotionBlocks::Free(&problem, c, w, tt));
  ceres::Solver::Summary s;
  ceres::Solve(ExerciseSolverOptions(options_.solver_iterations), &problem, &s);
  return MotionAbout(Vec3(w[0], w[1], w[2]), c, Vec3(tt[0], tt[1], tt[2]));
}

// Silhouette pixels of frame t that the rest, moved by B_t, does not cover (each projected point
// covers a disc of its spacing), per camera, at most `max_per_camera` spread over each.
ExerciseEstimator::Pixels ExerciseEstimator::Unexplained(int t, int max_per_camera) const {
  Pixels out(cams_.size());
  const ExerciseFrame& f = frames_[t];
  for (size_t k = 0; k < cams_.size(); ++k) {
    const capture::Camera& cam = cams_[k];
    const Image8& mask = f.masks[k];
    Image8 cover(mask.width, mask.height, 1, 0);
    for (size_t i = 0; i < points_.size(); ++i) {
      if (moving_[i]) continue;
      const Vec3 p = base_motion_[t] * points_[i];
      Eigen::Vector2d px;
      double z = 0;
      if (!cam.Project(p, &px, &z) || z <= 0) continue;
      const int r = std::max(1, static_cast<int>(std::ceil(1.5 * model_.voxel * cam.fx / z)));
      const int x0 = static_cast<int>(std::lround(px.x())), y0 = static_cast<int>(std::lround(px.y()));
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const int x = x0 + dx, y = y0 + dy;
          if (dx * dx + dy * dy <= r * r && x >= 0 && y >= 0 && x < mask.width && y < mask.height) cover.at(x, y) = 255;
        }
      }
    }

    std::vector<Eigen::Vector2d> px;
    for (int y = 1; y + 1 < mask.height; ++y) {
      for (int x = 1; x + 1 < mask.width; ++x) {
        // Inside the silhouette by a pixel and away from the rest's cover by a pixel.
        bool ok = true;
        for (int dy = -1; dy <= 1 && ok; ++dy) {
          for (int dx = -1; dx <= 1 && ok; ++dx) ok = mask.at(x + dx, y + dy) && !cover.at(x + dx, y + dy);
        }
        if (ok) px.emplace_back(x, y);
      }
    }
    for (int j : Spread(AllIndices(px.size()), max_per_camera)) out[k].push_back(px[j]);
  }
  return out;
}

// Projections of the moving points (y_t = B_t G y) in every camera.
ExerciseEstimator::Pixels ExerciseEstimator::ProjectMoving(int t, const Rigid3d& g, const std::vector<int>& pts) const {
  std::vector<std::vector<Eigen::Vector2d>> out(cams_.size());
  const Rigid3d m = base_motion_[t] * g;
  for (size_t k = 0; k < cams_.size(); ++k) {
    out[k].resize(pts.size(), Eigen::Vector2d(-1e9, -1e9));
    for (size_t i = 0; i < pts.size(); ++i) {
      Eigen::Vector2d px;
      double z = 0;
      if (cams_[k].Project(m * points_[pts[i]], &px, &z) && z > 0) out[k][i] = px;
    }
  }
  return out;
}

// For each unexplained pixel, the moving point projecting nearest to it and the distance (pixels).
void ExerciseEstimator::MatchPixels(const Pixels& un, const Pixels& proj, std::vector<std::vector<int>>* match,
                                    std::vector<std::vector<double>>* dist) const {
  match->assign(un.size(), {});
  dist->assign(un.size(), {});
  for (size_t k = 0; k < un.size(); ++k) {
    for (const Eigen::Vector2d& u : un[k]) {
      int best = -1;
      double bd = 1e300;
      for (size_t i = 0; i < proj[k].size(); ++i) {
        const double d = (proj[k][i] - u).squaredNorm();
        if (d < bd) bd = d, best = static_cast<int>(i);
      }
      (*match)[k].push_back(best);
      (*dist)[k].push_back(std::sqrt(bd));
    }
  }
}

// Whether camera k faces the moving point y at the motion g (its normal towards the camera).
bool ExerciseEstimator::Faces(int t, const Rigid3d& g, int i, int k, Vec3* world) const {
  const Rigid3d m = base_motion_[t] * g;
  *world = m * points_[i];
  const Vec3 n = m.rotation * normals_[i];
  return n.dot(cams_[k].CenterInWorld() - *world) > 0.3 * (cams_[k].CenterInWorld() - *world).norm();
}

// Mean colour difference (in sigmas, capped at 3) of the moving points in the cameras that face them.
double ExerciseEstimator::ColorScore(int t, const Rigid3d& g, const std::vector<int>& pts) const {
  const ExerciseFrame& f = frames_[t];
  if (f.colors.empty() || model_.colors.empty()) return 0.0;
  double sum = 0;
  int n = 0;
  for (int i : pts) {
    if (!model_.seen[i]) continue;
    for (size_t k = 0; k < cams_.size(); ++k) {
      Vec3 p;
      if (!Faces(t, g, i, static_cast<int>(k), &p)) continue;
      Eigen::Vector2d px;
      double z = 0;
      if (!cams_[k].Project(p, &px, &z) || z <= 0) continue;
      const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
      if (x < 0 || y < 0 || x >= f.colors[k].width || y >= f.colors[k].height) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += std::pow(f.colors[k].at(x, y, c) - model_.colors[i][c], 2);
      sum += std::min(std::sqrt(d2 / 3.0) / options_.color_sigma, 3.0);
      ++n;
    }
  }
  return n > 0 ? sum / n : 0.0;
}

void ExerciseEstimator::AddSilhouetteTerms(int t, const Rigid3d& post, const std::vector<int>& pts, const MotionBlocks& blocks) const {
  const ExerciseFrame& f = frames_[t];
  for (int i : pts) {
    for (size_t k = 0; k < cams_.size(); ++k) {
      SilhouetteResidual r;
      r.cam = &cams_[k];
      r.dt = f.dt_interp[k].get();
      r.post = post;
      r.y = points_[i];
      blocks.Add(r, new ceres::CauchyLoss(2.0));
    }
  }
}

void ExerciseEstimator::AddColorTerms(int t, const Rigid3d& g, const std::vector<int>& pts, int forward, const MotionBlocks& blocks) const {
  const ExerciseFrame& f = frames_[t];
  if (f.colors.empty() || model_.colors.empty() || options_.color_weight <= 0) return;
  std::vector<ColorResidual> terms;
  for (int i : pts) {
    if (!model_.seen[i]) continue;
    for (size_t k = 0; k < cams_.size(); ++k) {
      Vec3 p;
      if (!Faces(t, g, i, static_cast<int>(k), &p)) continue;
      ColorResidual term;
      term.cam = &cams_[k];
      term.image = f.color_interp[k].get();
      term.color = model_.colors[i].cast<double>();
      term.post = base_motion_[t];
      term.y = points_[i];
      terms.push_back(term);
    }
  }
  if (terms.empty()) return;
  const double w = options_.color_weight / options_.color_sigma * std::sqrt(static_cast<double>(forward) / terms.size());
  for (ColorResidual& term : terms) {
    term.weight = w;
    blocks.Add(term, new ceres::CauchyLoss(1.0));
  }
}

void ExerciseEstimator::IndexParts() {
  base_ids_.clear();
  moving_ids_.clear();
  for (size_t i = 0; i < points_.size(); ++i) (moving_[i] ? moving_ids_ : base_ids_).push_back(static_cast<int>(i));
  base_index_ = std::make_unique<align::NearestIndex>(ToFloat(points_, base_ids_));
  moving_index_ = std::make_unique<align::NearestIndex>(ToFloat(points_, moving_ids_));
}

// The CSPs of frame t that the rest, moved by B_t, does not explain (none of its points within
// 1.5 cm), in exercise frame-0 coordinates of the rest (B_t^-1 q): the moving part's surface.
std::vector<Vec3> ExerciseEstimator::UnexplainedCsps(int t, int max) const {
  const ExerciseFrame& f = frames_[t];
  if (f.csp.empty() || !base_index_) return {};
  const Rigid3d inv = base_motion_[t].Inverse();
  std::vector<Eigen::Vector3f> q;
  for (const Vec3& c : f.csp) q.push_back((inv * c).cast<float>());
  std::vector<int> nn;
  std::vector<float> d2;
  base_index_->Nearest(q, &nn, &d2);
  const double r = std::max(0.015, 3.0 * model_.voxel);
  std::vector<Vec3> out;
  for (size_t j = 0; j < q.size(); ++j) {
    if (d2[j] > r * r) out.push_back(q[j].cast<double>());
  }
  std::vector<Vec3> spread;
  for (int j : Spread(AllIndices(out.size()), max)) spread.push_back(out[j]);
  return spread;
}

// The moving point (index into moving_ids_) nearest to each CSP taken back through g, and the
// squared distance.
void ExerciseEstimator::NearestMoving(const Rigid3d& g, const std::vector<Vec3>& csp, std::vector<int>* nn, std::vector<float>* d2) const {
  const Rigid3d inv = g.Inverse();
  std::vector<Eigen::Vector3f> q;
  q.reserve(csp.size());
  for (const Vec3& c : csp) q.push_back((inv * c).cast<float>());
  moving_index_->Nearest(q, nn, d2);
}

// Mean distance (pixels at the subject, capped) of unexplained CSPs to the moving part at g.
double ExerciseEstimator::CspScore(const Rigid3d& g, const std::vector<Vec3>& csp) const {
  if (csp.empty() || !moving_index_ || moving_ids_.empty()) return 0.0;
  std::vector<int> nn;
  std::vector<float> d2;
  NearestMoving(g, csp, &nn, &d2);
  double sum = 0;
  for (float d : d2) sum += std::min(std::sqrt(static_cast<double>(d)) / metres_per_px_, static_cast<double>(cap_px_));
  return sum / csp.size();
}

// Point-to-plane terms of the unexplained CSPs against their nearest moving points at g, in
// pixels at the subject; their weight balances them against the `forward` silhouette terms.
void ExerciseEstimator::AddCspTerms(const Rigid3d& g, const std::vector<Vec3>& csp, int forward, const MotionBlocks& blocks) const {
  if (csp.empty() || !moving_index_ || moving_ids_.empty() || options_.csp_weight <= 0) return;
  std::vector<int> nn;
  std::vector<float> d2;
  NearestMoving(g, csp, &nn, &d2);
  const double w = options_.csp_weight * std::sqrt(static_cast<double>(forward) / csp.size()) / metres_per_px_;
  for (size_t j = 0; j < csp.size(); ++j) {
    if (nn[j] < 0) continue;
    const int i = moving_ids_[nn[j]];
    SurfaceResidual r;
    r.h0 = csp[j];
    r.m = points_[i];
    r.n = normals_[i];
    r.weight = w;
    blocks.Add(r, new ceres::CauchyLoss(1.0));
  }
}

double ExerciseEstimator::ScoreMoving(int t, const Rigid3d& g, const std::vector<int>& fwd, const Pixels& un, const std::vector<int>& cover,
                                      const std::vector<Vec3>& csp) const {
  const Rigid3d m = base_motion_[t] * g;
  double f = 0;
  for (int i : fwd) f += PointCost(cams_, frames_[t], m * points_[i], cap_px_);
  f /= std::max<size_t>(fwd.size(), 1);
  f += options_.color_weight * ColorScore(t, g, fwd);
  f += options_.csp_weight * CspScore(g, csp);
  std::vector<std::vector<int>> match;
  std::vector<std::vector<double>> dist;
  MatchPixels(un, ProjectMoving(t, g, cover), &match, &dist);
  double rv = 0;
  int n = 0;
  for (const auto& dk : dist) {
    for (double d : dk) rv += std::min(d, static_cast<double>(cap_px_)), ++n;
  }
  return n > 0 ? f + options_.reverse_weight * rv / n : f;
}

// Pixel terms of frame t at the motion g: each unexplained pixel with the moving point projecting
// nearest to it. Their weight balances them against the `forward` silhouette terms.
void ExerciseEstimator::AddPixelTerms(int t, const Rigid3d& g, const Pixels& un, const std::vector<int>& cover, int forward,
                                      const MotionBlocks& blocks) const {
  std::vector<std::vector<int>> match;
  std::vector<std::vector<double>> dist;
  MatchPixels(un, ProjectMoving(t, g, cover), &match, &dist);
  int n = 0;
  for (const auto& mk : match) n += static_cast<int>(mk.size());
  if (n == 0) return;
  const double w = options_.reverse_weight * std::sqrt(static_cast<double>(forward) / n);
  for (size_t k = 0; k < un.size(); ++k) {
    for (size_t j = 0; j < un[k].size(); ++j) {
      if (match[k][j] < 0) continue;
      PixelResidual r;
      r.cam = &cams_[k];
      r.post = base_motion_[t];
      r.y = points_[cover[match[k][j]]];
      r.u = un[k][j];
      r.weight = w;
      blocks.Add(r, new ceres::HuberLoss(3.0));
    }
  }
}

ExerciseEstimator::MovingSets ExerciseEstimator::SetsFor(int t) const {
  MovingSets s;
  s.mov = FitPoints();
  s.fwd = Spread(s.mov, options_.moving_points);
  s.fwd_small = Spread(s.mov, std::max(50, options_.moving_points / 3));
  s.un = Unexplained(t, 60);
  s.un_small.resize(s.un.size());
  for (size_t k = 0; k < s.un.size(); ++k) {
    for (int j : Spread(AllIndices(s.un[k].size()), 20)) s.un_small[k].push_back(s.un[k][j]);
  }
  s.csp = UnexplainedCsps(t, 400);
  for (int j : Spread(AllIndices(s.csp.size()), 100)) s.csp_small.push_back(s.csp[j]);
  return s;
}

// Silhouettes of a limb tie between a swing and the same swing with a twist about the limb's axis;
// exercises move smoothly, so among equals the motion nearest the previous frame's wins.
double ExerciseEstimator::Smooth(const Rigid3d& g, const Rigid3d& previous) const {
  return options_.smooth_px_per_deg * RotationToAngleAxis(g.rotation * previous.rotation.transpose()).norm() * 180.0 / M_PI;
}

std::vector<double> ExerciseEstimator::ScoreCandidates(int t, const MovingSets& s, const std::vector<Rigid3d>& candidates,
                                                       const Rigid3d& previous) const {
  std::vector<double> score(candidates.size());
  ParallelFor(
      static_cast<int>(candidates.size()),
      [&](int c) { score[c] = ScoreMoving(t, candidates[c], s.fwd_small, s.un_small, s.fwd_small, s.csp_small) + Smooth(candidates[c], previous); },
      options_.threads);
  return score;
}

// The moving part's motion in frame t, relative to the rest: the candidates scored, the best few
// refined in Ceres (silhouettes forward, unexplained silhouette pixels backward), the best kept.
Rigid3d ExerciseEstimator::AlignMoving(int t, const std::vector<Rigid3d>& candidates, const Rigid3d& previous, bool slides, bool twists) const {
  const MovingSets sets = SetsFor(t);
  const std::vector<int>& fwd = sets.fwd;
  // A motion's score on the full sets (the search's are the small ones).
  auto full_score = [&](const Rigid3d& g) { return ScoreMoving(t, g, fwd, sets.un, fwd, sets.csp) + Smooth(g, previous); };
  const std::vector<double> score = ScoreCandidates(t, sets, candidates, previous);
  std::vector<int> order = AllIndices(candidates.size());
  std::sort(order.begin(), order.end(), [&](int a, int b) { return score[a] < score[b]; });
  const int refine = std::min<int>(2, order.size());

  auto refine_one = [&](Rigid3d g) {
    for (int round = 0; round < 2; ++round) {
      double w[3], tt[3];
      MotionAboutParams(g, turn_centre_, w, tt);
      ceres::Problem problem;
      const MotionBlocks blocks = MotionBlocks::Free(&problem, turn_centre_, w, tt);
      const int forward = static_cast<int>(fwd.size() * cams_.size());
      AddSilhouetteTerms(t, base_motion_[t], fwd, blocks);
      AddPixelTerms(t, g, sets.un, fwd, forward, blocks);
      AddColorTerms(t, g, fwd, forward, blocks);
      AddCspTerms(g, sets.csp, forward, blocks);
      ceres::Solver::Summary s;
      ceres::Solve(ExerciseSolverOptions(options_.solver_iterations), &problem, &s);
      g = MotionAbout(Vec3(w[0], w[1], w[2]), turn_centre_, Vec3(tt[0], tt[1], tt[2]));
    }
    return g;
  };
  std::vector<Rigid3d> refined(refine);
  std::vector<double> final_score(refine);
  ParallelFor(
      refine,
      [&](int s) {
        refined[s] = refine_one(candidates[order[s]]);
        final_score[s] = full_score(refined[s]);
      },
      options_.threads);
  int best = 0;
  for (int s = 1; s < refine; ++s) {
    if (final_score[s] < final_score[best]) best = s;
  }
  // A limb's silhouettes hardly change when it slides along its own axis or twists about it, and
  // the skin near the joint (which moves with both sides) pulls it in: such moves of the best,
  // scored, and the best of them refined when it scores better.
  // The limb's axis: the long axis of its points through their mean.
  const Vec3 bone = LongAxisOf(sets.mov);
  Vec3 mean = Vec3::Zero();
  for (int i : sets.mov) mean += points_[i];
  mean /= std::max<size_t>(sets.mov.size(), 1);
  for (int pass = 0; pass < (slides || twists ? 2 : 0); ++pass) {
    std::vector<Rigid3d> var;
    if (slides) {
      for (double d : {-0.04, -0.03, -0.02, -0.01, 0.01, 0.02, 0.03, 0.04})
        var.push_back(refined[best] * Rigid3d(Eigen::Matrix3d::Identity(), d * bone));
    }
    if (twists) {
      for (double a : {-30.0, -20.0, -10.0, -5.0, 5.0, 10.0, 20.0, 30.0}) var.push_back(refined[best] * MotionAbout(bone * a * M_PI / 180, mean));
    }
    std::vector<double> vs(var.size());
    ParallelFor(
        static_cast<int>(var.size()), [&](int v) { vs[v] = full_score(var[v]); }, options_.threads);
    const int vb = static_cast<int>(std::min_element(vs.begin(), vs.end()) - vs.begin());
    // Taken only when clearly better (1 %): where the score is flat, noise must not move the limb.
    const double bar = 0.99 * final_score[best];
    if (vs[vb] >= bar) break;
    const Rigid3d g = refine_one(var[vb]);
    const double gs = full_score(g);
    if (gs >= bar) break;
    refined[best] = g;
    final_score[best] = gs;
  }
  return refined[best];
}

}  // namespace mmt::model
