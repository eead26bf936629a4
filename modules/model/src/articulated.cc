#include "mmt/model/articulated.h"

#include <ceres/ceres.h>
#include <ceres/cubic_interpolation.h>
#include <ceres/rotation.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <functional>
#include <numeric>

#include "mmt/align/nearest.h"
#include "mmt/align/observation.h"
#include "mmt/body/body_model.h"
#include "mmt/core/error.h"
#include "mmt/core/motion_about.h"
#include "mmt/core/parallel.h"
#include "mmt/core/rotation.h"
#include "mmt/core/timer.h"
#include "mmt/hull/csp.h"
#include "mmt/model/turntable.h"

namespace mmt::model {
namespace {

using Grid = ceres::Grid2D<float, 1>;
using Interp = ceres::BiCubicInterpolator<Grid>;
using ColorGrid = ceres::Grid2D<uint8_t, 3>;
using ColorInterp = ceres::BiCubicInterpolator<ColorGrid>;
using Vec3 = Eigen::Vector3d;

// What the estimate sees of one frame: distance transforms of the silhouettes (with bicubic
// interpolators for Ceres), and for the first frame the surface voxels of its visual hull.
struct Frame {
  std::vector<Image8> masks;
  std::vector<ImageF> dt;
  std::vector<std::unique_ptr<Grid>> grid;
  std::vector<std::unique_ptr<Interp>> interp;
  std::vector<Image8> colors;
  std::vector<std::unique_ptr<ColorGrid>> color_grid;
  std::vector<std::unique_ptr<ColorInterp>> color;
  std::vector<Eigen::Vector3f> hull;
  std::vector<Vec3> csp;  // Colored Surface Points: points on the true surface, from silhouette edges and colour
};

// Up to `max` indices spread evenly over `from`.
std::vector<int> Spread(const std::vector<int>& from, int max) {
  if (max <= 0 || static_cast<int>(from.size()) <= max) return from;
  std::vector<int> out(max);
  for (int i = 0; i < max; ++i) out[i] = from[static_cast<size_t>(static_cast<int64_t>(i) * from.size() / max)];
  return out;
}

std::vector<int> AllIndices(size_t n) {
  std::vector<int> v(n);
  std::iota(v.begin(), v.end(), 0);
  return v;
}

// Capped silhouette distance (pixels) of a point in one camera, or -1 when it leaves the image.
float SilhouetteCost(const capture::Camera& cam, const ImageF& dt, const Vec3& p, float cap) {
  Eigen::Vector2d px;
  double z = 0;
  if (!cam.Project(p, &px, &z) || z <= 0) return -1.0f;
  const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
  if (x < 0 || y < 0 || x >= dt.width || y >= dt.height) return -1.0f;
  return std::min(dt.at(x, y), cap);
}

// Mean over the cameras that see it (0 when none does).
float PointCost(const std::vector<capture::Camera>& cams, const Frame& f, const Vec3& p, float cap) {
  float sum = 0;
  int n = 0;
  for (size_t k = 0; k < cams.size(); ++k) {
    const float c = SilhouetteCost(cams[k], f.dt[k], p, cap);
    if (c < 0) continue;
    sum += c;
    ++n;
  }
  return n > 0 ? sum / n : 0.0f;
}

// One residual of the moving part's motion G y = R(w) (y - c) + c + t, seen through the fixed
// motion `post` of the rest (y_t = post G y):
//   forward: a model point y must project inside the frame's silhouettes, r = DT(pi(post G y));
//   hull:    a hull point h of the frame must lie on the model,
//            r = n . (G^-1 post^-1 h - m) for its nearest model point m (normal n);
//   pixel:   a silhouette pixel u the rest does not explain is covered by the part,
//            r = pi(post G y) - u for the model point y that projects nearest to it;
//   colour:  a model point keeps its colour in a camera that faces it, r = (I(pi(post G y)) - c) / sigma.
// Three residuals each (the others left at zero).
enum TermKind { kDistance, kHull, kPixel, kColor };
struct Term {
  const capture::Camera* cam = nullptr;
  const Interp* dt = nullptr;
  const ColorInterp* image = nullptr;   // colour: the frame's image
  Vec3 color = Vec3::Zero();             // colour: the point's, 8-bit levels
  Rigid3d post;
  Vec3 y = Vec3::Zero();                 // forward: the model point
  Vec3 h0 = Vec3::Zero(), m = Vec3::Zero(), n = Vec3::Zero();  // reverse: post^-1 h, its match, normal
  Eigen::Vector2d u = Eigen::Vector2d::Zero();  // pixel: the silhouette pixel
  Vec3 c0 = Vec3::Zero();                // fixed centre of the free motion
  TermKind kind = kDistance;
  double weight = 1.0;

