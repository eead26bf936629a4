// The tracker's objective (objective.h): forward kinematics with the DOFs' axes, visibility,
// the hull correspondences, and the robust cost of a pose with its normal equations.

#include "objective.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "mmt/align/nearest.h"
#include "mmt/core/error.h"
#include "mmt/core/parallel.h"
#include "mmt/core/so3_jacobian.h"

namespace mmt::track {

using Vec3 = Eigen::Vector3d;

void PoseModel(const body::BodyModel& m, const body::Pose& q, Posed* out) {
  body::WorldFromParts<double>(m, q.data(), &out->parts);
  const Vec3 root(q[0], q[1], q[2]);
  const Eigen::Matrix3d jl0 = So3LeftJacobian(Vec3(q[3], q[4], q[5]));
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
      const Eigen::Matrix3d a = parent.rotation * m.rest_from_joint[j] * So3LeftJacobian(w);
      for (int k = 0; k < 3; ++k) axes.push_back({info.pose_offset + k, false, a.col(k), c});
    } else {
      axes.push_back({info.pose_offset, false, parent.rotation * m.HingeAxis(j), c});
    }
    chain[info.child_part] = std::move(axes);
  }
}

Objective::Objective(TrackModel model, TrackOptions options)
    : model_(std::move(model)), options_(std::move(options)), settings_(ResolveSettings(options_)) {
  if (model_.points.empty()) throw Error("track: the model " + model_.source + " has no surface points");
  model_.body.Check();
  // The sample: each part its share of model_points, at least 60 (spread by stride).
  std::array<std::vector<int>, kNumParts> by_part;
  for (size_t i = 0; i < model_.points.size(); ++i) {
    if (model_.parts[i] < kNumParts) by_part[model_.parts[i]].push_back(static_cast<int>(i));
  }
  const double total = static_cast<double>(model_.points.size());
  for (int p = 0; p < kNumParts; ++p) {
    const auto& v = by_part[p];
    if (v.empty()) continue;
    const int want = std::min<int>(v.size(), std::max(60, static_cast<int>(std::lround(options_.model_points * v.size() / total))));
    const double step = static_cast<double>(v.size()) / want;
    for (int k = 0; k < want; ++k) sample_.push_back(v[static_cast<size_t>(k * step)]);
    sample_per_part_[p] = want;
  }
  const size_t nv = std::min<size_t>(model_.points.size(), 8000);
  const double step = static_cast<double>(model_.points.size()) / nv;
  for (size_t k = 0; k < nv; ++k) vis_sample_.push_back(static_cast<int>(k * step));
  model_min_z_ = 1e300;
  for (const auto& p : model_.points) model_min_z_ = std::min(model_min_z_, static_cast<double>(p.z()));
}

// ---- correspondences and visibility ----------------------------------------------------------
std::vector<uint32_t> Objective::Visibility(const Posed& posed) const {
  const int K = static_cast<int>(cues_->cams.size());
  std::vector<uint32_t> visible(sample_.size(), 0);
  // Visibility: a z-buffer of the posed model per camera, cells of ~5 full-resolution pixels.
  const double cell = std::max(1.0, 5.0 * cues_->scale);
  ParallelFor(
      K,
      [&](int k) {
        const capture::Camera& cam = cues_->cams[k].cam;
        const int gw = static_cast<int>(std::ceil(cam.width / cell)) + 1, gh = static_cast<int>(std::ceil(cam.height / cell)) + 1;
        std::vector<float> z(static_cast<size_t>(gw) * gh, std::numeric_limits<float>::infinity());
        auto cell_of = [&](const Vec3& x, double* depth) -> int {
          Eigen::Vector2d uv;
          if (!cam.Project(x, &uv, depth) || !cam.InImage(uv)) return -1;
          const int cx = static_cast<int>((uv.x() + 0.5) / cell), cy = static_cast<int>((uv.y() + 0.5) / cell);
          return cy * gw + cx;
        };
        for (int i : vis_sample_) {
          double d;
          const int ci = cell_of(posed.parts[model_.parts[i]] * model_.points[i].cast<double>(), &d);
          if (ci >= 0) z[ci] = std::min(z[ci], static_cast<float>(d));
        }
        const Vec3 centre = cam.CenterInWorld();
        for (size_t n = 0; n < sample_.size(); ++n) {
          const int i = sample_[n];
          const Rigid3d& T = posed.parts[model_.parts[i]];
          const Vec3 x = T * model_.points[i].cast<double>();
          const Vec3 nrm = T.rotation * model_.normals[i].cast<double>();
          if (nrm.dot(centre - x) <= 0) continue;
          double d;
          const int ci = cell_of(x, &d);
          if (ci < 0) continue;
          // The cameras run on different threads and share each point's word: the bit is set
          // atomically (a plain |= lost other cameras' bits now and then, so the same frame tracked
          // twice could differ).
          if (d <= z[ci] + 0.04) std::atomic_ref<uint32_t>(visible[n]).fetch_or(1u << k, std::memory_order_relaxed);
        }
      },
      options_.threads);
  return visible;
}

