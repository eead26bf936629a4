// The tracker: per frame, the body model's pose from the silhouette, hull and colour cues, by a
// hand-written Levenberg-Marquardt on the normal equations of the active DOFs or by Ceres, with
// exact Jacobians (module header; docs/tracking.md).

#include <ceres/ceres.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <mutex>

#include "cues_internal.h"
#include "strategies.h"
#include "mmt/align/nearest.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/text.h"
#include "mmt/core/timer.h"

namespace mmt::track {

namespace {

using Vec3 = Eigen::Vector3d;
using body::kNumDof;
using body::kNumParts;
constexpr double kHuberSilhouettePx = 3.0;  // full-resolution pixels
constexpr double kHuberHullCm = 2.0;
constexpr double kCauchyColor = 1.0;        // in color_sigma

// The SO(3) left Jacobian: Exp(w + e) ~ Exp(J_l(w) e) Exp(w).
Eigen::Matrix3d LeftJacobian(const Vec3& w) {
  const double t = w.norm();
  const Eigen::Matrix3d W = Skew<double>(w);
  if (t < 1e-6) return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 6.0;
  return Eigen::Matrix3d::Identity() + (1 - std::cos(t)) / (t * t) * W + (t - std::sin(t)) / (t * t * t) * W * W;
}

// A DOF's effect on a point x of a part it moves: dx/dq = axis x (x - centre), or the unit
// `axis` itself for the root's position.
struct DofAxis {
  int dof;
  bool translation;
  Vec3 axis, centre;
};

struct Posed {
  std::array<Rigid3d, kNumParts> parts;
  std::array<std::vector<DofAxis>, kNumParts> chain;
};

void PoseModel(const body::BodyModel& m, const body::Pose& q, Posed* out) {
  body::WorldFromParts<double>(m, q.data(), &out->parts);
  const Vec3 root(q[0], q[1], q[2]);
  const Eigen::Matrix3d jl0 = LeftJacobian(Vec3(q[3], q[4], q[5]));
  std::array<std::vector<DofAxis>, kNumParts>& chain = out->chain;
  for (auto& c : chain) c.clear();
  for (int k = 0; k < 3; ++k) chain[body::kTorso].push_back({k, true, Vec3::Unit(k), Vec3::Zero()});
  for (int k = 0; k < 3; ++k) chain[body::kTorso].push_back({3 + k, false, jl0.col(k), root});
  for (int j = 0; j < body::kNumJoints; ++j) {
    const body::JointInfo& info = body::JointTable(j);
    const Rigid3d& parent = out->parts[info.parent_part];
    const Vec3 c = parent * m.joint_in_rest[j];
    std::vector<DofAxis> axes = chain[info.parent_part];
    if (info.dof == 3) {
      const Vec3 w(q[info.pose_offset], q[info.pose_offset + 1], q[info.pose_offset + 2]);
      const Eigen::Matrix3d a = parent.rotation * m.rest_from_joint[j] * LeftJacobian(w);
      for (int k = 0; k < 3; ++k) axes.push_back({info.pose_offset + k, false, a.col(k), c});
    } else {
      axes.push_back({info.pose_offset, false, parent.rotation * m.HingeAxis(j), c});
    }
    chain[info.child_part] = std::move(axes);
  }
}


// Which DOFs a stage moves and which parts' points it looks at.
struct Stage {
  std::vector<int> dofs;
  std::array<bool, kNumParts> parts{};
};

struct Normalization {
  double sil = 0, hull = 0, color = 0;  // residual multipliers sqrt(weight / count)
};

// Correspondences and visibility at a pose, fixed during a solve.
struct Correspondences {
  std::vector<std::pair<int, int>> hull;   // (sample index, hull point)
  std::vector<uint32_t> visible;           // per sample point: bit k = camera k sees it
  Normalization norm;
};

struct Evaluation {
  double cost = 0;
  Eigen::MatrixXd H;
  Eigen::VectorXd g;
};

}  // namespace

struct Tracker::Impl {
  TrackModel model;
  TrackOptions o;
  Settings s;
  std::vector<int> sample;       // model points used in the cues
  std::vector<int> vis_sample;   // denser set for the visibility z-buffer
  std::array<int, kNumParts> sample_per_part{};
  std::vector<body::Pose> history;
  std::array<double, kNumParts> part_confidence{1, 1, 1, 1, 1, 1, 1, 1, 1};  // at the frame's prediction
  double model_min_z = 0;
  const FrameCues* cues = nullptr;
  body::Pose prediction = body::Pose::Zero();
  std::atomic<int> iterations{0};
  // The hull term's reach, in hull_trim_m: wider on the first frame and on retries, where a limb
  // may start far from its silhouette.
  double trim_scale = 1.0;
  // Twice the iterations (and the wider hull reach) for each of them, then as much again for the
  // best four.
  static constexpr int kFirstFrameScale = 2;
  static constexpr int kFirstFrameKeep = 4;

  Impl(TrackModel m, TrackOptions opt) : model(std::move(m)), o(std::move(opt)) {
    s = ResolveSettings(o);
    if (model.points.empty()) throw Error("track: the model " + model.source + " has no surface points");
    model.body.Check();
    // The sample: each part its share of model_points, at least 60 (spread by stride).
    std::array<std::vector<int>, kNumParts> by_part;
    for (size_t i = 0; i < model.points.size(); ++i) {
      if (model.parts[i] < kNumParts) by_part[model.parts[i]].push_back(static_cast<int>(i));
    }
    const double total = static_cast<double>(model.points.size());
    for (int p = 0; p < kNumParts; ++p) {
      const auto& v = by_part[p];
      if (v.empty()) continue;
      const int want = std::min<int>(v.size(), std::max(60, static_cast<int>(std::lround(o.model_points * v.size() / total))));
      const double step = static_cast<double>(v.size()) / want;
      for (int k = 0; k < want; ++k) sample.push_back(v[static_cast<size_t>(k * step)]);
      sample_per_part[p] = want;
    }
    const size_t nv = std::min<size_t>(model.points.size(), 8000);
    const double step = static_cast<double>(model.points.size()) / nv;
    for (size_t k = 0; k < nv; ++k) vis_sample.push_back(static_cast<int>(k * step));
    model_min_z = 1e300;
    for (const auto& p : model.points) model_min_z = std::min(model_min_z, static_cast<double>(p.z()));
  }

