#include "mmt/motion/foot_plants.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>

#include "mmt/core/error.h"
#include "mmt/core/finite.h"

namespace mmt::motion {
namespace {

struct FootSites {
  int heel, toe, ankle;
};

std::array<FootSites, 2> FindFootSites(const body::BodyModel& model) {
  std::array<FootSites, 2> s{};
  const char* side[2] = {"_l", "_r"};
  for (int k = 0; k < 2; ++k) {
    const std::string h = std::string("heel") + side[k], t = std::string("toe") + side[k], a = std::string("ankle") + side[k];
    s[k] = {model.FindSite(h), model.FindSite(t), model.FindSite(a)};
    if (s[k].heel < 0 || s[k].toe < 0 || s[k].ankle < 0) {
      throw Error("foot contacts: model '" + model.name + "' has no " + h + ", " + t + " or " + a + " site");
    }
  }
  return s;
}

Eigen::Vector3d SitePosition(const std::array<Rigid3d, body::kNumParts>& parts, const body::Site& s) { return parts[s.part] * s.point_in_rest; }

// The DOFs the plant solver moves: the root position, then per leg the hip's three and the knee.
std::vector<int> SolvedDofs() {
  std::vector<int> d = {0, 1, 2};
  for (int j : {body::kHipL, body::kKneeL, body::kHipR, body::kKneeR}) {
    const body::JointInfo& info = body::JointTable(j);
    for (int i = 0; i < info.dof; ++i) d.push_back(info.pose_offset + i);
  }
  return d;
}

}  // namespace

FootContacts DetectFootContacts(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s,
                                const FootContactOptions& o) {
  const auto sites = FindFootSites(model);
  const int n = static_cast<int>(poses.size());
  // Per frame and foot: the lowest site's height and the foot centre.
  std::vector<std::array<double, 2>> low(n);
  std::vector<std::array<Eigen::Vector3d, 2>> centre(n);
  double floor = 1e300;
  for (int f = 0; f < n; ++f) {
    const auto parts = body::WorldFromParts(model, poses[f]);
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d h = SitePosition(parts, model.sites[sites[k].heel]), t = SitePosition(parts, model.sites[sites[k].toe]),
                            a = SitePosition(parts, model.sites[sites[k].ankle]);
      low[f][k] = std::min({h.z(), t.z(), a.z()});
      centre[f][k] = 0.5 * (h + t);
      floor = std::min(floor, low[f][k]);
    }
  }
  FootContacts c;
  for (int k = 0; k < 2; ++k) {
    c[k].assign(n, false);
    for (int f = 0; f < n; ++f) {
      // Horizontal speed by central differences (one-sided at the ends).
      const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
      double speed = 0;
      if (b > a && frame_time_s > 0) {
        const Eigen::Vector3d d = centre[b][k] - centre[a][k];
        speed = std::hypot(d.x(), d.y()) / ((b - a) * frame_time_s);
      }
      c[k][f] = low[f][k] - floor <= o.contact_height_m && speed <= o.contact_speed_m_s;
    }
    // Drop short runs.
    for (int f = 0; f < n;) {
      if (!c[k][f]) {
        ++f;
        continue;
      }
      int e = f;
      while (e < n && c[k][e]) ++e;
      if (e - f < o.min_contact_frames)
        for (int g = f; g < e; ++g) c[k][g] = false;
      f = e;
    }
  }
  return c;
}

std::array<std::vector<Eigen::Vector3d>, 2> FootCentres(const body::BodyModel& model, const std::vector<body::Pose>& poses) {
  const auto sites = FindFootSites(model);
  std::array<std::vector<Eigen::Vector3d>, 2> c;
  for (const body::Pose& p : poses) {
    const auto parts = body::WorldFromParts(model, p);
    for (int k = 0; k < 2; ++k)
      c[k].push_back(0.5 * (SitePosition(parts, model.sites[sites[k].heel]) + SitePosition(parts, model.sites[sites[k].toe])));
  }
  return c;
}

FootSkate MeasureFootSkate(const body::BodyModel& model, const std::vector<body::Pose>& poses, double frame_time_s, const FootContacts& contacts) {
  const auto centre = FootCentres(model, poses);
  FootSkate s;
  std::array<double, 2> travel{}, time{};
  for (int k = 0; k < 2; ++k) {
    const int n = static_cast<int>(std::min(poses.size(), contacts[k].size()));
    for (int f = 0; f < n; ++f) {
      if (!contacts[k][f]) continue;
      ++s.planted_frames;
      if (f > 0 && contacts[k][f - 1]) {
        const Eigen::Vector3d d = centre[k][f] - centre[k][f - 1];
        travel[k] += std::hypot(d.x(), d.y());
        time[k] += frame_time_s;
      }
    }
  }
  for (int k = 0; k < 2; ++k) s.foot_mm_per_s[k] = time[k] > 0 ? 1e3 * travel[k] / time[k] : 0.0;
  s.planted_s = time[0] + time[1];
  s.mm_per_s = s.planted_s > 0 ? 1e3 * (travel[0] + travel[1]) / s.planted_s : 0.0;
  return s;
}