  template <typename T>
  bool Eval(const T* w, const T* c, const T* t, T* r) const {
    if (kind != kHull) {
      const T d[3] = {T(y.x()) - c[0], T(y.y()) - c[1], T(y.z()) - c[2]};
      T q[3];
      ceres::AngleAxisRotatePoint(w, d, q);
      const Eigen::Matrix<T, 3, 1> g(q[0] + c[0] + t[0], q[1] + c[1] + t[1], q[2] + c[2] + t[2]);
      const Eigen::Matrix<T, 3, 1> x = post.rotation.cast<T>() * g + post.translation.cast<T>();
      const Eigen::Matrix<T, 2, 1> px = capture::ProjectToPixel<T>(*cam, x);
      if (kind == kDistance) {
        dt->Evaluate(px.y(), px.x(), r);
        r[0] *= T(weight);
        r[1] = r[2] = T(0);
      } else if (kind == kPixel) {
        r[0] = (px.x() - T(u.x())) * T(weight);
        r[1] = (px.y() - T(u.y())) * T(weight);
        r[2] = T(0);
      } else {
        T v[3];
        image->Evaluate(px.y(), px.x(), v);
        for (int k = 0; k < 3; ++k) r[k] = (v[k] - T(color[k])) * T(weight);
      }
    } else {
      const T d[3] = {T(h0.x()) - c[0] - t[0], T(h0.y()) - c[1] - t[1], T(h0.z()) - c[2] - t[2]};
      const T wn[3] = {-w[0], -w[1], -w[2]};
      T z[3];
      ceres::AngleAxisRotatePoint(wn, d, z);
      T s = T(0);
      for (int k = 0; k < 3; ++k) s += T(n[k]) * (z[k] + c[k] - T(m[k]));
      r[0] = s * T(weight);
      r[1] = r[2] = T(0);
    }
    return true;
  }
};

// Free motion about a fixed centre: blocks (w, t).
struct FreeTerm : Term {
  template <typename T>
  bool operator()(const T* w, const T* t, T* r) const {
    const T c[3] = {T(c0.x()), T(c0.y()), T(c0.z())};
    return Eval(w, c, t, r);
  }
};
// A ball joint: rotation about the shared centre, blocks (c, w).
struct BallTerm : Term {
  template <typename T>
  bool operator()(const T* c, const T* w, T* r) const {
    const T t[3] = {T(0), T(0), T(0)};
    return Eval(w, c, t, r);
  }
};
// A hinge: rotation by theta about the shared axis a = cos(phi) e1 + sin(phi) e2 through the shared
// centre, blocks (c, phi, theta). The axis stays perpendicular to the part's long axis (e1, e2 span
// the plane normal to it): silhouettes of a limb hardly show its twist about its own axis, which
// would otherwise tilt the hinge towards the bone.
struct HingeTerm : Term {
  Vec3 e1 = Vec3::UnitX(), e2 = Vec3::UnitY();
  template <typename T>
  bool operator()(const T* c, const T* phi, const T* theta, T* r) const {
    const T ca = cos(phi[0]), sa = sin(phi[0]);
    T w[3];
    for (int k = 0; k < 3; ++k) w[k] = (ca * T(e1[k]) + sa * T(e2[k])) * theta[0];
    const T t[3] = {T(0), T(0), T(0)};
    return Eval(w, c, t, r);
  }
};

// Weak prior of the joint centre: (c - prior) / sigma.
struct CentrePrior {
  Vec3 prior;
  double inv_sigma;
  template <typename T>
  bool operator()(const T* c, T* r) const {
    for (int k = 0; k < 3; ++k) r[k] = (c[k] - T(prior[k])) * T(inv_sigma);
    return true;
  }
};

ceres::Solver::Options Solver(int iterations) {
  ceres::Solver::Options s;
  s.linear_solver_type = ceres::DENSE_QR;
  s.max_num_iterations = iterations;
  s.num_threads = 1;
  s.logging_type = ceres::SILENT;
  s.function_tolerance = 1e-7;
  s.parameter_tolerance = 1e-9;
  return s;
}

std::vector<Eigen::Vector3f> ToFloat(const std::vector<Vec3>& v, const std::vector<int>& idx) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(idx.size());
  for (int i : idx) out.push_back(v[i].cast<float>());
  return out;
}

// Evenly spread directions on the sphere (Fibonacci lattice).
std::vector<Vec3> SphereDirections(int n) {
  std::vector<Vec3> d;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    d.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
  }
  return d;
}

// Membership of the largest connected piece of the points marked in `in` (graph edges between
// marked points only).
std::vector<int> LargestComponent(const std::vector<std::vector<int>>& graph, const std::vector<uint8_t>& in) {
  const int N = static_cast<int>(in.size());
  std::vector<int> comp(N, -1), sizes;
  for (int s = 0; s < N; ++s) {
    if (!in[s] || comp[s] >= 0) continue;
    const int id = static_cast<int>(sizes.size());
    sizes.push_back(0);
    std::vector<int> stack = {s};
    comp[s] = id;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      ++sizes[id];
      for (int j : graph[i]) {
        if (in[j] && comp[j] < 0) {
          comp[j] = id;
          stack.push_back(j);
        }
      }
    }
  }
  std::vector<int> out(N, 0);
  if (sizes.empty()) return out;
  const int largest = static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  for (int i = 0; i < N; ++i) out[i] = comp[i] == largest;
  return out;
}

class Estimator {
 public:
  Estimator(const std::vector<capture::Camera>& cams, const ModelSurface& model, bool hinge, const ExerciseOptions& o)
      : cams_(cams), model_(model), hinge_(hinge), options_(o), cap_px_(static_cast<float>(o.cap_px)) {}

  ExerciseResult Run(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume);

 private:
  void Observe(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume);
  Rigid3d Place();
  Rigid3d AlignBase(int t, const Rigid3d& start, const std::vector<int>& points) const;
  Rigid3d AlignMoving(int t, const std::vector<Rigid3d>& candidates, const Rigid3d& previous, bool slides, bool twists) const;
  using Pixels = std::vector<std::vector<Eigen::Vector2d>>;
  Pixels Unexplained(int t, int max_per_camera) const;
  std::vector<std::vector<Eigen::Vector2d>> ProjectMoving(int t, const Rigid3d& g, const std::vector<int>& pts) const;
  void MatchPixels(const Pixels& un, const std::vector<std::vector<Eigen::Vector2d>>& proj, std::vector<std::vector<int>>* match,
                   std::vector<std::vector<double>>* dist) const;
  double ScoreMoving(int t, const Rigid3d& g, const std::vector<int>& fwd, const Pixels& un, const std::vector<int>& cover,
                     const std::vector<Vec3>& csp = {}) const;
  void IndexParts();
  std::vector<Vec3> UnexplainedCsps(int t, int max) const;
  void NearestMoving(const Rigid3d& g, const std::vector<Vec3>& csp, std::vector<int>* nn, std::vector<float>* d2) const;
  double CspScore(const Rigid3d& g, const std::vector<Vec3>& csp) const;
  void AddCspTerms(const Rigid3d& g, const std::vector<Vec3>& csp, int forward, const std::function<void(Term*)>& add) const;
  bool Faces(int t, const Rigid3d& g, int i, int k, Vec3* world) const;
  double ColorScore(int t, const Rigid3d& g, const std::vector<int>& pts) const;
  void AddColorTerms(int t, const Rigid3d& g, const std::vector<int>& pts, int forward, const std::function<void(Term*)>& add) const;
  void AddPixelTerms(int t, const Rigid3d& g, const Pixels& un, const std::vector<int>& cover, int forward,
                     const std::function<void(Term*)>& add) const;
  void SolveCentre();
  void Bundle();
  void CentreOnAxis();
  Vec3 LongAxisOf(const std::vector<int>& pts) const;
  std::vector<int> FitPoints() const;
  Vec3 ProximalEnd() const;
  double CentreStdMm() const;
  double ConditioningStdMm() const;
  double StdMm(const Eigen::Matrix3d& cov) const;
  int Segment();
  void InitialSegmentation();

  const std::vector<capture::Camera>& cams_;
  const ModelSurface& model_;
  const bool hinge_;
  const ExerciseOptions& options_;
  const float cap_px_;
  double metres_per_px_ = 0.006;  // metres per pixel at the subject