  std::vector<std::pair<std::string, std::string>> Used() const {
    return {{"strategy", o.strategy},
            {"schedule", s.hierarchical ? (s.polish ? "hierarchical+polish" : "hierarchical") : "all"},
            {"solver", s.ceres ? "ceres" : "lm"},
            {"correspondence", s.plane ? "plane" : "point"},
            {"color", s.color ? "1" : "0"},
            {"model_points", std::to_string(sample.size())},
            {"hull_points", std::to_string(o.hull_points)},
            {"hull_voxel_m", FormatDouble(o.hull_voxel_m)},
            {"image_scale", FormatDouble(o.image_scale)},
            {"iterations", std::to_string(o.iterations)},
            {"correspondence_updates", std::to_string(o.correspondence_updates)}};
  }

  bool UseColor() const { return s.color && cues && cues->color; }

  // ---- correspondences and visibility ------------------------------------------------------
  // Bit k of entry n: camera k sees sample point n (a z-buffer of the posed model per camera,
  // cells of ~5 full-resolution pixels, and the normal facing the camera).
  std::vector<uint32_t> Visibility(const Posed& posed) const {
    const int K = static_cast<int>(cues->cams.size());
    std::vector<uint32_t> visible(sample.size(), 0);
    // Visibility: a z-buffer of the posed model per camera, cells of ~5 full-resolution pixels.
    const double cell = std::max(1.0, 5.0 * cues->scale);
    ParallelFor(K, [&](int k) {
      const capture::Camera& cam = cues->cams[k].cam;
      const int gw = static_cast<int>(std::ceil(cam.width / cell)) + 1, gh = static_cast<int>(std::ceil(cam.height / cell)) + 1;
      std::vector<float> z(static_cast<size_t>(gw) * gh, std::numeric_limits<float>::infinity());
      auto cell_of = [&](const Vec3& x, double* depth) -> int {
        Eigen::Vector2d uv;
        if (!cam.Project(x, &uv, depth) || !cam.InImage(uv)) return -1;
        const int cx = static_cast<int>((uv.x() + 0.5) / cell), cy = static_cast<int>((uv.y() + 0.5) / cell);
        return cy * gw + cx;
      };
      for (int i : vis_sample) {
        double d;
        const int ci = cell_of(posed.parts[model.parts[i]] * model.points[i].cast<double>(), &d);
        if (ci >= 0) z[ci] = std::min(z[ci], static_cast<float>(d));
      }
      const Vec3 centre = cam.CenterInWorld();
      for (size_t n = 0; n < sample.size(); ++n) {
        const int i = sample[n];
        const Rigid3d& T = posed.parts[model.parts[i]];
        const Vec3 x = T * model.points[i].cast<double>();
        const Vec3 nrm = T.rotation * model.normals[i].cast<double>();
        if (nrm.dot(centre - x) <= 0) continue;
        double d;
        const int ci = cell_of(x, &d);
        if (ci < 0) continue;
        // The cameras run on different threads and share each point's word: the bit is set
        // atomically (a plain |= lost other cameras' bits now and then, so the same frame tracked
        // twice could differ).
        if (d <= z[ci] + 0.04) std::atomic_ref<uint32_t>(visible[n]).fetch_or(1u << k, std::memory_order_relaxed);
      }
    }, o.threads);
    return visible;
  }

  // Hull correspondences of a stage at a pose, with `visible` from Visibility.
  Correspondences Correspond(const Posed& posed, const Stage& st, std::vector<uint32_t> visible) const {
    Correspondences c;
    const int K = static_cast<int>(cues->cams.size());
    c.visible = std::move(visible);
    // Hull voxels to their nearest posed model point (FLANN), normals agreeing, trimmed.
    std::vector<Eigen::Vector3f> posed_pts(sample.size());
    for (size_t n = 0; n < sample.size(); ++n) {
      const int i = sample[n];
      posed_pts[n] = (posed.parts[model.parts[i]] * model.points[i].cast<double>()).cast<float>();
    }
    if (!cues->hull_points.empty()) {
      align::NearestIndex index(posed_pts);
      std::vector<int> nn;
      std::vector<float> d2;
      index.Nearest(cues->hull_points, &nn, &d2);
      const double trim2 = trim_scale * trim_scale * o.hull_trim_m * o.hull_trim_m;
      for (size_t j = 0; j < nn.size(); ++j) {
        if (nn[j] < 0 || d2[j] > trim2) continue;
        const int i = sample[nn[j]];
        if (!st.parts[model.parts[i]]) continue;
        const Vec3 nrm = posed.parts[model.parts[i]].rotation * model.normals[i].cast<double>();
        if (nrm.dot(cues->hull_normals[j].cast<double>()) < 0) continue;
        c.hull.emplace_back(nn[j], static_cast<int>(j));
      }
    }
    // Each cue's weight spread over its residual count.
    int nsil = 0, ncol = 0;
    for (size_t n = 0; n < sample.size(); ++n) {
      if (!st.parts[model.parts[sample[n]]]) continue;
      nsil += K;
      ncol += 3 * __builtin_popcount(c.visible[n]);
    }
    c.norm.sil = std::sqrt(o.silhouette_weight / std::max(1, nsil));
    c.norm.hull = std::sqrt(o.hull_weight / std::max<size_t>(1, c.hull.size() * (s.plane ? 1 : 3)));
    c.norm.color = UseColor() ? std::sqrt(o.color_weight / std::max(1, ncol)) : 0.0;
    return c;
  }

