#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <numeric>

#include "csp_residuals.h"
#include "mmt/align/strategy.h"
#include "mmt/core/error.h"
#include "mmt/core/motion_about.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"
#include "mmt/core/timer.h"
#include "strategies_internal.h"

namespace mmt::align {
namespace {

// r = n . (M p - q) / scale: point-to-plane distance to a FLANN correspondence.
struct PointToPlaneResidual {
  PointToPlaneResidual(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& n, double scale, const Eigen::Vector3d& c,
                       bool inverse)
      : p(p), q(q), n(n), c(c), inv_scale(1.0 / scale), inverse(inverse) {}
  template <typename T>
  bool operator()(const T* w, const T* t, T* r) const {
    const T x[3] = {T(p.x()), T(p.y()), T(p.z())};
    T y[3];
    Transform(w, t, c, inverse, x, y);
    r[0] = (T(n.x()) * (y[0] - T(q.x())) + T(n.y()) * (y[1] - T(q.y())) + T(n.z()) * (y[2] - T(q.z()))) * T(inv_scale);
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& n, double scale,
                                     const Eigen::Vector3d& c, bool inverse) {
    return new ceres::AutoDiffCostFunction<PointToPlaneResidual, 1, 3, 3>(new PointToPlaneResidual(p, q, n, scale, c, inverse));
  }
  Eigen::Vector3d p, q, n, c;
  double inv_scale;
  bool inverse;
};

// M = (R, c + t - R c) for the parameters (w, t) about the centre c (core/motion_about.h).
Rigid3d FromParams(const double* w, const double* t, const Eigen::Vector3d& c) {
  return MotionAbout(Eigen::Vector3d(w[0], w[1], w[2]), c, Eigen::Vector3d(t[0], t[1], t[2]));
}

ceres::Solver::Options SolverOptions(const AlignOptions& o) {
  ceres::Solver::Options s;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = o.max_solver_iterations;
  s.num_threads = ThreadCount(o.threads);
  s.logging_type = ceres::SILENT;
  s.function_tolerance = 1e-8;
  s.parameter_tolerance = 1e-10;
  return s;
}

// Per-frame interpolators over distance transforms and colour images.
struct FrameInterp {
  std::vector<std::unique_ptr<DistanceGrid>> dt_grid;
  std::vector<std::unique_ptr<DistanceInterp>> dt;
  std::vector<std::unique_ptr<ColorGrid>> color_grid;
  std::vector<std::unique_ptr<ColorInterp>> color;
  explicit FrameInterp(const FrameObservation& f) {
    for (const auto& d : f.distance) {
      dt_grid.push_back(std::make_unique<DistanceGrid>(d.data.data(), 0, d.height, 0, d.width));
      dt.push_back(std::make_unique<DistanceInterp>(*dt_grid.back()));
    }
    for (const auto& c : f.colors) {
      color_grid.push_back(std::make_unique<ColorGrid>(c.data.data(), 0, c.height, 0, c.width));
      color.push_back(std::make_unique<ColorInterp>(*color_grid.back()));
    }
  }
};

bool InImage(const capture::Camera& cam, const Eigen::Vector3d& p, Eigen::Vector2d* px, double* z) {
  return cam.Project(p, px, z) && px->x() >= 1 && px->y() >= 1 && px->x() < cam.width - 2 && px->y() < cam.height - 2;
}

bool Visible(const FrameObservation& f, int k, const Eigen::Vector3d& p, double tol) {
  Eigen::Vector2d px;
  double z;
  if (!InImage(f.cameras[k], p, &px, &z)) return false;
  const int x = static_cast<int>(std::floor(px.x() + 0.5)), y = static_cast<int>(std::floor(px.y() + 0.5));
  return z <= f.depth[k].at(x, y) + tol;
}

// ---------------------------------------------------------------------------------------------

class IcpPoint : public Strategy {
 public:
  std::string name() const override { return "icp_point"; }
  std::string description() const override { return "ICP point-to-point on surface voxels (FLANN, Kabsch, trimmed)"; }