  std::vector<Frame> frames_;
  std::vector<Vec3> points_;     // model points placed into the exercise's frame 0
  std::vector<Vec3> normals_;    // ... and their normals
  std::vector<uint8_t> moving_;
  std::vector<float> evidence_;
  std::vector<std::vector<int>> graph_;
  std::vector<Rigid3d> base_motion_;  // B_t
  std::vector<Rigid3d> relative_;     // G_t: moving relative to the rest, y_t = B_t G_t y
  Vec3 turn_centre_ = Vec3::Zero();  // centre the free motions turn about (the boundary of the part)
  Vec3 centre_ = Vec3::Zero();    // joint centre (exercise coordinates)
  Vec3 prior_ = Vec3::Zero();
  Eigen::Matrix3d cov_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d floor_cov_ = Eigen::Matrix3d::Zero();  // the same at a quarter-pixel noise: conditioning alone
  Vec3 axis_ = Vec3::UnitX();
  std::unique_ptr<align::NearestIndex> index_all_;
  // The rest's and the moving part's points (exercise frame 0), for matching CSPs.
  std::unique_ptr<align::NearestIndex> base_index_, moving_index_;
  std::vector<int> base_ids_, moving_ids_;
  ExerciseResult result_;
};

void Estimator::Observe(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
  const int F = static_cast<int>(images.size());
  frames_.resize(F);
  hull::HullOptions ho;
  ho.volume = volume;
  ho.voxel_m = options_.hull_voxel_m;
  ho.threads = 1;
  ParallelFor(
      F,
      [&](int t) {
        const auto& im = images[t];
        if (im.mask.size() != cams_.size()) {
          throw Error("exercise frame " + std::to_string(t) + ": " + std::to_string(im.mask.size()) + " masks for " +
                      std::to_string(cams_.size()) + " cameras");
        }
        Frame& f = frames_[t];
        f.masks = im.mask;
        std::vector<const Image8*> masks;
        for (size_t k = 0; k < cams_.size(); ++k) {
          f.dt.push_back(align::SilhouetteDistance(im.mask[k]));
          masks.push_back(&f.masks[k]);
        }
        for (const ImageF& d : f.dt) {
          f.grid.push_back(std::make_unique<Grid>(d.data.data(), 0, d.height, 0, d.width));
          f.interp.push_back(std::make_unique<Interp>(*f.grid.back()));
        }
        if (im.color.size() == cams_.size() && !model_.colors.empty()) {
          f.colors = im.color;
          for (const Image8& c : f.colors) {
            f.color_grid.push_back(std::make_unique<ColorGrid>(c.data.data(), 0, c.height, 0, c.width));
            f.color.push_back(std::make_unique<ColorInterp>(*f.color_grid.back()));
          }
        }
        if (t == 0) f.hull = hull::ExtractSurface(hull::CarveHull(cams_, masks, ho), {}, {}, 1).points;
        if (t > 0 && !f.colors.empty() && options_.csp_weight > 0) {
          hull::HullOptions ch;
          ch.volume = volume;
          ch.threads = 1;
          std::vector<const Image8*> colors;
          for (const Image8& c : f.colors) colors.push_back(&c);
          hull::CspOptions co;
          co.threads = 1;
          for (const hull::Csp& c : hull::ComputeCsps(cams_, masks, colors, hull::CarveHull(cams_, masks, ch), co)) {
            if (options_.csp_max_edge_m <= 0 || c.edge_length <= options_.csp_max_edge_m) f.csp.push_back(c.point.cast<double>());
          }
        }
      },
      options_.threads);
}

// The rigid placement of the model into frame 0: starts every 30 degrees about the vertical
// through the hull's centroid, a short solve each, the best refined.
Rigid3d Estimator::Place() {
  const Frame& f0 = frames_[0];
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
      for (int i : sub) {
        for (size_t k = 0; k < cams_.size(); ++k) {
          auto* term = new FreeTerm;
          term->cam = &cams_[k];
          term->dt = f0.interp[k].get();
          term->y = model_.points[i].cast<double>();
          term->c0 = cm;
          problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FreeTerm, 3, 3, 3>(term), new ceres::CauchyLoss(2.0), w, t);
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
        auto* term = new FreeTerm;
        term->kind = kHull;
        term->h0 = f0.hull[hull_idx[j]].cast<double>();
        term->m = model_.points[nn[j]].cast<double>();
        term->n = model_.normals[nn[j]].cast<double>();
        term->c0 = cm;
        term->weight = wr;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FreeTerm, 3, 3, 3>(term), new ceres::HuberLoss(3.0), w, t);
      }
      ceres::Solver::Summary s;
      ceres::Solve(Solver(iterations), &problem, &s);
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

Rigid3d Estimator::AlignBase(int t, const Rigid3d& start, const std::vector<int>& points) const {
  const Frame& f = frames_[t];
  Vec3 c = Vec3::Zero();
  for (int i : points) c += points_[i];
  c /= std::max<size_t>(points.size(), 1);
  double w[3], tt[3];
  MotionAboutParams(start, c, w, tt);
  ceres::Problem problem;
  for (int i : points) {
    for (size_t k = 0; k < cams_.size(); ++k) {
      auto* term = new FreeTerm;
      term->cam = &cams_[k];
      term->dt = f.interp[k].get();
      term->y = points_[i];
      term->c0 = c;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FreeTerm, 3, 3, 3>(term), new ceres::CauchyLoss(2.0), w, tt);
    }
  }
  ceres::Solver::Summary s;
  ceres::Solve(Solver(options_.solver_iterations), &problem, &s);
  return MotionAbout(Vec3(w[0], w[1], w[2]), c, Vec3(tt[0], tt[1], tt[2]));
}