  // ---- the objective --------------------------------------------------------------------------
  // Point n of the sample posed, with its Jacobian over the stage's DOFs (columns by `col`).
  void PointJacobian(const Posed& posed, int n, const std::array<int, kNumDof>& col, int na, Vec3* x,
                     Eigen::Matrix<double, 3, Eigen::Dynamic>* J) const {
    const int i = sample[n];
    const int p = model.parts[i];
    *x = posed.parts[p] * model.points[i].cast<double>();
    J->setZero(3, na);
    for (const DofAxis& a : posed.chain[p]) {
      const int c = col[a.dof];
      if (c < 0) continue;
      J->col(c) = a.translation ? a.axis : Vec3(a.axis.cross(*x - a.centre));
    }
  }

  static void Robust(double r, double delta, bool cauchy, double* rho, double* w) {
    if (cauchy) {
      const double b2 = delta * delta;
      *rho = 0.5 * b2 * std::log1p(r * r / b2);
      *w = 1.0 / (1.0 + r * r / b2);
      return;
    }
    const double a = std::abs(r);
    if (a <= delta) {
      *rho = 0.5 * r * r;
      *w = 1.0;
    } else {
      *rho = delta * (a - 0.5 * delta);
      *w = delta / a;
    }
  }

  // Robust cost (and Gauss-Newton normal equations when `ev` has room) at pose q.
  double Evaluate(const body::Pose& q, const Stage& st, const Correspondences& c, bool jac, Evaluation* ev) const {
    Posed posed;
    PoseModel(model.body, q, &posed);
    const int na = static_cast<int>(st.dofs.size());
    std::array<int, kNumDof> col;
    col.fill(-1);
    for (int a = 0; a < na; ++a) col[st.dofs[a]] = a;
    const int K = static_cast<int>(cues->cams.size());
    const bool color = UseColor() && c.norm.color > 0;
    const double inv_s = 1.0 / cues->scale;
    const int n_items = static_cast<int>(sample.size() + c.hull.size());
    const int threads = n_items > 1500 ? ThreadCount(o.threads) : 1;
    const int chunks = threads;
    std::vector<Evaluation> part(chunks);
    for (auto& e : part) {
      if (jac) {
        e.H.setZero(na, na);
        e.g.setZero(na);
      }
    }
    ParallelFor(chunks, [&](int t) {
      Evaluation& e = part[t];
      Eigen::Matrix<double, 3, Eigen::Dynamic> Jx(3, na);
      Eigen::RowVectorXd row(na);
      auto add = [&](double r, double delta, bool cauchy) {
        double rho, w;
        Robust(r, delta, cauchy, &rho, &w);
        e.cost += rho;
        if (jac) {
          e.H.selfadjointView<Eigen::Lower>().rankUpdate(row.transpose(), w);
          e.g += w * r * row.transpose();
        }
      };
      const int begin = static_cast<int>(static_cast<int64_t>(n_items) * t / chunks);
      const int end = static_cast<int>(static_cast<int64_t>(n_items) * (t + 1) / chunks);
      for (int item = begin; item < end; ++item) {
        if (item < static_cast<int>(sample.size())) {
          const int n = item;
          if (!st.parts[model.parts[sample[n]]]) continue;
          Vec3 x;
          PointJacobian(posed, n, col, na, &x, &Jx);
          for (int k = 0; k < K; ++k) {
            const CameraCue& cc = cues->cams[k];
            Eigen::Vector2d uv;
            Eigen::Matrix<double, 2, 3> Ju;
            if (!cc.cam.ProjectWithJacobian(x, &uv, &Ju)) continue;
            double v, dx, dy;
            if (!SampleBilinear(cc.dist, uv.x(), uv.y(), 0, &v, &dx, &dy)) continue;
            const double a = c.norm.sil;  // per full-resolution pixel
            // Inside the silhouette (and away from its edge) the term is flat: nothing to add.
            if (v != 0 || dx != 0 || dy != 0) {
              if (jac) row = (a * inv_s) * (Eigen::RowVector2d(dx, dy) * Ju) * Jx;
              add(a * inv_s * v, a * kHuberSilhouettePx, false);
            }
            if (color && (c.visible[n] >> k & 1u)) {
              const Eigen::Vector3f& target = model.colors[sample[n]];
              for (int ch = 0; ch < 3; ++ch) {
                double iv, gx, gy;
                if (!SampleBilinear(cc.color, uv.x(), uv.y(), ch, &iv, &gx, &gy)) break;
                const double b = c.norm.color / o.color_sigma;
                if (jac) row = b * (Eigen::RowVector2d(gx, gy) * Ju) * Jx;
                add(b * (iv - target[ch]), c.norm.color * kCauchyColor, true);
              }
            }
          }
        } else {
          const auto& [n, j] = c.hull[item - sample.size()];
          Vec3 x;
          PointJacobian(posed, n, col, na, &x, &Jx);
          const Vec3 d = cues->hull_points[j].cast<double>();
          const double a = c.norm.hull * 100.0;  // per centimetre
          if (s.plane) {
            const Vec3 nrm = cues->hull_normals[j].cast<double>();
            if (jac) row = a * nrm.transpose() * Jx;
            add(a * nrm.dot(x - d), c.norm.hull * kHuberHullCm, false);
          } else {
            for (int k = 0; k < 3; ++k) {
              if (jac) row = a * Jx.row(k);
              add(a * (x[k] - d[k]), c.norm.hull * kHuberHullCm, false);
            }
          }
        }
      }
    }, threads);
    Evaluation total;
    total.cost = 0;
    if (jac) {
      total.H.setZero(na, na);
      total.g.setZero(na);
    }
    for (const auto& e : part) {
      total.cost += e.cost;
      if (jac) {
        total.H += e.H;
        total.g += e.g;
      }
    }
    // The pull to the prediction, per radian or per 10 cm.
    for (int a = 0; a < na; ++a) {
      const int dof = st.dofs[a];
      const double w = PriorWeight(dof);
      const double r = w * (q[dof] - prediction[dof]);
      total.cost += 0.5 * r * r;
      if (jac) {
        total.H(a, a) += w * w;
        total.g[a] += w * r;
      }
    }
    for (int j : BallJoints(st)) {
      Eigen::RowVector3d grad;
      const double r = TwistTerm(q, j, &grad);
      total.cost += 0.5 * r * r;
      if (jac) {
        const int c0 = col[body::JointTable(j).pose_offset];
        // Lower triangle only, like rankUpdate, before the symmetric fill below.
        for (int a = 0; a < 3; ++a) {
          for (int b = 0; b <= a; ++b) total.H(c0 + a, c0 + b) += grad[a] * grad[b];
          total.g[c0 + a] += grad[a] * r;
        }
      }
    }
    if (jac) total.H = total.H.selfadjointView<Eigen::Lower>();
    if (ev) *ev = std::move(total);
    return ev ? ev->cost : total.cost;
  }