std::vector<body::Pose> RetargetFootPlants(const body::BodyModel& model, const std::vector<body::Pose>& poses, const FootContacts& contacts,
                                           const FootPlantOptions& o, FootPlantReport* report) {
  const auto sites = FindFootSites(model);
  const int n = static_cast<int>(poses.size());
  const std::vector<int> dofs = SolvedDofs();
  const int nv = static_cast<int>(dofs.size());
  auto planted = [&](int k, int f) { return f >= 0 && f < static_cast<int>(contacts[k].size()) && contacts[k][f]; };

  // One target for heel and toe per contact run: their mean positions over the run.
  std::array<std::vector<Eigen::Vector3d>, 2> heel_target, toe_target;
  for (int k = 0; k < 2; ++k) {
    heel_target[k].assign(n, Eigen::Vector3d::Zero());
    toe_target[k].assign(n, Eigen::Vector3d::Zero());
    for (int f = 0; f < n;) {
      if (!planted(k, f)) {
        ++f;
        continue;
      }
      int e = f;
      Eigen::Vector3d h = Eigen::Vector3d::Zero(), t = Eigen::Vector3d::Zero();
      for (; planted(k, e); ++e) {
        const auto parts = body::WorldFromParts(model, poses[e]);
        h += SitePosition(parts, model.sites[sites[k].heel]);
        t += SitePosition(parts, model.sites[sites[k].toe]);
      }
      for (int g = f; g < e; ++g) {
        heel_target[k][g] = h / (e - f);
        toe_target[k][g] = t / (e - f);
      }
      f = e;
    }
  }

  FootPlantReport rep;
  const double sw = std::sqrt(o.dof_weight);
  std::vector<Eigen::VectorXd> delta(n);
  std::vector<bool> solved(n, false);
  for (int f = 0; f < n; ++f) {
    const bool pk[2] = {planted(0, f), planted(1, f)};
    if (!pk[0] && !pk[1]) continue;
    const body::Pose& p0 = poses[f];
    auto residual = [&](const body::Pose& p) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(12 + nv);
      const auto parts = body::WorldFromParts(model, p);
      for (int k = 0; k < 2; ++k) {
        if (!pk[k]) continue;
        r.segment<3>(6 * k) = SitePosition(parts, model.sites[sites[k].heel]) - heel_target[k][f];
        r.segment<3>(6 * k + 3) = SitePosition(parts, model.sites[sites[k].toe]) - toe_target[k][f];
      }
      for (int i = 0; i < nv; ++i) r[12 + i] = sw * (p[dofs[i]] - p0[dofs[i]]);
      return r;
    };
    body::Pose p = p0;
    Eigen::VectorXd r = residual(p);
    double cost = r.squaredNorm(), mu = 1e-6;
    for (int it = 0; it < o.iterations; ++it) {
      Eigen::MatrixXd J(r.size(), nv);
      for (int i = 0; i < nv; ++i) {
        const double h = 1e-6;
        body::Pose a = p, b = p;
        a[dofs[i]] += h;
        b[dofs[i]] -= h;
        J.col(i) = (residual(a) - residual(b)) / (2 * h);
      }
      const Eigen::MatrixXd A = J.transpose() * J;
      const Eigen::VectorXd g = J.transpose() * r;
      bool improved = false;
      for (int tries = 0; tries < 8 && !improved; ++tries) {
        Eigen::MatrixXd Ad = A;
        Ad.diagonal().array() += mu * (1.0 + A.diagonal().array());
        const Eigen::VectorXd step = Ad.ldlt().solve(-g);
        body::Pose q = p;
        for (int i = 0; i < nv; ++i) q[dofs[i]] += step[i];
        body::ClampToLimits(model, &q);
        const Eigen::VectorXd rq = residual(q);
        if (rq.squaredNorm() < cost) {
          p = q;
          r = rq;
          cost = rq.squaredNorm();
          mu = std::max(1e-9, mu * 0.3);
          improved = true;
        } else {
          mu *= 10;
        }
      }
      if (!improved) break;
    }
    for (int k = 0; k < 2; ++k)
      if (pk[k]) rep.residual_mm_max = std::max({rep.residual_mm_max, 1e3 * r.segment<3>(6 * k).norm(), 1e3 * r.segment<3>(6 * k + 3).norm()});
    delta[f] = Eigen::VectorXd(nv);
    for (int i = 0; i < nv; ++i) delta[f][i] = p[dofs[i]] - p0[dofs[i]];
    solved[f] = true;
    ++rep.solved_frames;
  }

  // Frames between contacts: the corrections of the nearest solved frames on either side, faded.
  std::vector<body::Pose> out = poses;
  const int b = std::max(0, o.blend_frames);
  for (int f = 0; f < n; ++f) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(nv);
    if (solved[f]) {
      d = delta[f];
    } else {
      int l = f - 1, r = f + 1;
      while (l >= 0 && !solved[l] && f - l <= b) --l;
      while (r < n && !solved[r] && r - f <= b) ++r;
      const bool hl = l >= 0 && solved[l] && f - l <= b, hr = r < n && solved[r] && r - f <= b;
      if (hl && hr) {
        const double t = static_cast<double>(f - l) / (r - l);
        d = (1 - t) * delta[l] + t * delta[r];
      } else if (hl) {
        d = delta[l] * (1.0 - static_cast<double>(f - l) / (b + 1));
      } else if (hr) {
        d = delta[r] * (1.0 - static_cast<double>(r - f) / (b + 1));
      }
    }
    for (int i = 0; i < nv; ++i) out[f][dofs[i]] += d[i];
    body::ClampToLimits(model, &out[f]);
  }
  if (report) *report = rep;
  CheckAllFinite(out, "foot plants", "frame");
  return out;
}

}  // namespace mmt::motion