// Silhouette pixels of frame t that the rest, moved by B_t, does not cover (each projected point
// covers a disc of its spacing), per camera, at most `max_per_camera` spread over each.
Estimator::Pixels Estimator::Unexplained(int t, int max_per_camera) const {
  Pixels out(cams_.size());
  const Frame& f = frames_[t];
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
std::vector<std::vector<Eigen::Vector2d>> Estimator::ProjectMoving(int t, const Rigid3d& g, const std::vector<int>& pts) const {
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
void Estimator::MatchPixels(const Pixels& un, const std::vector<std::vector<Eigen::Vector2d>>& proj, std::vector<std::vector<int>>* match,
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
bool Estimator::Faces(int t, const Rigid3d& g, int i, int k, Vec3* world) const {
  const Rigid3d m = base_motion_[t] * g;
  *world = m * points_[i];
  const Vec3 n = m.rotation * normals_[i];
  return n.dot(cams_[k].CenterInWorld() - *world) > 0.3 * (cams_[k].CenterInWorld() - *world).norm();
}

// Mean colour difference (in sigmas, capped at 3) of the moving points in the cameras that face them.
double Estimator::ColorScore(int t, const Rigid3d& g, const std::vector<int>& pts) const {
  const Frame& f = frames_[t];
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

void Estimator::AddColorTerms(int t, const Rigid3d& g, const std::vector<int>& pts, int forward, const std::function<void(Term*)>& add) const {
  const Frame& f = frames_[t];
  if (f.colors.empty() || model_.colors.empty() || options_.color_weight <= 0) return;
  std::vector<Term> terms;
  for (int i : pts) {
    if (!model_.seen[i]) continue;
    for (size_t k = 0; k < cams_.size(); ++k) {
      Vec3 p;
      if (!Faces(t, g, i, static_cast<int>(k), &p)) continue;
      Term term;
      term.kind = kColor;
      term.cam = &cams_[k];
      term.image = f.color[k].get();
      term.color = model_.colors[i].cast<double>();
      term.post = base_motion_[t];
      term.y = points_[i];
      terms.push_back(term);
    }
  }
  if (terms.empty()) return;
  const double w = options_.color_weight / options_.color_sigma * std::sqrt(static_cast<double>(forward) / terms.size());
  for (Term& term : terms) {
    term.weight = w;
    add(&term);
  }
}

void Estimator::IndexParts() {
  base_ids_.clear();
  moving_ids_.clear();
  for (size_t i = 0; i < points_.size(); ++i) (moving_[i] ? moving_ids_ : base_ids_).push_back(static_cast<int>(i));
  base_index_ = std::make_unique<align::NearestIndex>(ToFloat(points_, base_ids_));
  moving_index_ = std::make_unique<align::NearestIndex>(ToFloat(points_, moving_ids_));
}

// The CSPs of frame t that the rest, moved by B_t, does not explain (none of its points within
// 1.5 cm), in exercise frame-0 coordinates of the rest (B_t^-1 q): the moving part's surface.
std::vector<Vec3> Estimator::UnexplainedCsps(int t, int max) const {
  const Frame& f = frames_[t];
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
void Estimator::NearestMoving(const Rigid3d& g, const std::vector<Vec3>& csp, std::vector<int>* nn, std::vector<float>* d2) const {
  const Rigid3d inv = g.Inverse();
  std::vector<Eigen::Vector3f> q;
  q.reserve(csp.size());
  for (const Vec3& c : csp) q.push_back((inv * c).cast<float>());
  moving_index_->Nearest(q, nn, d2);
}

// Mean distance (pixels at the subject, capped) of unexplained CSPs to the moving part at g.
double Estimator::CspScore(const Rigid3d& g, const std::vector<Vec3>& csp) const {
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
void Estimator::AddCspTerms(const Rigid3d& g, const std::vector<Vec3>& csp, int forward, const std::function<void(Term*)>& add) const {
  if (csp.empty() || !moving_index_ || moving_ids_.empty() || options_.csp_weight <= 0) return;
  std::vector<int> nn;
  std::vector<float> d2;
  NearestMoving(g, csp, &nn, &d2);
  const double w = options_.csp_weight * std::sqrt(static_cast<double>(forward) / csp.size()) / metres_per_px_;
  for (size_t j = 0; j < csp.size(); ++j) {
    if (nn[j] < 0) continue;
    const int i = moving_ids_[nn[j]];
    Term term;
    term.kind = kHull;
    term.h0 = csp[j];
    term.m = points_[i];
    term.n = normals_[i];
    term.weight = w;
    add(&term);
  }
}

double Estimator::ScoreMoving(int t, const Rigid3d& g, const std::vector<int>& fwd, const Pixels& un, const std::vector<int>& cover,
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
void Estimator::AddPixelTerms(int t, const Rigid3d& g, const Pixels& un, const std::vector<int>& cover, int forward,
                              const std::function<void(Term*)>& add) const {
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
      Term term;
      term.kind = kPixel;
      term.cam = &cams_[k];
      term.post = base_motion_[t];
      term.y = points_[cover[match[k][j]]];
      term.u = un[k][j];
      term.weight = w;
      add(&term);
    }
  }
}

// The moving part's motion in frame t, relative to the rest: the candidates scored, the best few
// refined in Ceres (silhouettes forward, unexplained silhouette pixels backward), the best kept.
Rigid3d Estimator::AlignMoving(int t, const std::vector<Rigid3d>& candidates, const Rigid3d& previous, bool slides, bool twists) const {
  const std::vector<int> mov = FitPoints();
  const std::vector<int> fwd = Spread(mov, options_.moving_points);
  const std::vector<int> fwd_small = Spread(mov, std::max(50, options_.moving_points / 3));
  const Pixels un = Unexplained(t, 60);
  Pixels un_small(un.size());
  for (size_t k = 0; k < un.size(); ++k) {
    for (int j : Spread(AllIndices(un[k].size()), 20)) un_small[k].push_back(un[k][j]);
  }
  const std::vector<Vec3> csp = UnexplainedCsps(t, 400);
  std::vector<Vec3> csp_small;
  for (int j : Spread(AllIndices(csp.size()), 100)) csp_small.push_back(csp[j]);

  // Silhouettes of a limb tie between a swing and the same swing with a twist about the limb's
  // axis; exercises move smoothly, so among equals the motion nearest the previous frame's wins.
  auto smooth = [&](const Rigid3d& g) {
    return options_.smooth_px_per_deg * RotationToAngleAxis(g.rotation * previous.rotation.transpose()).norm() * 180.0 / M_PI;
  };
  std::vector<double> score(candidates.size());
  ParallelFor(
      static_cast<int>(candidates.size()),
      [&](int c) { score[c] = ScoreMoving(t, candidates[c], fwd_small, un_small, fwd_small, csp_small) + smooth(candidates[c]); }, options_.threads);
  std::vector<int> order = AllIndices(candidates.size());
  std::sort(order.begin(), order.end(), [&](int a, int b) { return score[a] < score[b]; });
  const int refine = std::min<int>(2, order.size());

  const Frame& f = frames_[t];
  auto refine_one = [&](Rigid3d g) {
    for (int round = 0; round < 2; ++round) {
      double w[3], tt[3];
      MotionAboutParams(g, turn_centre_, w, tt);
      ceres::Problem problem;
      auto add = [&](Term* base, ceres::LossFunction* loss) {
        auto* term = new FreeTerm;
        static_cast<Term&>(*term) = *base;
        term->c0 = turn_centre_;
        problem.AddResidualBlock(new ceres::AutoDiffCostFunction<FreeTerm, 3, 3, 3>(term), loss, w, tt);
      };
      for (int i : fwd) {
        for (size_t k = 0; k < cams_.size(); ++k) {
          Term term;
          term.cam = &cams_[k];
          term.dt = f.interp[k].get();
          term.post = base_motion_[t];
          term.y = points_[i];
          add(&term, new ceres::CauchyLoss(2.0));
        }
      }
      AddPixelTerms(t, g, un, fwd, static_cast<int>(fwd.size() * cams_.size()), [&](Term* term) { add(term, new ceres::HuberLoss(3.0)); });
      AddColorTerms(t, g, fwd, static_cast<int>(fwd.size() * cams_.size()), [&](Term* term) { add(term, new ceres::CauchyLoss(1.0)); });
      AddCspTerms(g, csp, static_cast<int>(fwd.size() * cams_.size()), [&](Term* term) { add(term, new ceres::CauchyLoss(1.0)); });
      ceres::Solver::Summary s;
      ceres::Solve(Solver(options_.solver_iterations), &problem, &s);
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
        final_score[s] = ScoreMoving(t, refined[s], fwd, un, fwd, csp) + smooth(refined[s]);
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
  const Vec3 bone = LongAxisOf(mov);
  Vec3 mean = Vec3::Zero();
  for (int i : mov) mean += points_[i];
  mean /= std::max<size_t>(mov.size(), 1);
  for (int pass = 0; pass < (slides || twists ? 2 : 0); ++pass) {
    std::vector<Rigid3d> var;
    if (slides) {
      for (double d : {-0.04, -0.03, -0.02, -0.01, 0.01, 0.02, 0.03, 0.04}) var.push_back(refined[best] * Rigid3d(Eigen::Matrix3d::Identity(), d * bone));
    }
    if (twists) {
      for (double a : {-30.0, -20.0, -10.0, -5.0, 5.0, 10.0, 20.0, 30.0}) var.push_back(refined[best] * MotionAbout(bone * a * M_PI / 180, mean));
    }
    std::vector<double> vs(var.size());
    ParallelFor(
        static_cast<int>(var.size()), [&](int v) { vs[v] = ScoreMoving(t, var[v], fwd, un, fwd, csp) + smooth(var[v]); }, options_.threads);
    const int vb = static_cast<int>(std::min_element(vs.begin(), vs.end()) - vs.begin());
    // Taken only when clearly better (1 %): where the score is flat, noise must not move the limb.
    const double bar = 0.99 * final_score[best];
    if (vs[vb] >= bar) break;
    const Rigid3d g = refine_one(var[vb]);
    const double gs = ScoreMoving(t, g, fwd, un, fwd, csp) + smooth(g);
    if (gs >= bar) break;
    refined[best] = g;
    final_score[best] = gs;
  }
  return refined[best];
}

// The joint centre from the free motions: G_t c = c for every frame, i.e. (I - R_t) c = p_t for
// G_t y = R_t y + p_t, stacked over the frames with a weak prior towards the part's boundary.
void Estimator::SolveCentre() {
  Eigen::Matrix3d AtA = Eigen::Matrix3d::Zero();
  Vec3 Atb = Vec3::Zero();
  int rows = 0;
  for (size_t t = 1; t < relative_.size(); ++t) {
    const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - relative_[t].rotation;
    AtA += A.transpose() * A;
    Atb += A.transpose() * relative_[t].translation;
    rows += 3;
  }
  double sigma = 0.002;  // residual scale, re-estimated below
  const double sp2 = options_.prior_sigma_m * options_.prior_sigma_m;
  Vec3 c = prior_;
  for (int it = 0; it < 3; ++it) {
    const double lambda = sigma * sigma / sp2;
    const Eigen::Matrix3d N = AtA + lambda * Eigen::Matrix3d::Identity();
    c = N.ldlt().solve(Atb + lambda * prior_);
    double ss = 0;
    for (size_t t = 1; t < relative_.size(); ++t) {
      ss += ((Eigen::Matrix3d::Identity() - relative_[t].rotation) * c - relative_[t].translation).squaredNorm();
    }
    // Not below a quarter of a pixel: a part's motion is not known better than that at the joint.
    sigma = std::max(0.25 * metres_per_px_, std::sqrt(ss / std::max(1, rows - 3)));
    cov_ = sigma * sigma * N.inverse();
  }
  floor_cov_ = std::pow(0.25 * metres_per_px_, 2) * (AtA + std::pow(0.25 * metres_per_px_ / options_.prior_sigma_m, 2) * Eigen::Matrix3d::Identity()).inverse();
  centre_ = c;
  if (hinge_) {
    // The axis: the dominant direction of the frames' rotation vectors, signed so the exercise is
    // positive (flexion).
    Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
    for (size_t t = 1; t < relative_.size(); ++t) {
      const Vec3 w = RotationToAngleAxis(relative_[t].rotation);
      S += w * w.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(S);
    Vec3 a = es.eigenvectors().col(2);
    double sum = 0;
    for (size_t t = 1; t < relative_.size(); ++t) sum += RotationToAngleAxis(relative_[t].rotation).dot(a);
    axis_ = sum < 0 ? Vec3(-a) : a;
  }
}

// All frames at once with the joint as a constraint: the moving part turns about the shared
// centre (and, for a hinge, about the shared axis), silhouettes forward and unexplained hull
// points backward.
void Estimator::Bundle() {
  const int F = static_cast<int>(frames_.size());
  const std::vector<int> mov = FitPoints();
  const std::vector<int> fwd = Spread(mov, options_.moving_points);
  double c[3] = {centre_.x(), centre_.y(), centre_.z()};
  // The hinge axis in the plane normal to the part's long axis.
  const Vec3 bone = LongAxisOf(mov);
  Vec3 e1 = axis_ - axis_.dot(bone) * bone;
  if (e1.norm() < 1e-6) e1 = bone.unitOrthogonal();
  e1.normalize();
  const Vec3 e2 = bone.cross(e1);
  double phi = 0.0;
  std::vector<std::array<double, 3>> w(F);
  std::vector<double> theta(F, 0.0);
  for (int t = 0; t < F; ++t) {
    const Vec3 v = RotationToAngleAxis(relative_[t].rotation);
    w[t] = {v.x(), v.y(), v.z()};
    theta[t] = v.dot(axis_);
  }
  ceres::Problem problem;
  auto add = [&](Term* base, int t, ceres::LossFunction* loss) {
    if (hinge_) {
      auto* term = new HingeTerm;
      static_cast<Term&>(*term) = *base;
      term->e1 = e1;
      term->e2 = e2;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<HingeTerm, 3, 3, 1, 1>(term), loss, c, &phi, &theta[t]);
    } else {
      auto* term = new BallTerm;
      static_cast<Term&>(*term) = *base;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<BallTerm, 3, 3, 3>(term), loss, c, w[t].data());
    }
  };
  for (int t = 1; t < F; ++t) {
    for (int i : fwd) {
      for (size_t k = 0; k < cams_.size(); ++k) {
        Term term;
        term.cam = &cams_[k];
        term.dt = frames_[t].interp[k].get();
        term.post = base_motion_[t];
        term.y = points_[i];
        add(&term, t, new ceres::CauchyLoss(2.0));
      }
    }
    const Pixels un = Unexplained(t, 40);
    AddPixelTerms(t, relative_[t], un, fwd, static_cast<int>(fwd.size() * cams_.size()), [&](Term* term) { add(term, t, new ceres::HuberLoss(3.0)); });
    AddColorTerms(t, relative_[t], fwd, static_cast<int>(fwd.size() * cams_.size()), [&](Term* term) { add(term, t, new ceres::CauchyLoss(1.0)); });
    AddCspTerms(relative_[t], UnexplainedCsps(t, 300), static_cast<int>(fwd.size() * cams_.size()),
                [&](Term* term) { add(term, t, new ceres::CauchyLoss(1.0)); });
  }
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<CentrePrior, 3, 3>(new CentrePrior{prior_, 1.0 / options_.prior_sigma_m}), nullptr, c);
  // A centre the motions do not pin down (ill-conditioned) stays where the least squares with its
  // prior put it; the bundle then only refines the motions.
  if (ConditioningStdMm() > options_.ill_conditioned_mm) problem.SetParameterBlockConstant(c);
  ceres::Solver::Options so = Solver(options_.solver_iterations);
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.num_threads = ThreadCount(options_.threads);
  ceres::Solver::Summary s;
  ceres::Solve(so, &problem, &s);

  centre_ = Vec3(c[0], c[1], c[2]);
  if (hinge_) {
    axis_ = (std::cos(phi) * e1 + std::sin(phi) * e2).normalized();
    double sum = 0;
    for (int t = 1; t < F; ++t) sum += theta[t];
    if (sum < 0) {
      axis_ = -axis_;
      for (double& th : theta) th = -th;
    }
    for (int t = 0; t < F; ++t) relative_[t] = MotionAbout(axis_ * theta[t], centre_);
  } else {
    for (int t = 0; t < F; ++t) relative_[t] = MotionAbout(Vec3(w[t][0], w[t][1], w[t][2]), centre_);
  }
  relative_[0] = Rigid3d::Identity();
}

// The moving points the part's motion is fitted to: those away from the joint, where the skin
// moves rigidly with the part (near it, skin and muscle blend the motions of both sides).
std::vector<int> Estimator::FitPoints() const {
  std::vector<int> mov, far;
  const double r2 = options_.joint_exclusion_m * options_.joint_exclusion_m;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!moving_[i]) continue;
    mov.push_back(static_cast<int>(i));
    if ((points_[i] - centre_).squaredNorm() > r2) far.push_back(static_cast<int>(i));
  }
  return far.size() >= std::max<size_t>(50, mov.size() / 4) ? far : mov;
}

// Largest standard deviation of the centre (mm); for a hinge only across its axis, along which
// the limb's surface places it.
double Estimator::ConditioningStdMm() const { return StdMm(floor_cov_); }
double Estimator::CentreStdMm() const { return StdMm(cov_); }
double Estimator::StdMm(const Eigen::Matrix3d& cov) const {
  Eigen::Matrix3d C = cov;
  if (hinge_) {
    const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - axis_ * axis_.transpose();
    C = P * cov * P;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff())) * 1000.0;
}

// The long axis of points (exercise coordinates), pointing away from the joint centre.
Vec3 Estimator::LongAxisOf(const std::vector<int>& pts) const {
  Vec3 mean = Vec3::Zero();
  for (int i : pts) mean += points_[i];
  mean /= std::max<size_t>(pts.size(), 1);
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (int i : pts) C += (points_[i] - mean) * (points_[i] - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Vec3 a = es.eigenvectors().col(2);
  return a.dot(mean - centre_) < 0 ? Vec3(-a) : a;
}

// A hinge leaves its centre free along the axis: it goes midway between the limb's sides along
// the axis, from the moving points in a thin slab across the limb at the joint (a slab rather
// than the axis line itself, whose points one side may lack). Kept where the extent is too thin
// to be a limb's.
void Estimator::CentreOnAxis() {
  const double reach = 0.10, slab = std::max(0.015, 3.0 * model_.voxel);
  Vec3 bone = LongAxisOf(FitPoints());
  bone = (bone - bone.dot(axis_) * axis_).normalized();
  double plus = -1e9, minus = 1e9;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!moving_[i]) continue;
    const Vec3 d = points_[i] - centre_;
    const double s = d.dot(axis_);
    if (std::abs(s) > reach || std::abs(d.dot(bone)) > slab) continue;
    plus = std::max(plus, s);
    minus = std::min(minus, s);
  }
  if (plus - minus > 0.03 && plus - minus < 2 * reach) centre_ += 0.5 * (plus + minus) * axis_;
}

// Evidence per point: its silhouette cost when it stays with the rest minus when it moves with
// the part, summed over frames; labels where it is clear, spread over the graph elsewhere.
int Estimator::Segment() {
  const int N = static_cast<int>(points_.size());
  const int F = static_cast<int>(frames_.size());
  evidence_.assign(N, 0.0f);
  ParallelFor(
      N,
      [&](int i) {
        double s = 0;
        for (int t = 1; t < F; ++t) {
          s += PointCost(cams_, frames_[t], base_motion_[t] * points_[i], cap_px_) - PointCost(cams_, frames_[t], base_motion_[t] * (relative_[t] * points_[i]), cap_px_);
        }
        evidence_[i] = static_cast<float>(s);
      },
      options_.threads);
  // Clear labels; of each, only its largest connected piece seeds the rest (a point near a hinge's
  // axis line does not move, so noise there must not start a second part).
  std::vector<int> label(N, -1);
  for (int i = 0; i < N; ++i) {
    if (evidence_[i] > options_.segment_px) label[i] = 1;
    else if (evidence_[i] < -options_.segment_px) label[i] = 0;
  }
  for (int value : {1}) {
    std::vector<uint8_t> in(N, 0);
    for (int i = 0; i < N; ++i) in[i] = label[i] == value;
    const std::vector<int> comp = LargestComponent(graph_, in);
    for (int i = 0; i < N; ++i) {
      if (label[i] == value && !comp[i]) label[i] = -1;
    }
  }
  std::deque<int> queue;
  for (int i = 0; i < N; ++i) {
    if (label[i] >= 0) queue.push_back(i);
  }
  while (!queue.empty()) {
    const int i = queue.front();
    queue.pop_front();
    for (int j : graph_[i]) {
      if (label[j] < 0) {
        label[j] = label[i];
        queue.push_back(j);
      }
    }
  }
  // Near the joint the motion shows little (skin there blends both sides' motions): points without
  // clear evidence go by the side of the joint's plane, normal to the part's long axis, they lie on.
  const Vec3 bone = LongAxisOf(FitPoints());
  const double r2 = options_.joint_plane_radius_m * options_.joint_plane_radius_m;
  // A limb at the trunk, as a capsule from the joint: the radius its points keep from its axis.
  double limb_radius = -1;
  if (!hinge_ && options_.limb_capsule) {
    std::vector<double> rad;
    for (int i = 0; i < N; ++i) {
      if (!moving_[i]) continue;
      const Vec3 d = points_[i] - centre_;
      const double s = d.dot(bone);
      if (s > 0.04 && s < 0.20) rad.push_back((d - s * bone).norm());
    }
    if (rad.size() >= 20) {
      std::nth_element(rad.begin(), rad.begin() + rad.size() / 2, rad.end());
      limb_radius = rad[rad.size() / 2];
    }
  }
  for (int i = 0; i < N; ++i) {
    const Vec3 d = points_[i] - centre_;
    if (d.squaredNorm() > r2) continue;
    const double s = d.dot(bone);
    const bool clear = std::abs(evidence_[i]) > options_.segment_px;
    // Across a hinge, in a thin ring about the joint, the plane decides even against the evidence:
    // the skin there folds and stretches (the back of a bent knee), and the two limbs meet in
    // that plane. Not at the trunk, whose surface, not a plane, bounds the limb.
    const bool ring = hinge_ && std::abs(s) <= options_.joint_ring_m;
    if (limb_radius > 0) {
      if (!clear) label[i] = ((s < 0 ? d : Vec3(d - s * bone)).norm() <= options_.capsule_margin * limb_radius) ? 1 : 0;
    } else if (!clear || ring) {
      label[i] = s > 0 ? 1 : 0;
    }
  }
  std::vector<uint8_t> next(N);
  for (int i = 0; i < N; ++i) next[i] = label[i] == 1 ? 1 : 0;
  KeepLargestComponents(graph_, &next);
  int changes = 0;
  for (int i = 0; i < N; ++i) changes += next[i] != moving_[i];
  moving_ = std::move(next);
  return changes;
}

void Estimator::InitialSegmentation() {
  const int N = static_cast<int>(points_.size());
  const int F = static_cast<int>(frames_.size());
  const std::vector<int> sub = Spread(AllIndices(N), options_.base_points);
  base_motion_.assign(F, Rigid3d::Identity());
  ParallelFor(F - 1, [&](int t) { base_motion_[t + 1] = AlignBase(t + 1, Rigid3d::Identity(), sub); }, options_.threads);
  // Points the rest's motion leaves outside the silhouettes.
  moving_.assign(N, 0);
  ParallelFor(
      N,
      [&](int i) {
        double sum = 0, mx = 0;
        for (int t = 1; t < F; ++t) {
          const double e = PointCost(cams_, frames_[t], base_motion_[t] * points_[i], cap_px_);
          sum += e;
          mx = std::max(mx, e);
        }
        moving_[i] = mx > 1.5 && sum > 2.0 * options_.segment_px;
      },
      options_.threads);
  std::vector<uint8_t> keep = moving_;
  KeepLargestComponents(graph_, &keep);
  moving_ = keep;
  int count = 0;
  for (uint8_t m : moving_) count += m;
  if (count < std::max(20, N / 500)) {
    throw Error("exercise: no part of the body moves out of the first frame's silhouettes (" + std::to_string(count) + " of " +
                std::to_string(N) + " points; " + std::to_string(cams_.size()) + " cameras, " + std::to_string(frames_.size()) +
                " frames: too few to see the limb move? the quick demo's 8 cameras and 12 frames an exercise suffice)");
  }
  turn_centre_ = prior_ = centre_ = ProximalEnd();
}

// Where the moving part meets the rest: the centroid of the moving points nearest to the rest
// (the nearest 5 %). The joint's prior: it holds even where the surface graph does not join them.
Vec3 Estimator::ProximalEnd() const {
  std::vector<int> base_idx, mov;
  for (size_t i = 0; i < points_.size(); ++i) (moving_[i] ? mov : base_idx).push_back(static_cast<int>(i));
  Vec3 c = Vec3::Zero();
  if (mov.empty()) return c;
  if (base_idx.empty()) {
    for (int i : mov) c += points_[i];
    return c / mov.size();
  }
  const align::NearestIndex index(ToFloat(points_, base_idx));
  std::vector<int> nn;
  std::vector<float> d2;
  index.Nearest(ToFloat(points_, mov), &nn, &d2);
  std::vector<int> order = AllIndices(mov.size());
  const size_t k = std::min(mov.size(), std::max<size_t>(10, mov.size() / 20));
  std::partial_sort(order.begin(), order.begin() + k, order.end(), [&](int a, int b) { return d2[a] < d2[b]; });
  for (size_t j = 0; j < k; ++j) c += points_[mov[order[j]]];
  return c / k;
}

ExerciseResult Estimator::Run(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
  Timer total, t;
  const int F = static_cast<int>(images.size());
  if (F < 2) throw Error("exercise: needs at least two frames, has " + std::to_string(F));
  if (model_.points.size() < 100 || model_.normals.size() != model_.points.size()) {
    throw Error("exercise: the model surface needs at least 100 points with normals (has " + std::to_string(model_.points.size()) + ")");
  }
  result_.hinge = hinge_;
  result_.frames = F;
  Observe(images, volume);
  {
    Vec3 ch = Vec3::Zero();
    for (const auto& p : frames_[0].hull) ch += p.cast<double>();
    if (!frames_[0].hull.empty()) ch /= frames_[0].hull.size();
    double s = 0;
    for (const auto& c : cams_) s += (c.CenterInWorld() - ch).norm() / c.fx;
    metres_per_px_ = s / cams_.size();
  }
  result_.timings_ms.emplace_back("observe", t.ElapsedMs());
  t.Reset();
  index_all_ = std::make_unique<align::NearestIndex>(model_.points);
  const Rigid3d P = Place();
  result_.exercise_from_model = P;
  points_.resize(model_.points.size());
  normals_.resize(model_.points.size());
  for (size_t i = 0; i < points_.size(); ++i) {
    points_[i] = P * model_.points[i].cast<double>();
    normals_[i] = P.rotation * model_.normals[i].cast<double>();
  }
  graph_ = NeighbourGraph(model_.points, 1.9 * model_.voxel);
  result_.timings_ms.emplace_back("place", t.ElapsedMs());
  t.Reset();
  InitialSegmentation();
  relative_.assign(F, Rigid3d::Identity());
  const std::vector<Vec3> axes = SphereDirections(40);
  double ms_align = 0, ms_joint = 0, ms_segment = 0;
  for (int round = 0; round < std::max(1, options_.alternations); ++round) {
    t.Reset();
    std::vector<int> base_idx;
    for (size_t i = 0; i < points_.size(); ++i) {
      if (!moving_[i]) base_idx.push_back(static_cast<int>(i));
    }
    const std::vector<int> sub = Spread(base_idx, options_.base_points);
    const std::vector<Rigid3d> base_prev = base_motion_;
    ParallelFor(F - 1, [&](int k) { base_motion_[k + 1] = AlignBase(k + 1, base_prev[k + 1], sub); }, options_.threads);
    IndexParts();
    const std::vector<Rigid3d> prev = relative_;
    for (int f = 1; f < F; ++f) {
      // The first round searches; later ones refine the last round's motion under the new labels.
      std::vector<Rigid3d> cand;
      if (round > 0) {
        cand = {prev[f]};
      } else {
        cand = {Rigid3d::Identity(), relative_[f - 1]};
        if (f >= 2) cand.push_back(relative_[f - 1] * relative_[f - 2].Inverse() * relative_[f - 1]);
        // Exercises move smoothly: the search spans up to search_deg about the last frame's motion.
        for (const Vec3& ax : axes) {
          for (double deg = 10; deg <= options_.search_deg + 1e-9; deg += 10) cand.push_back(MotionAbout(ax * deg * M_PI / 180, centre_) * relative_[f - 1]);
        }
      }
      // Slides of the limb from the start, twists once the segmentation has had a round (the axis of
      // a part segmented in part is not the limb's).
      relative_[f] = AlignMoving(f, cand, relative_[f - 1], options_.limb_moves, options_.limb_moves && round > 0);
    }
    ms_align += t.ElapsedMs();
    t.Reset();
    SolveCentre();
    Bundle();
    if (hinge_) CentreOnAxis();
    turn_centre_ = centre_;
    ms_joint += t.ElapsedMs();
    t.Reset();
    const int changes = Segment();
    prior_ = ProximalEnd();
    ms_segment += t.ElapsedMs();
    result_.label_changes.push_back(changes);
    result_.alternations = round + 1;
    if (changes <= options_.stable_fraction * points_.size()) break;
  }
  result_.timings_ms.emplace_back("align", ms_align);
  result_.timings_ms.emplace_back("joint", ms_joint);
  result_.timings_ms.emplace_back("segment", ms_segment);

  // Back to the model frame.
  const Rigid3d inv = P.Inverse();
  result_.centre = inv * centre_;
  result_.centre_cov = inv.rotation * cov_ * inv.rotation.transpose();
  result_.centre_std_mm = CentreStdMm();
  result_.ill_conditioned = result_.centre_std_mm > options_.ill_conditioned_mm;
  result_.axis = inv.rotation * axis_;
  result_.base_motions = base_motion_;
  result_.moving_motions.resize(F);
  result_.angle_deg.resize(F);
  double spread = 0;
  for (int f = 0; f < F; ++f) {
    result_.moving_motions[f] = base_motion_[f] * relative_[f];
    const Vec3 w = RotationToAngleAxis(relative_[f].rotation);
    result_.angle_deg[f] = (hinge_ ? w.dot(axis_) : w.norm()) * 180.0 / M_PI;
    if (hinge_ && w.norm() > 1e-3) spread += std::pow(std::acos(std::clamp(std::abs(w.normalized().dot(axis_)), 0.0, 1.0)), 2);
  }
  result_.axis_spread_deg = hinge_ ? std::sqrt(spread / std::max(1, F - 1)) * 180.0 / M_PI : 0.0;
  result_.moving = moving_;
  result_.evidence = evidence_;
  if (result_.ill_conditioned) {
    result_.message = "joint centre uncertain: standard deviation " + std::to_string(static_cast<int>(std::lround(result_.centre_std_mm))) +
                 " mm (the exercise turns the part by at most " +
                 std::to_string(static_cast<int>(std::lround(*std::max_element(result_.angle_deg.begin(), result_.angle_deg.end())))) + " deg)";
  }
  result_.ms = total.ElapsedMs();
  return result_;
}

}  // namespace