  // A ball joint's twist about its bone, relative to the prediction: a straight limb does not
  // show it, so without this pull a bending limb may twist instead of bending (joint j + 1 is
  // the hinge below ball joint j). Residual (radians,
  // weighted) and its gradient over the joint's three DOFs: with R = Exp(A w) and R_p the
  // prediction's, phi = Log(R R_p^T) and r = b . phi for the bone b = R A e_z; a change e of w
  // moves phi by A J_l(w) e (to first order in the relative rotation).
  double TwistTerm(const body::Pose& q, int j, Eigen::RowVector3d* grad) const {
    const body::JointInfo& info = body::JointTable(j);
    const Eigen::Matrix3d& A = model.body.rest_from_joint[j];
    const Eigen::Matrix3d R = body::JointRotation<double>(model.body, j, q.data() + info.pose_offset);
    const Eigen::Matrix3d Rp = body::JointRotation<double>(model.body, j, prediction.data() + info.pose_offset);
    const Vec3 phi = RotationToAngleAxis(R * Rp.transpose());
    const Vec3 b = R * A.col(2);
    const double held = Held(info.child_part);
    // Full weight on a straight limb, a tenth once the hinge below is bent by 0.5 rad or more
    // (then the lower part shows the twist).
    const double bend = std::abs(prediction[body::JointTable(j + 1).pose_offset]);
    const double straight = std::max(0.0, 1.0 - bend / 0.5);
    const double sw = std::sqrt(o.twist_prior_weight * (0.1 + 0.9 * straight)) * held;
    if (grad) *grad = sw * b.transpose() * A * LeftJacobian(q.segment<3>(info.pose_offset));
    return sw * b.dot(phi);
  }

  // Ball joints whose three DOFs a stage moves.
  static std::vector<int> BallJoints(const Stage& st) {
    std::vector<int> out;
    for (int j = 0; j < body::kNumJoints; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      if (info.dof == 3 && std::find(st.dofs.begin(), st.dofs.end(), info.pose_offset) != st.dofs.end()) out.push_back(j);
    }
    return out;
  }

  // How much harder a part its cameras barely see is held to its prediction: 1 / confidence as a
  // residual factor (the cost's by 1 / confidence^2, up to 400 times).
  double Held(int part) const { return 1.0 / std::max(0.05, std::min(1.0, part_confidence[part])); }

  // Square root of the prior's weight on a DOF (per 10 cm for the root's position, per radian
  // else), held harder for a part its cameras barely see.
  double PriorWeight(int dof) const {
    if (dof < 3) return std::sqrt(o.prior_weight) * 10.0;
    for (int j = 0; j < body::kNumJoints; ++j) {
      const body::JointInfo& info = body::JointTable(j);
      if (dof < info.pose_offset || dof >= info.pose_offset + info.dof) continue;
      const double held = Held(info.child_part);
      return std::sqrt(o.prior_weight) * held;
    }
    return std::sqrt(o.prior_weight);
  }

  void Clamp(body::Pose* q) const { body::ClampToLimits(model.body, q); }

  // ---- solvers ---------------------------------------------------------------------------------
  void SolveLm(const Stage& st, const Correspondences& c, int iterations, body::Pose* q) {
    Evaluation ev;
    double cost = Evaluate(*q, st, c, true, &ev);
    double lambda = 1e-3;
    const int na = static_cast<int>(st.dofs.size());
    for (int it = 0; it < iterations; ++it) {
      ++this->iterations;
      Eigen::MatrixXd A = ev.H;
      for (int a = 0; a < na; ++a) A(a, a) += lambda * std::max(ev.H(a, a), 1e-9) + 1e-12;
      const Eigen::VectorXd delta = A.ldlt().solve(-ev.g);
      if (!delta.allFinite()) break;
      body::Pose trial = *q;
      for (int a = 0; a < na; ++a) trial[st.dofs[a]] += delta[a];
      Clamp(&trial);
      Evaluation ev2;
      const double cost2 = Evaluate(trial, st, c, true, &ev2);
      if (cost2 < cost) {
        const double gain = cost - cost2;
        *q = trial;
        cost = cost2;
        ev = std::move(ev2);
        lambda = std::max(lambda / 3, 1e-9);
        if (gain < 1e-10 * std::max(1.0, cost) || delta.norm() < 1e-7) break;
      } else {
        lambda *= 4;
        if (lambda > 1e6) break;
      }
    }
  }