 protected:
  LocalResult Solve(const FrameObservation& from, const FrameObservation& to, const Rigid3d& start, const AlignOptions& o, PairCache& cache,
                    std::vector<std::pair<std::string, double>>* ms) const override {
    Timer t;
    const SurfaceIndex& index = cache.To();
    double build = t.ElapsedMs(), match = 0, solve = 0;
    const std::vector<int> sel = Subsample(static_cast<int>(from.surface.points.size()), o.max_points);
    LocalResult r;
    r.motion = start;
    if (sel.empty()) {
      ms->emplace_back("index", build);
      return r;
    }
    std::vector<Eigen::Vector3f> q(sel.size());
    std::vector<int> idx;
    std::vector<float> d2;
    double trim = 0;
    auto cost = [&](const Rigid3d& m, bool update_trim) {
      for (size_t i = 0; i < sel.size(); ++i) q[i] = (m * from.surface.points[sel[i]].cast<double>()).cast<float>();
      index.Nearest(q, &idx, &d2);
      std::vector<float> sorted = d2;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      if (update_trim) trim = std::max(9.0 * sorted[sorted.size() / 2], 4.0 * to.hull.voxel * to.hull.voxel);
      double c = 0;
      for (float d : d2) c += std::min<double>(d, trim);
      return c / std::max<size_t>(1, d2.size());
    };
    Timer tm;
    r.initial_cost = cost(r.motion, true);
    match += tm.ElapsedMs();
    const int max_it = std::max(10, o.outer_iterations * 10);
    for (int it = 0; it < max_it; ++it) {
      ++r.iterations;
      tm.Reset();
      Eigen::Matrix3Xd a(3, sel.size()), b(3, sel.size());
      int n = 0;
      for (size_t i = 0; i < sel.size(); ++i) {
        if (idx[i] < 0 || d2[i] > trim) continue;
        a.col(n) = from.surface.points[sel[i]].cast<double>();
        b.col(n) = to.surface.points[idx[i]].cast<double>();
        ++n;
      }
      if (n < 3) break;
      const Eigen::Matrix4d m = Eigen::umeyama(a.leftCols(n), b.leftCols(n), false);
      const Rigid3d next(m.topLeftCorner<3, 3>(), m.topRightCorner<3, 1>());
      solve += tm.ElapsedMs();
      const double change = RotationAngleBetween(next.rotation, r.motion.rotation) + (next.translation - r.motion.translation).norm();
      r.motion = next;
      tm.Reset();
      r.final_cost = cost(r.motion, it < 3);
      match += tm.ElapsedMs();
      if (change < 1e-7) break;
    }
    if (r.iterations == 0) r.final_cost = r.initial_cost;
    ms->emplace_back("index", build);
    ms->emplace_back("correspondences", match);
    ms->emplace_back("solve", solve);
    return r;
  }
};

class IcpPlane : public Strategy {
 public:
  std::string name() const override { return "icp_plane"; }
  std::string description() const override { return "ICP point-to-plane on surface voxels, FLANN correspondences in Ceres (Huber)"; }

 protected:
  LocalResult Solve(const FrameObservation& from, const FrameObservation& to, const Rigid3d& start, const AlignOptions& o, PairCache& cache,
                    std::vector<std::pair<std::string, double>>* ms) const override {
    Timer t;
    const SurfaceIndex& index = cache.To();
    double build = t.ElapsedMs(), match = 0, solve = 0;
    const std::vector<int> sel = Subsample(static_cast<int>(from.surface.points.size()), o.max_points);
    LocalResult r;
    const Eigen::Vector3d centre = hull::SurfaceCentroid(from.surface);
    double w[3], tr[3];
    MotionAboutParams(start, centre, w, tr);
    const double scale = to.hull.voxel;
    std::vector<Eigen::Vector3f> q(sel.size());
    std::vector<int> idx;
    std::vector<float> d2;
    for (int outer = 0; outer < std::max(1, o.outer_iterations * 2); ++outer) {
      Timer tm;
      const Rigid3d m = FromParams(w, tr, centre);
      for (size_t i = 0; i < sel.size(); ++i) q[i] = (m * from.surface.points[sel[i]].cast<double>()).cast<float>();
      index.Nearest(q, &idx, &d2);
      match += tm.ElapsedMs();
      tm.Reset();
      ceres::Problem problem;
      for (size_t i = 0; i < sel.size(); ++i) {
        if (idx[i] < 0) continue;
        problem.AddResidualBlock(PointToPlaneResidual::Create(from.surface.points[sel[i]].cast<double>(), to.surface.points[idx[i]].cast<double>(),
                                                              to.surface.normals[idx[i]].cast<double>(), scale, centre, false),
                                 new ceres::HuberLoss(2.0), w, tr);
      }
      if (problem.NumResidualBlocks() == 0) break;
      ceres::Solver::Summary s;
      ceres::Solve(SolverOptions(o), &problem, &s);
      solve += tm.ElapsedMs();
      if (outer == 0) r.initial_cost = s.initial_cost / problem.NumResidualBlocks();
      r.final_cost = s.final_cost / problem.NumResidualBlocks();
      r.iterations += static_cast<int>(s.iterations.size());
    }
    r.motion = FromParams(w, tr, centre);
    ms->emplace_back("index", build);
    ms->emplace_back("correspondences", match);
    ms->emplace_back("solve", solve);
    return r;
  }
};

// Silhouette (and optionally colour) constancy of CSPs, both directions.
class CspAlign : public Strategy {
 public:
  explicit CspAlign(bool color) : color_(color) {}
  std::string name() const override { return color_ ? "csp" : "silhouette"; }
  std::string description() const override {
    return color_ ? "Cheung's SFSAT: CSP silhouette + colour terms, both directions, FLANN point-to-plane, in Ceres"
                  : "CSPs inside the other frame's silhouettes (distance transforms), both directions, in Ceres";
  }
  bool uses_csps() const override { return true; }