Correspondences Objective::Correspond(const Posed& posed, const Stage& st, std::vector<uint32_t> visible) const {
  Correspondences c;
  const int K = static_cast<int>(cues_->cams.size());
  c.visible = std::move(visible);
  // Hull voxels to their nearest posed model point (FLANN), normals agreeing, trimmed.
  std::vector<Eigen::Vector3f> posed_pts(sample_.size());
  for (size_t n = 0; n < sample_.size(); ++n) {
    const int i = sample_[n];
    posed_pts[n] = (posed.parts[model_.parts[i]] * model_.points[i].cast<double>()).cast<float>();
  }
  if (!cues_->hull_points.empty()) {
    const double trim = trim_scale_ * options_.hull_trim_m;
    const double trim2 = trim_scale_ * trim_scale_ * options_.hull_trim_m * options_.hull_trim_m;
    // Only the voxels within the trim of the box around the stage's parts are looked up: any
    // other is either farther than the trim from its nearest point or nearest to a part the stage
    // leaves out, and both are dropped below (a limb's stage looks up a tenth of the hull). The
    // box is widened by a millimetre so that rounding never drops a voxel the test keeps.
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::infinity()), hi = -lo;
    for (size_t n = 0; n < sample_.size(); ++n) {
      if (!st.parts[model_.parts[sample_[n]]]) continue;
      lo = lo.cwiseMin(posed_pts[n]);
      hi = hi.cwiseMax(posed_pts[n]);
    }
    const Eigen::Vector3f reach = Eigen::Vector3f::Constant(static_cast<float>(trim + 1e-3));
    lo -= reach;
    hi += reach;
    std::vector<Eigen::Vector3f> queries;
    std::vector<int> query_voxel;
    for (size_t j = 0; j < cues_->hull_points.size(); ++j) {
      const Eigen::Vector3f& h = cues_->hull_points[j];
      if ((h.array() < lo.array()).any() || (h.array() > hi.array()).any()) continue;
      queries.push_back(h);
      query_voxel.push_back(static_cast<int>(j));
    }
    align::NearestIndex index(posed_pts);
    std::vector<int> nn;
    std::vector<float> d2;
    index.Nearest(queries, &nn, &d2);
    for (size_t q = 0; q < nn.size(); ++q) {
      const size_t j = query_voxel[q];
      if (nn[q] < 0 || d2[q] > trim2) continue;
      const int i = sample_[nn[q]];
      if (!st.parts[model_.parts[i]]) continue;
      const Vec3 nrm = posed.parts[model_.parts[i]].rotation * model_.normals[i].cast<double>();
      if (nrm.dot(cues_->hull_normals[j].cast<double>()) < 0) continue;
      c.hull.emplace_back(nn[q], static_cast<int>(j));
    }
  }
  // Each cue's weight spread over its residual count.
  int nsil = 0, ncol = 0;
  for (size_t n = 0; n < sample_.size(); ++n) {
    if (!st.parts[model_.parts[sample_[n]]]) continue;
    nsil += K;
    ncol += 3 * __builtin_popcount(c.visible[n]);
  }
  c.norm.sil = std::sqrt(options_.silhouette_weight / std::max(1, nsil));
  c.norm.hull = std::sqrt(options_.hull_weight / std::max<size_t>(1, c.hull.size() * (settings_.plane ? 1 : 3)));
  c.norm.color = UseColor() ? std::sqrt(options_.color_weight / std::max(1, ncol)) : 0.0;
  return c;
}