  // Ceres: one residual block per silhouette, colour and hull observation, the stage's DOFs as
  // one parameter block with the joint limits as bounds.
  class PoseCost : public ceres::CostFunction {
   public:
    // kind 0: silhouette (point n, camera k); 1: colour (n, k); 2: hull pair; 3: prior.
    PoseCost(const Impl* impl, const Stage* st, const Correspondences* c, const body::Pose* base, int kind, int a, int b)
        : impl_(impl), st_(st), c_(c), base_(base), kind_(kind), a_(a), b_(b) {
      const int n = kind == 1 ? 3 : kind == 2 ? (impl->s.plane ? 1 : 3) : kind == 3 ? static_cast<int>(st->dofs.size() + BallJoints(*st).size()) : 1;
      set_num_residuals(n);
      mutable_parameter_block_sizes()->push_back(static_cast<int>(st->dofs.size()));
    }
    bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
      const int na = static_cast<int>(st_->dofs.size());
      body::Pose q = *base_;
      for (int i = 0; i < na; ++i) q[st_->dofs[i]] = params[0][i];
      const int nr = num_residuals();
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians && jacobians[0] ? jacobians[0] : nullptr,
                                                                                          jacobians && jacobians[0] ? nr : 0, na);
      if (J.size()) J.setZero();
      for (int r = 0; r < nr; ++r) residuals[r] = 0;
      if (kind_ == 3) {
        for (int i = 0; i < na; ++i) {
          const int dof = st_->dofs[i];
          const double w = impl_->PriorWeight(dof);
          residuals[i] = w * (q[dof] - impl_->prediction[dof]);
          if (J.size()) J(i, i) = w;
        }
        int r = na;
        for (int j : BallJoints(*st_)) {
          Eigen::RowVector3d grad;
          residuals[r] = impl_->TwistTerm(q, j, &grad);
          if (J.size()) {
            const int c0 = static_cast<int>(std::find(st_->dofs.begin(), st_->dofs.end(), body::JointTable(j).pose_offset) - st_->dofs.begin());
            J.block<1, 3>(r, c0) = grad;
          }
          ++r;
        }
        return true;
      }
      const Posed& posed = Pose(q);
      std::array<int, kNumDof> col;
      col.fill(-1);
      for (int i = 0; i < na; ++i) col[st_->dofs[i]] = i;
      Vec3 x;
      Eigen::Matrix<double, 3, Eigen::Dynamic> Jx(3, na);
      const int n = kind_ == 2 ? c_->hull[a_].first : a_;
      impl_->PointJacobian(posed, n, col, na, &x, &Jx);
      if (kind_ == 2) {
        const Vec3 d = impl_->cues->hull_points[c_->hull[a_].second].cast<double>();
        const double a = c_->norm.hull * 100.0;
        if (impl_->s.plane) {
          const Vec3 nrm = impl_->cues->hull_normals[c_->hull[a_].second].cast<double>();
          residuals[0] = a * nrm.dot(x - d);
          if (J.size()) J.row(0) = a * nrm.transpose() * Jx;
        } else {
          for (int k = 0; k < 3; ++k) {
            residuals[k] = a * (x[k] - d[k]);
            if (J.size()) J.row(k) = a * Jx.row(k);
          }
        }
        return true;
      }
      const CameraCue& cc = impl_->cues->cams[b_];
      Eigen::Vector2d uv;
      Eigen::Matrix<double, 2, 3> Ju;
      if (!cc.cam.ProjectWithJacobian(x, &uv, &Ju)) return true;
      const double inv_s = 1.0 / impl_->cues->scale;
      if (kind_ == 0) {
        double v, dx, dy;
        if (!SampleBilinear(cc.dist, uv.x(), uv.y(), 0, &v, &dx, &dy)) return true;
        const double a = c_->norm.sil * inv_s;
        residuals[0] = a * v;
        if (J.size()) J.row(0) = a * (Eigen::RowVector2d(dx, dy) * Ju) * Jx;
        return true;
      }
      const Eigen::Vector3f& target = impl_->model.colors[impl_->sample[a_]];
      const double b = c_->norm.color / impl_->o.color_sigma;
      for (int ch = 0; ch < 3; ++ch) {
        double iv, gx, gy;
        if (!SampleBilinear(cc.color, uv.x(), uv.y(), ch, &iv, &gx, &gy)) return true;
        residuals[ch] = b * (iv - target[ch]);
        if (J.size()) J.row(ch) = b * (Eigen::RowVector2d(gx, gy) * Ju) * Jx;
      }
      return true;
    }