ModelSurface ToModelSurface(const hull::SurfaceCloud& surface, double voxel) {
  ModelSurface m;
  m.points = surface.points;
  m.normals = surface.normals;
  m.voxel = voxel;
  if (surface.colors.size() == surface.points.size()) {
    m.colors = surface.colors;
    m.seen = surface.seen_by.size() == surface.points.size() ? surface.seen_by : std::vector<uint8_t>(surface.points.size(), 1);
  }
  return m;
}

std::vector<std::vector<int>> NeighbourGraph(const std::vector<Eigen::Vector3f>& points, double radius) {
  const align::NearestIndex index(points);
  return index.Within(points, radius);
}

int KeepLargestComponents(const std::vector<std::vector<int>>& graph, std::vector<uint8_t>* labels) {
  std::vector<uint8_t>& l = *labels;
  const int N = static_cast<int>(l.size());
  int changes = 0;
  // The moving part is one piece: smaller pieces of it go back to the rest.
  {
    std::vector<uint8_t> in(N);
    for (int i = 0; i < N; ++i) in[i] = l[i] == 1;
    const std::vector<int> keep = LargestComponent(graph, in);
    for (int i = 0; i < N; ++i) {
      if (in[i] && !keep[i]) l[i] = 0, ++changes;
    }
  }
  // Pieces of the rest that touch the moving part but not the rest's main piece are islands in
  // it; pieces that touch nothing (a separate surface) stay as they are.
  std::vector<uint8_t> in(N);
  for (int i = 0; i < N; ++i) in[i] = l[i] == 0;
  const std::vector<int> main = LargestComponent(graph, in);
  std::vector<int> comp(N, -1);
  for (int s = 0; s < N; ++s) {
    if (!in[s] || main[s] || comp[s] >= 0) continue;
    std::vector<int> members, stack = {s};
    comp[s] = s;
    bool touches = false;
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      members.push_back(i);
      for (int j : graph[i]) {
        if (!in[j]) touches = true;
        else if (comp[j] < 0) comp[j] = s, stack.push_back(j);
      }
    }
    if (!touches) continue;
    for (int i : members) l[i] = 1, ++changes;
  }
  return changes;
}