std::array<double, kNumParts> Objective::Confidence(const std::vector<uint32_t>& visible) const {
  std::array<double, kNumParts> seen{};
  for (size_t n = 0; n < sample_.size(); ++n) seen[model_.parts[sample_[n]]] += std::min(2, __builtin_popcount(visible[n]));
  std::array<double, kNumParts> conf{};
  for (int p = 0; p < kNumParts; ++p) conf[p] = sample_per_part_[p] ? std::min(1.0, seen[p] / (2.0 * sample_per_part_[p])) : 0.0;
  return conf;
}

// ---- the cost ---------------------------------------------------------------------------------
void Objective::PointJacobian(const Posed& posed, int n, const std::array<int, kNumDof>& col, int na, Vec3* x,
                              Eigen::Matrix<double, 3, Eigen::Dynamic>* J) const {
  const int i = sample_[n];
  const int p = model_.parts[i];
  *x = posed.parts[p] * model_.points[i].cast<double>();
  J->setZero(3, na);
  for (const DofAxis& a : posed.chain[p]) {
    const int c = col[a.dof];
    if (c < 0) continue;
    J->col(c) = a.translation ? a.axis : Vec3(a.axis.cross(*x - a.centre));
  }
}

void Robust(double r, double delta, bool cauchy, double* rho, double* w) {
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

double Objective::Evaluate(const body::Pose& q, const Stage& st, const Correspondences& c, bool jac, Evaluation* ev) const {
  Posed posed;
  PoseModel(model_.body, q, &posed);
  const int na = static_cast<int>(st.dofs.size());
  std::array<int, kNumDof> col;
  col.fill(-1);
  for (int a = 0; a < na; ++a) col[st.dofs[a]] = a;
  const int K = static_cast<int>(cues_->cams.size());
  const bool color = UseColor() && c.norm.color > 0;
  const double sil_scale = SilhouetteScale(c), color_scale = ColorScale(c), hull_scale = HullScale(c);
  const int n_items = static_cast<int>(sample_.size() + c.hull.size());
  // A fixed number of chunks, whatever the threads: each chunk's sums are added in chunk order, so
  // the cost and the normal equations are the same to the bit on any number of threads (and so
  // on any number of MPI ranks, docs/scale.md).
  constexpr int kChunks = 8;
  const int threads = n_items > 1500 ? ThreadCount(options_.threads) : 1;
  const int chunks = n_items > 1500 ? kChunks : 1;
  std::vector<Evaluation> part(chunks);
  for (auto& e : part) {
    if (jac) {
      e.H.setZero(na, na);
      e.g.setZero(na);
    }
  }
  ParallelFor(
      chunks,
      [&](int t) {
        Evaluation& e = part[t];
        Eigen::Matrix<double, 3, Eigen::Dynamic> Jx(3, na);
        Eigen::RowVectorXd row(na);
        // The normal equations a block of residuals at a time: rows sqrt(w) dr/dq and sqrt(w) r
        // gathered, then H += Jb^T Jb (one symmetric rank-k update) and g += Jb^T rb, instead of a
        // rank-1 update per residual (IRLS weights are never negative).
        constexpr int kBlock = 64;
        Eigen::MatrixXd Jb(jac ? kBlock : 0, na);
        Eigen::VectorXd rb(jac ? kBlock : 0);
        int nb = 0;
        auto flush = [&] {
          if (nb == 0) return;
          e.H.selfadjointView<Eigen::Lower>().rankUpdate(Jb.topRows(nb).transpose());
          e.g.noalias() += Jb.topRows(nb).transpose() * rb.head(nb);
          nb = 0;
        };
        auto add = [&](double r, double delta, bool cauchy) {
          double rho, w;
          Robust(r, delta, cauchy, &rho, &w);
          e.cost += rho;
          if (jac) {
            const double s = std::sqrt(w);
            Jb.row(nb) = s * row;
            rb[nb] = s * r;
            if (++nb == kBlock) flush();
          }
        };
        const int begin = static_cast<int>(static_cast<int64_t>(n_items) * t / chunks);
        const int end = static_cast<int>(static_cast<int64_t>(n_items) * (t + 1) / chunks);
        for (int item = begin; item < end; ++item) {
          if (item < static_cast<int>(sample_.size())) {
            const int n = item;
            if (!st.parts[model_.parts[sample_[n]]]) continue;
            Vec3 x;
            PointJacobian(posed, n, col, na, &x, &Jx);
            for (int k = 0; k < K; ++k) {
              const CameraCue& cc = cues_->cams[k];
              Projection proj;
              if (!Project(cc, x, &proj)) continue;
              double r;
              bool flat;
              if (!SilhouetteResidual(cc, proj, Jx, sil_scale, &r, jac ? &row : nullptr, &flat)) continue;
              if (!flat) add(r, c.norm.sil * kHuberSilhouettePx, false);
              if (color && (c.visible[n] >> k & 1u)) {
                const Eigen::Vector3f& target = model_.colors[sample_[n]];
                for (int ch = 0; ch < 3; ++ch) {
                  if (!ColorResidual(cc, proj, Jx, ch, target[ch], color_scale, &r, jac ? &row : nullptr)) break;
                  add(r, c.norm.color * kCauchyColor, true);
                }
              }
            }
          } else {
            const auto& [n, j] = c.hull[item - sample_.size()];
            Vec3 x;
            PointJacobian(posed, n, col, na, &x, &Jx);
            const Vec3 d = cues_->hull_points[j].cast<double>();
            if (settings_.plane) {
              add(HullPlaneResidual(x, Jx, d, cues_->hull_normals[j].cast<double>(), hull_scale, jac ? &row : nullptr), c.norm.hull * kHuberHullCm,
                  false);
            } else {
              for (int k = 0; k < 3; ++k) add(HullPointResidual(x, Jx, d, k, hull_scale, jac ? &row : nullptr), c.norm.hull * kHuberHullCm, false);
            }
          }
        }
        flush();
      },
      threads);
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
    const double r = w * (q[dof] - prediction_[dof]);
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
double Objective::TwistTerm(const body::Pose& q, int j, Eigen::RowVector3d* grad) const {
  const body::JointInfo& info = body::JointTable(j);
  const Eigen::Matrix3d& A = model_.body.rest_from_joint[j];
  const Eigen::Matrix3d R = body::JointRotation<double>(model_.body, j, q.data() + info.pose_offset);
  const Eigen::Matrix3d Rp = body::JointRotation<double>(model_.body, j, prediction_.data() + info.pose_offset);
  const Vec3 phi = RotationToAngleAxis(R * Rp.transpose());
  const Vec3 b = R * A.col(2);
  const double held = Held(info.child_part);
  // Full weight on a straight limb, a tenth once the hinge below is bent by 0.5 rad or more
  // (then the lower part shows the twist).
  const double bend = std::abs(prediction_[body::JointTable(j + 1).pose_offset]);
  const double straight = std::max(0.0, 1.0 - bend / 0.5);
  const double sw = std::sqrt(options_.twist_prior_weight * (0.1 + 0.9 * straight)) * held;
  if (grad) *grad = sw * b.transpose() * A * So3LeftJacobian(q.segment<3>(info.pose_offset));
  return sw * b.dot(phi);
}

// Ball joints whose three DOFs a stage moves.
std::vector<int> BallJoints(const Stage& st) {
  std::vector<int> out;
  for (int j = 0; j < body::kNumJoints; ++j) {
    const body::JointInfo& info = body::JointTable(j);
    if (info.dof == 3 && std::find(st.dofs.begin(), st.dofs.end(), info.pose_offset) != st.dofs.end()) out.push_back(j);
  }
  return out;
}

// How much harder a part its cameras barely see is held to its prediction: 1 / confidence as a
// residual factor (the cost's by 1 / confidence^2, up to 400 times).
double Objective::Held(int part) const { return 1.0 / std::max(0.05, std::min(1.0, part_confidence_[part])); }

// Square root of the prior's weight on a DOF (per 10 cm for the root's position, per radian
// else), held harder for a part its cameras barely see.
double Objective::PriorWeight(int dof) const {
  if (dof < 3) return std::sqrt(options_.prior_weight) * 10.0;
  for (int j = 0; j < body::kNumJoints; ++j) {
    const body::JointInfo& info = body::JointTable(j);
    if (dof < info.pose_offset || dof >= info.pose_offset + info.dof) continue;
    const double held = Held(info.child_part);
    return std::sqrt(options_.prior_weight) * held;
  }
  return std::sqrt(options_.prior_weight);
}

}  // namespace mmt::track