   private:
    // Forward kinematics once per parameter value and thread (residual blocks share a pose).
    const Posed& Pose(const body::Pose& q) const {
      thread_local struct {
        const void* owner = nullptr;
        uint64_t generation = 0;
        body::Pose q = body::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
        Posed posed;
      } cache;
      if (cache.owner != impl_ || cache.generation != impl_->generation || std::memcmp(cache.q.data(), q.data(), sizeof(double) * kNumDof) != 0) {
        PoseModel(impl_->model.body, q, &cache.posed);
        cache.q = q;
        cache.owner = impl_;
        cache.generation = impl_->generation;
      }
      return cache.posed;
    }
    const Impl* impl_;
    const Stage* st_;
    const Correspondences* c_;
    const body::Pose* base_;
    int kind_, a_, b_;
  };
  uint64_t generation = 0;

  void SolveCeres(const Stage& st, const Correspondences& c, int iterations, body::Pose* q) {
    ++generation;
    const int na = static_cast<int>(st.dofs.size());
    std::vector<double> x(na);
    for (int a = 0; a < na; ++a) x[a] = (*q)[st.dofs[a]];
    const body::Pose base = *q;
    ceres::Problem::Options po;
    ceres::Problem problem(po);
    const int K = static_cast<int>(cues->cams.size());
    const bool color = UseColor() && c.norm.color > 0;
    for (size_t n = 0; n < sample.size(); ++n) {
      if (!st.parts[model.parts[sample[n]]]) continue;
      for (int k = 0; k < K; ++k) {
        problem.AddResidualBlock(new PoseCost(this, &st, &c, &base, 0, static_cast<int>(n), k),
                                 new ceres::HuberLoss(c.norm.sil * kHuberSilhouettePx), x.data());
        if (color && (c.visible[n] >> k & 1u)) {
          problem.AddResidualBlock(new PoseCost(this, &st, &c, &base, 1, static_cast<int>(n), k),
                                   new ceres::CauchyLoss(c.norm.color * kCauchyColor), x.data());
        }
      }
    }
    for (size_t h = 0; h < c.hull.size(); ++h) {
      problem.AddResidualBlock(new PoseCost(this, &st, &c, &base, 2, static_cast<int>(h), 0),
                               new ceres::HuberLoss(c.norm.hull * kHuberHullCm), x.data());
    }
    problem.AddResidualBlock(new PoseCost(this, &st, &c, &base, 3, 0, 0), nullptr, x.data());
    for (int a = 0; a < na; ++a) {
      const body::DofLimit& l = model.body.limits[st.dofs[a]];
      if (l.lower > -1e299) problem.SetParameterLowerBound(x.data(), a, l.lower);
      if (l.upper < 1e299) problem.SetParameterUpperBound(x.data(), a, l.upper);
    }
    ceres::Solver::Options so;
    so.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    so.max_num_iterations = iterations;
    so.num_threads = ThreadCount(o.threads);
    so.logging_type = ceres::SILENT;
    so.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(so, &problem, &summary);
    this->iterations += static_cast<int>(summary.iterations.size());  // atomic
    for (int a = 0; a < na; ++a) (*q)[st.dofs[a]] = x[a];
    Clamp(q);
  }

  // ---- schedules -------------------------------------------------------------------------------
  std::vector<Stage> Stages(const std::array<bool, kNumParts>& frozen) const {
    std::vector<Stage> out;
    auto all = [&] {
      Stage st;
      for (int d = 0; d < kNumDof; ++d) st.dofs.push_back(d);
      st.parts.fill(true);
      return st;
    };
    if (!s.hierarchical) {
      out.push_back(all());
    } else {
      Stage torso;
      for (int d = 0; d < 6; ++d) torso.dofs.push_back(d);
      torso.parts[body::kTorso] = true;
      out.push_back(torso);
      // Per limb: the ball joint from the whole limb (the lower part moving with it), then the
      // hinge from the lower part, then (unless strict) both joints together.
      for (int l = 0; l < 4; ++l) {
        const body::JointInfo& ball = body::JointTable(2 * l);
        const body::JointInfo& hinge = body::JointTable(2 * l + 1);
        Stage a, b, both;
        for (int k = 0; k < 3; ++k) a.dofs.push_back(ball.pose_offset + k);
        a.parts[ball.child_part] = a.parts[hinge.child_part] = true;
        b.dofs.push_back(hinge.pose_offset);
        b.parts[hinge.child_part] = true;
        both.dofs = a.dofs;
        both.dofs.push_back(hinge.pose_offset);
        both.parts = a.parts;
        out.push_back(a);
        out.push_back(b);
        out.push_back(s.limb_refine ? both : Stage{});
      }
      if (s.polish) out.push_back(all());
    }
    // Parts no camera sees keep their DOFs (the prediction).
    for (Stage& st : out) {
      std::vector<int> keep;
      for (int d : st.dofs) {
        int part = -1;
        for (int j = 0; j < body::kNumJoints; ++j) {
          const body::JointInfo& info = body::JointTable(j);
          if (d >= info.pose_offset && d < info.pose_offset + info.dof) part = info.child_part;
        }
        if (part >= 0 && frozen[part]) continue;
        keep.push_back(d);
      }
      st.dofs = keep;
      for (int p = 0; p < kNumParts; ++p)
        if (frozen[p]) st.parts[p] = false;
    }
    return out;
  }

  // Confidence per part: the share of its sample points' views that see it (visible, in an
  // image), against two views a point; 1 when every point is seen twice or more.
  std::array<double, kNumParts> Confidence(const std::vector<uint32_t>& visible) const {
    std::array<double, kNumParts> seen{};
    for (size_t n = 0; n < sample.size(); ++n) seen[model.parts[sample[n]]] += std::min(2, __builtin_popcount(visible[n]));
    std::array<double, kNumParts> conf{};
    for (int p = 0; p < kNumParts; ++p) conf[p] = sample_per_part[p] ? std::min(1.0, seen[p] / (2.0 * sample_per_part[p])) : 0.0;
    return conf;
  }

  // `visible`: Visibility at *q when the caller has it.
  int Fit(body::Pose* q, int iterations_scale, const std::array<bool, kNumParts>& frozen, const std::vector<uint32_t>* visible_at_start) {
    const int before = iterations;
    const int updates = std::max(1, o.correspondence_updates);
    const int per = std::max(1, o.iterations * iterations_scale / updates);
    std::vector<uint32_t> visible;  // once per fit: it changes little
    if (visible_at_start) {
      visible = *visible_at_start;
    } else {
      Posed start;
      PoseModel(model.body, *q, &start);
      visible = Visibility(start);
    }
    auto run = [&](const Stage& st, int it, body::Pose* pose) {
      if (st.dofs.empty()) return;
      for (int u = 0; u < updates; ++u) {
        Posed posed;
        PoseModel(model.body, *pose, &posed);
        const Correspondences c = Correspond(posed, st, visible);
        if (s.ceres) SolveCeres(st, c, it, pose);
        else SolveLm(st, c, it, pose);
      }
    };
    const std::vector<Stage> stages = Stages(frozen);
    if (!s.hierarchical) {
      for (const Stage& st : stages) run(st, per, q);
      return iterations - before;
    }
    run(stages[0], per, q);  // the torso base
    // Then each limb, the ball joint before the hinge: the four limbs are independent once the
    // torso is placed, so they run side by side (each on its own copy of the pose).
    std::array<body::Pose, 4> limb;
    ParallelFor(4, [&](int l) {
      limb[l] = *q;
      for (int k = 1; k <= 3; ++k) run(stages[3 * l + k], per, &limb[l]);
    }, s.ceres ? 1 : o.threads);
    for (int l = 0; l < 4; ++l) {
      for (int j = 2 * l; j <= 2 * l + 1; ++j) {
        const body::JointInfo& info = body::JointTable(j);
        for (int k = 0; k < info.dof; ++k) (*q)[info.pose_offset + k] = limb[l][info.pose_offset + k];
      }
    }
    if (s.polish) run(stages[13], std::max(1, per / 2), q);
    return iterations - before;
  }

  // Residual statistics of a pose over every part (full-resolution pixels, metres, levels).
  void Score(const body::Pose& q, FrameFit* f) const {
    Posed posed;
    PoseModel(model.body, q, &posed);
    double sil = 0, col = 0;
    int nsil = 0, ncol = 0, nviews = 0, agree = 0;
    Correspondences c;
    c.visible = Visibility(posed);
    f->confidence = Confidence(c.visible);
    for (size_t n = 0; n < sample.size(); ++n) {
      const int i = sample[n];
      const Vec3 x = posed.parts[model.parts[i]] * model.points[i].cast<double>();
      for (size_t k = 0; k < cues->cams.size(); ++k) {
        const CameraCue& cc = cues->cams[k];
        Eigen::Vector2d uv;
        if (!cc.cam.Project(x, &uv)) continue;
        double v;
        if (!SampleBilinear(cc.dist, uv.x(), uv.y(), 0, &v, nullptr, nullptr)) continue;
        sil += v / cues->scale;
        ++nsil;
        if (UseColor() && (c.visible[n] >> k & 1u)) {
          double d2 = 0;
          bool in = true;
          for (int ch = 0; ch < 3 && in; ++ch) {
            double iv;
            in = SampleBilinear(cc.color, uv.x(), uv.y(), ch, &iv, nullptr, nullptr);
            d2 += (iv - model.colors[i][ch]) * (iv - model.colors[i][ch]);
          }
          if (in) {
            col += d2;
            ncol += 3;
            ++nviews;
            agree += d2 < 3 * 4 * o.color_sigma * o.color_sigma;  // within 2 sigma a channel
          }
        }
      }
    }
    // Hull voxels against the nearest model point, capped at the trim distance.
    double h2 = 0;
    if (!cues->hull_points.empty()) {
      // The denser visibility set, so the model's point spacing hardly adds to the distance.
      std::vector<Eigen::Vector3f> pts(vis_sample.size());
      for (size_t n = 0; n < vis_sample.size(); ++n) pts[n] = (posed.parts[model.parts[vis_sample[n]]] * model.points[vis_sample[n]].cast<double>()).cast<float>();
      align::NearestIndex index(pts);
      std::vector<int> nn;
      std::vector<float> d2;
      index.Nearest(cues->hull_points, &nn, &d2);
      const double trim2 = o.hull_trim_m * o.hull_trim_m;
      for (float d : d2) h2 += std::min<double>(d, trim2);
      h2 /= d2.size();
    }
    // Silhouette not explained: cells of ~8 full-resolution pixels inside a silhouette that no
    // posed model point covers (with a one-cell margin), over all cameras.
    {
      const double cell = std::max(1.0, 8.0 * cues->scale);
      int64_t inside = 0, uncovered = 0;
      for (const CameraCue& cc : cues->cams) {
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
      f->unexplained = inside ? static_cast<double>(uncovered) / inside : 0.0;
    }
    f->silhouette_px = nsil ? sil / nsil : 0.0;
    f->hull_rms_m = std::sqrt(h2);
    f->color_rms = ncol ? std::sqrt(col / ncol) : 0.0;
    f->color_agree = nviews ? static_cast<double>(agree) / nviews : 0.0;
    // Starts are compared by this cost: the silhouette cues, and colour where there is colour
    // (a body turned front to back fits the silhouettes nearly as well; its colours do not).
    f->cost = f->silhouette_px / o.fail_silhouette_px + f->unexplained / o.fail_unexplained + f->color_rms / (4 * o.color_sigma);
  }

  bool Passes(const FrameFit& f) const { return f.silhouette_px <= o.fail_silhouette_px && f.unexplained <= o.fail_unexplained; }

  // Which of two fits of one frame to keep: one that passes the failure test; between two that
  // pass, the one whose colours agree clearly better (a body turned front to back fits the
  // silhouettes as well); else the lower cost.
  bool Better(const FrameFit& a, const FrameFit& b) const {
    const bool pa = Passes(a), pb = Passes(b);
    if (pa != pb) return pa;
    if (pa && UseColor() && std::abs(a.color_agree - b.color_agree) > 0.02) return a.color_agree > b.color_agree;
    return a.cost < b.cost;
  }

  body::Pose Predict() const {
    body::Pose q = history.back();
    if (history.size() >= 2) q += o.prediction_damping * (history.back() - history[history.size() - 2]);
    Clamp(&q);
    return q;
  }

  // The first frame: the rest pose standing on the hull's floor print, headings every 90 degrees.
  // Headings every 90 degrees, each with the legs together and striding either way (two legs
  // that start together can both settle in one leg's silhouette).
  std::vector<body::Pose> InitialStarts() const {
    std::vector<body::Pose> out;
    const int hip_l = body::JointTable(body::kHipL).pose_offset, hip_r = body::JointTable(body::kHipR).pose_offset;
    for (int k = 0; k < 12; ++k) {
      body::Pose q = body::RestPose(model.body);
      const double stride = k % 3 == 0 ? 0.0 : k % 3 == 1 ? 0.35 : -0.35;
      q[hip_l] = stride;
      q[hip_r] = -stride;
      Clamp(&q);
      const Vec3 root = model.body.root_in_rest;
      q[0] = cues->hull_centre.x();
      q[1] = cues->hull_centre.y();
      q[2] = root.z() - model_min_z + cues->hull_min_z;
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

  FrameFit Track(const FrameCues& fc, int frame, const body::Pose* initial) {
    cues = &fc;
    Timer timer;
    iterations = 0;
    FrameFit best;
    best.frame = frame;
    std::vector<body::Pose> starts;
    std::array<bool, kNumParts> frozen{};
    std::vector<uint32_t> predicted_visible;
    if (history.empty()) {
      if (initial) starts.push_back(*initial);
      else starts = InitialStarts();
    } else {
      starts.push_back(Predict());
      Posed posed;
      PoseModel(model.body, starts[0], &posed);
      predicted_visible = Visibility(posed);
      const auto conf = Confidence(predicted_visible);
      // A part no camera sees keeps its last estimate (not extrapolated) and is left out of
      // the fit.
      part_confidence = conf;
      for (int p = 1; p < kNumParts; ++p) {
        frozen[p] = conf[p] < 0.1;
        if (!frozen[p]) continue;
        const body::JointInfo& info = body::JointTable(body::PartJoint(p));
        for (int k = 0; k < info.dof; ++k) starts[0][info.pose_offset + k] = history.back()[info.pose_offset + k];
      }
    }
    // `visible`: the Visibility at q when already known.
    auto attempt = [&](body::Pose q, int scale, const std::vector<uint32_t>* visible) {
      trim_scale = scale > 1 ? 4.0 : 1.0;
      prediction = q;
      Fit(&q, scale, frozen, visible);
      FrameFit f;
      f.pose = q;
      Score(q, &f);
      return f;
    };
    const bool search = history.empty() && !initial;
    const int searched = search ? static_cast<int>(starts.size()) : 0;
    bool have = false;
    if (search) {
      // The first frame from no guess: every start fitted, the best four refined.
      std::vector<FrameFit> first;
      for (const body::Pose& q0 : starts) {
        first.push_back(attempt(q0, kFirstFrameScale, nullptr));
      }
      std::sort(first.begin(), first.end(), [](const FrameFit& a, const FrameFit& b) { return a.cost < b.cost; });
      first.resize(std::min<size_t>(first.size(), kFirstFrameKeep));
      starts.clear();
      for (const FrameFit& f : first) starts.push_back(f.pose);
    }
    for (size_t i = 0; i < starts.size(); ++i) {
      const body::Pose& q0 = starts[i];
      FrameFit f = attempt(q0, search ? kFirstFrameScale : 1, i == 0 && !predicted_visible.empty() ? &predicted_visible : nullptr);
      if (!have || Better(f, best)) {
        f.frame = frame;
        best = f;
        have = true;
      }
    }
    best.starts = static_cast<int>(starts.size()) + searched;
    if (!Passes(best)) {
      best.failed = true;
      if (o.recover) {
        // Other starts: the last pose without velocity, the limbs at rest, then a longer fit.
        std::vector<body::Pose> retry;
        if (!history.empty()) {
          retry.push_back(history.back());
          body::Pose rest = best.pose;
          for (int d = 6; d < kNumDof; ++d) rest[d] = 0;
          retry.push_back(rest);
        } else {
          retry = InitialStarts();
        }
        for (const body::Pose& q0 : retry) {
          FrameFit f = attempt(q0, 3, nullptr);
          ++best.starts;
          if (Better(f, best)) {
            f.frame = frame;
            f.failed = true;
            f.starts = best.starts;
            best = f;
          }
          if (Passes(best)) break;
        }
        best.recovered = Passes(best);
      }
      best.lost = !Passes(best);
    }
    best.iterations = iterations.load();
    best.ms_fit = timer.ElapsedMs();
    history.push_back(best.pose);
    return best;
  }
};

Tracker::Tracker(TrackModel model, TrackOptions options) : impl_(std::make_unique<Impl>(std::move(model), std::move(options))) {}
Tracker::~Tracker() = default;
FrameFit Tracker::Track(const FrameCues& cues, int frame, const body::Pose* initial) { return impl_->Track(cues, frame, initial); }
void Tracker::Continue(const std::vector<body::Pose>& fitted) { impl_->history = fitted; }
const TrackOptions& Tracker::options() const { return impl_->o; }
bool Tracker::uses_color() const { return impl_->s.color; }
std::vector<std::pair<std::string, std::string>> Tracker::Used() const { return impl_->Used(); }

}  // namespace mmt::track