 protected:
  LocalResult Solve(const FrameObservation& from, const FrameObservation& to, const Rigid3d& start, const AlignOptions& o, PairCache& cache,
                    std::vector<std::pair<std::string, double>>* ms) const override {
    if (from.csps.empty() || to.csps.empty()) throw Error(name() + " alignment needs the CSPs of both frames");
    Timer t;
    const FrameInterp fi(from), ti(to);
    const SurfaceIndex* to_index = nullptr;
    const SurfaceIndex* from_index = nullptr;
    if (color_ && o.point_weight > 0) {
      to_index = &cache.To();
      from_index = &cache.From();
    }
    double setup = t.ElapsedMs(), build = 0, solve = 0;
    auto select = [&](const FrameObservation& f) {
      std::vector<int> good;
      for (size_t i = 0; i < f.csps.size(); ++i) {
        const hull::Csp& c = f.csps[i];
        if (c.edge_length <= o.max_edge_m && c.variance <= o.max_csp_std * o.max_csp_std) good.push_back(static_cast<int>(i));
      }
      std::vector<int> out;
      for (int k : Subsample(static_cast<int>(good.size()), o.max_points)) out.push_back(good[k]);
      return out;
    };
    const std::vector<int> sel_f = select(from), sel_t = select(to);
    LocalResult r;
    const Eigen::Vector3d centre = hull::SurfaceCentroid(from.surface);
    double w[3], tr[3];
    MotionAboutParams(start, centre, w, tr);
    const double tol = 2.0 * to.hull.voxel;
    for (int outer = 0; outer < std::max(1, o.outer_iterations); ++outer) {
      Timer tm;
      const Rigid3d m = FromParams(w, tr, centre), mi = m.Inverse();
      ceres::Problem::Options po;
      ceres::Problem problem(po);
      int blocks = 0;
      // Points of `src` carried into `dst` by `map`: inside dst's silhouettes, and (with colour)
      // the colour of every dst camera that sees them.
      auto add = [&](const FrameObservation& src, const std::vector<int>& sel, const FrameObservation& dst, const FrameInterp& dst_i,
                     const Rigid3d& map, bool inverse, const SurfaceIndex* dst_index) {
        std::vector<Eigen::Vector3f> moved;
        for (int i : sel) {
          const Eigen::Vector3d p = src.csps[i].point.cast<double>();
          const Eigen::Vector3d q = map * p;
          moved.push_back(q.cast<float>());
          const double edge = o.edge_scale_m > 0 ? src.csps[i].edge_length / o.edge_scale_m : 0.0;
          const double wt = 1.0 / (1.0 + edge * edge);
          for (size_t k = 0; k < dst.cameras.size(); ++k) {
            Eigen::Vector2d px;
            double z;
            if (!InImage(dst.cameras[k], q, &px, &z)) continue;
            problem.AddResidualBlock(new SilhouetteCost(&dst.cameras[k], dst_i.dt[k].get(), p, centre, inverse),
                                     new ceres::ScaledLoss(new ceres::HuberLoss(1.0), wt, ceres::TAKE_OWNERSHIP), w, tr);
            ++blocks;
            if (color_ && Visible(dst, static_cast<int>(k), q, tol)) {
              const Eigen::Vector3d c(src.csps[i].color[0], src.csps[i].color[1], src.csps[i].color[2]);
              problem.AddResidualBlock(new ColorCost(&dst.cameras[k], dst_i.color[k].get(), p, c, o.color_sigma, centre, inverse),
                                       new ceres::ScaledLoss(new ceres::CauchyLoss(1.0), o.color_weight * wt, ceres::TAKE_OWNERSHIP), w, tr);
              ++blocks;
            }
          }
        }
        if (dst_index) {
          std::vector<int> idx;
          std::vector<float> d2;
          dst_index->Nearest(moved, &idx, &d2);
          for (size_t n = 0; n < sel.size(); ++n) {
            if (idx[n] < 0) continue;
            problem.AddResidualBlock(PointToPlaneResidual::Create(src.csps[sel[n]].point.cast<double>(), dst.surface.points[idx[n]].cast<double>(),
                                                                  dst.surface.normals[idx[n]].cast<double>(), 0.006, centre, inverse),
                                     new ceres::ScaledLoss(new ceres::HuberLoss(1.0), o.point_weight, ceres::TAKE_OWNERSHIP), w, tr);
            ++blocks;
          }
        }
      };
      add(from, sel_f, to, ti, m, false, to_index);
      add(to, sel_t, from, fi, mi, true, from_index);
      build += tm.ElapsedMs();
      if (blocks == 0) break;
      tm.Reset();
      ceres::Solver::Summary s;
      ceres::Solve(SolverOptions(o), &problem, &s);
      solve += tm.ElapsedMs();
      if (outer == 0) r.initial_cost = s.initial_cost / blocks;
      r.final_cost = s.final_cost / blocks;
      r.iterations += static_cast<int>(s.iterations.size());
    }
    r.motion = FromParams(w, tr, centre);
    ms->emplace_back("setup", setup);
    ms->emplace_back("residuals", build);
    ms->emplace_back("solve", solve);
    return r;
  }