ExerciseResult EstimateJoint(const std::vector<capture::Camera>& cameras, const std::vector<capture::FrameImages>& frames,
                             const ModelSurface& model, bool hinge, const hull::HullVolume& volume, const ExerciseOptions& options) {
  if (cameras.empty()) throw Error("exercise: no cameras");
  Estimator e(cameras, model, hinge, options);
  return e.Run(frames, volume);
}

ExerciseResult EstimateJoint(const capture::CaptureFolder& capture, const std::string& sequence, int joint, const ModelSurface& model,
                             const ExerciseOptions& options) {
  const capture::SequenceInfo& seq = capture.Sequence(sequence);
  std::vector<capture::FrameImages> frames(seq.frames);
  ParallelFor(seq.frames, [&](int f) { frames[f] = capture.LoadFrame(sequence, f, options.color_weight > 0 && !model.colors.empty()); }, options.threads);
  const hull::HullVolume volume = CaptureVolume(capture, hull::HullVolume{});
  ExerciseResult r;
  try {
    r = EstimateJoint(capture.rig().cameras, frames, model, body::JointTable(joint).dof == 1, volume, options);
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    throw Error(capture.dir().string() + ": sequence " + sequence + " (joint " + body::JointTable(joint).name + "): " + e.what());
  }
  r.sequence = sequence;
  r.joint = joint;
  return r;
}

}  // namespace mmt::model