 private:
  bool color_;
};

}  // namespace

double AlignSummary::TotalMs() const {
  double s = 0;
  for (const auto& [k, v] : phase_ms) s += v;
  return s;
}

std::string AlignSummary::BriefReport() const {
  char buf[256];
  const Eigen::Vector3d w = RotationToAngleAxis(motion.rotation);
  std::snprintf(buf, sizeof(buf), "%s: %d starts, best %d, %d iterations, cost %.4g -> %.4g, rotation %.3f deg, %.1f ms%s", strategy.c_str(), starts,
                best_start, iterations, initial_cost, final_cost, w.norm() * 180 / M_PI, TotalMs(), ambiguous ? " (AMBIGUOUS)" : "");
  return buf;
}

std::string AlignSummary::FullReport() const {
  std::string s = BriefReport() + "\n";
  for (const auto& [k, v] : requested) s += "  requested " + k + " = " + v + "\n";
  for (const auto& [k, v] : used) s += "  used " + k + " = " + v + "\n";
  char buf[160];
  for (size_t i = 0; i < start_costs.size(); ++i) {
    std::snprintf(buf, sizeof(buf), "  start %zu: cost %.5g, rotation %.3f deg\n", i, start_costs[i],
                  RotationToAngleAxis(start_motions[i].rotation).norm() * 180 / M_PI);
    s += buf;
  }
  for (const auto& [k, v] : phase_ms) {
    std::snprintf(buf, sizeof(buf), "  %s: %.1f ms\n", k.c_str(), v);
    s += buf;
  }
  if (ambiguous) {
    std::snprintf(buf, sizeof(buf), "  ambiguous: starts %.1f deg apart end within %.0f%% of the best cost\n", ambiguity_spread_deg,
                  100.0 * (ambiguity_cost_ratio - 1.0));
    s += buf;
  }
  if (!message.empty()) s += "  " + message + "\n";
  return s;
}

Rigid3d YawAbout(const Eigen::Vector3d& c, double yaw) {
  const Eigen::Matrix3d r = AxisRotation(2, yaw);
  return Rigid3d(r, c - r * c);
}

AlignSummary Strategy::Align(const FrameObservation& from, const FrameObservation& to, const AlignOptions& o) const {
  AlignSummary s;
  s.strategy = name();
  s.ambiguity_cost_ratio = o.ambiguity_cost_ratio;
  char buf[64];
  std::string yaws;
  for (double y : o.start_yaws_deg) {
    std::snprintf(buf, sizeof(buf), "%s%g", yaws.empty() ? "" : ",", y);
    yaws += buf;
  }
  s.requested = {{"start_yaws_deg", yaws.empty() ? "0" : yaws},
                 {"max_points", std::to_string(o.max_points)},
                 {"outer_iterations", std::to_string(o.outer_iterations)},
                 {"max_solver_iterations", std::to_string(o.max_solver_iterations)},
                 {"start_points", std::to_string(o.start_points)}};
  const std::vector<double> starts = o.start_yaws_deg.empty() ? std::vector<double>{0.0} : o.start_yaws_deg;
  const int points = static_cast<int>(uses_csps() ? std::min(from.csps.size(), to.csps.size()) : from.surface.points.size());
  s.used = {{"start_yaws_deg", yaws.empty() ? "0" : yaws},
            {"max_points", std::to_string(std::min(points, o.max_points > 0 ? o.max_points * points_per_budget() : points))},
            {"outer_iterations", std::to_string(std::max(1, o.outer_iterations))},
            {"max_solver_iterations", std::to_string(o.max_solver_iterations)}};
  const Eigen::Vector3d centre = o.initial * hull::SurfaceCentroid(from.surface);
  PairCache cache(from, to);
  auto accumulate = [&](const std::vector<std::pair<std::string, double>>& ms) {
    for (const auto& [name, v] : ms) {
      bool found = false;
      for (auto& [n2, v2] : s.phase_ms) {
        if (n2 == name) {
          v2 += v;
          found = true;
        }
      }
      if (!found) s.phase_ms.emplace_back(name, v);
    }
  };
  // Short solves from every start on a subsample, then the best refined with the full settings.
  AlignOptions quick = o;
  quick.max_points = o.start_points;
  quick.outer_iterations = 1;
  quick.max_solver_iterations = o.start_solver_iterations;
  AlignOptions refine = o;
  refine.point_weight = o.final_point_weight;
  const AlignOptions& first = starts.size() > 1 ? quick : refine;
  double best = std::numeric_limits<double>::infinity();
  Rigid3d best_start_motion = o.initial;
  for (size_t k = 0; k < starts.size(); ++k) {
    const Rigid3d start = YawAbout(centre, starts[k] * M_PI / 180.0) * o.initial;
    std::vector<std::pair<std::string, double>> ms;
    const LocalResult r = Solve(from, to, start, first, cache, &ms);
    accumulate(ms);
    s.iterations += r.iterations;
    s.start_costs.push_back(r.final_cost);
    s.start_motions.push_back(r.motion);
    if (r.final_cost < best) {
      best = r.final_cost;
      s.best_start = static_cast<int>(k);
      best_start_motion = r.motion;
      s.motion = r.motion;
      s.initial_cost = r.initial_cost;
      s.final_cost = r.final_cost;
    }
  }
  if (starts.size() > 1) {
    std::vector<std::pair<std::string, double>> ms;
    const LocalResult r = Solve(from, to, best_start_motion, refine, cache, &ms);
    accumulate(ms);
    s.iterations += r.iterations;
    s.motion = r.motion;
    // The refinement's own objective (all points, final weights), from the best start's end.
    s.initial_cost = r.initial_cost;
    s.final_cost = r.final_cost;
  }
  s.starts = static_cast<int>(starts.size());
  // A start that ends nearly as well as the best, but with a clearly different rotation, means the
  // data cannot tell the two apart.
  for (size_t k = 0; k < s.start_costs.size(); ++k) {
    if (static_cast<int>(k) == s.best_start) continue;
    if (s.start_costs[k] <= o.ambiguity_cost_ratio * best + 1e-12) {
      const double apart = RotationAngleBetween(s.start_motions[k].rotation, s.motion.rotation) * 180 / M_PI;
      if (apart > o.ambiguity_deg) {
        s.ambiguous = true;
        s.ambiguity_spread_deg = std::max(s.ambiguity_spread_deg, apart);
      }
    }
  }
  if (s.ambiguous) {
    std::snprintf(buf, sizeof(buf), "ambiguous: starts %.1f deg apart reach the same cost", s.ambiguity_spread_deg);
    s.message = buf;
  }
  return s;
}

std::unique_ptr<Strategy> MakeStrategy(const std::string& name) {
  if (name == "icp_point") return std::make_unique<IcpPoint>();
  if (name == "icp_plane") return std::make_unique<IcpPlane>();
  if (name == "silhouette") return std::make_unique<CspAlign>(false);
  if (name == "csp") return std::make_unique<CspAlign>(true);
  if (name == "gicp") return MakeGicpStrategy();
  std::string list;
  for (const auto& [n, d] : ListStrategies()) list += (list.empty() ? "" : ", ") + n;
  throw Error("unknown alignment strategy '" + name + "' (known: " + list + ")");
}

std::vector<std::pair<std::string, std::string>> ListStrategies() {
  std::vector<std::pair<std::string, std::string>> out;
  for (const char* n : {"icp_point", "icp_plane", "silhouette", "csp", "gicp"}) out.emplace_back(n, MakeStrategy(n)->description());
  return out;
}

}  // namespace mmt::align
