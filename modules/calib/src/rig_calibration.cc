#include "mmt/calib/rig_calibration.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>

#include "mmt/core/error.h"
#include "mmt/core/rotation.h"
#include "mmt/core/stats.h"
#include "mmt/core/timer.h"

namespace mmt::calib {
namespace {

using capture::Camera;
using capture::Rig;

// Normalised, undistorted coordinates of a pixel (skew and lens removed).
Eigen::Vector2d Normalised(const Camera& c, const Eigen::Vector2d& px) { return c.Undistort(c.DistortedOf(px)); }

// PnP in normalised coordinates (the camera's whole lens removed first). Candidates: SQPnP (any
// configuration of 3 or more points, coplanar too) and, for coplanar points, both of IPPE's
// solutions; each refined by Levenberg-Marquardt, the one with the smallest reprojection error kept
// (OpenCV 4.6's IPPE alone picks the wrong one of its pair for some oblique views of a plane).
bool SolvePnP(const Camera& cam, const std::vector<Eigen::Vector3d>& object, const std::vector<Eigen::Vector2d>& pixels, Rigid3d* cam_from_object) {
  if (object.size() < 4) return false;
  std::vector<cv::Point3d> obj;
  std::vector<cv::Point2d> img;
  std::vector<Eigen::Vector2d> normalised;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& x : object) mean += x;
  mean /= static_cast<double>(object.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < object.size(); ++i) {
    obj.emplace_back(object[i].x(), object[i].y(), object[i].z());
    normalised.push_back(Normalised(cam, pixels[i]));
    img.emplace_back(normalised.back().x(), normalised.back().y());
    scatter += (object[i] - mean) * (object[i] - mean).transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(scatter, Eigen::ComputeFullU);
  const Eigen::Vector3d sv = svd.singularValues();
  if (sv(1) < 1e-12 * std::max(1.0, sv(0))) return false;  // collinear: no pose
  const bool coplanar = sv(2) < 1e-10 * sv(0);
  const cv::Mat k = cv::Mat::eye(3, 3, CV_64F);
  auto pose_of = [](const cv::Mat& rvec, const cv::Mat& tvec) {
    return Rigid3d(AngleAxisToRotation<double>(Eigen::Vector3d(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2))),
                   Eigen::Vector3d(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2)));
  };
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](const Rigid3d& pose) {
    double err = 0;
    for (size_t i = 0; i < object.size(); ++i) {
      const Eigen::Vector3d p = pose * object[i];
      if (p.z() <= 0 || !std::isfinite(p.z())) return;
      err += (p.head<2>() / p.z() - normalised[i]).squaredNorm();
    }
    if (err < best) best = err, *cam_from_object = pose;
  };
  try {
    cv::Mat rvec, tvec;
    if (cv::solvePnP(obj, img, k, cv::noArray(), rvec, tvec, false, cv::SOLVEPNP_SQPNP)) {
      cv::solvePnPRefineLM(obj, img, k, cv::noArray(), rvec, tvec);
      consider(pose_of(rvec, tvec));
    }
    if (coplanar) {
      // IPPE wants the plane z = 0: move the points there, solve, move back.
      Eigen::Matrix3d plane_from_object = svd.matrixU().transpose();
      if (plane_from_object.determinant() < 0) plane_from_object.row(2) *= -1;
      const Rigid3d plane(plane_from_object, -plane_from_object * mean);
      std::vector<cv::Point3d> flat;
      for (const Eigen::Vector3d& x : object) {
        const Eigen::Vector3d p = plane * x;
        flat.emplace_back(p.x(), p.y(), 0.0);
      }
      std::vector<cv::Mat> rvecs, tvecs;
      const int n = cv::solvePnPGeneric(flat, img, k, cv::noArray(), rvecs, tvecs, false, cv::SOLVEPNP_IPPE);
      for (int i = 0; i < n; ++i) {
        cv::solvePnPRefineLM(flat, img, k, cv::noArray(), rvecs[i], tvecs[i]);
        consider(pose_of(rvecs[i], tvecs[i]) * plane);
      }
    }
  } catch (const cv::Exception&) {
  }
  return std::isfinite(best);
}

// Projection through intrinsics held in a block of 9: fx fy cx cy k1 k2 p1 p2 k3 (skew and the
// rational k4..k6 fixed, from the camera as given).
struct Lens {
  double skew = 0, k4 = 0, k5 = 0, k6 = 0;

  template <typename T>
  void Project(const T* intr, const T* p, T* pixel) const {
    const T x = p[0] / p[2], y = p[1] / p[2];
    const T r2 = x * x + y * y;
    const T num = T(1) + r2 * (intr[4] + r2 * (intr[5] + r2 * intr[8]));
    const T den = T(1) + r2 * (T(k4) + r2 * (T(k5) + r2 * T(k6)));
    const T c = num / den;
    const T xd = x * c + T(2) * intr[6] * x * y + intr[7] * (r2 + T(2) * x * x);
    const T yd = y * c + intr[6] * (r2 + T(2) * y * y) + T(2) * intr[7] * x * y;
    pixel[0] = intr[0] * xd + T(skew) * yd + intr[2];
    pixel[1] = intr[1] * yd + intr[3];
  }
};

// A board corner: board frame -> world -> camera -> pixel.
struct BoardCornerCost {
  Eigen::Vector3d corner;
  Eigen::Vector2d observed;
  Lens lens;
  template <typename T>
  bool operator()(const T* cam, const T* board, const T* intr, T* residual) const {
    const T c[3] = {T(corner.x()), T(corner.y()), T(corner.z())};
    T w[3], p[3], px[2];
    ceres::AngleAxisRotatePoint(board, c, w);
    for (int i = 0; i < 3; ++i) w[i] += board[3 + i];
    ceres::AngleAxisRotatePoint(cam, w, p);
    for (int i = 0; i < 3; ++i) p[i] += cam[3 + i];
    lens.Project(intr, p, px);
    residual[0] = px[0] - T(observed.x());
    residual[1] = px[1] - T(observed.y());
    return true;
  }
};

// A point of known world coordinates.
struct WorldPointCost {
  Eigen::Vector3d point;
  Eigen::Vector2d observed;
  Lens lens;
  template <typename T>
  bool operator()(const T* cam, const T* intr, T* residual) const {
    const T x[3] = {T(point.x()), T(point.y()), T(point.z())};
    T p[3], px[2];
    ceres::AngleAxisRotatePoint(cam, x, p);
    for (int i = 0; i < 3; ++i) p[i] += cam[3 + i];
    lens.Project(intr, p, px);
    residual[0] = px[0] - T(observed.x());
    residual[1] = px[1] - T(observed.y());
    return true;
  }
};

std::array<double, 6> Block(const Rigid3d& r) {
  const Eigen::Vector3d w = RotationToAngleAxis(r.rotation);
  return {w.x(), w.y(), w.z(), r.translation.x(), r.translation.y(), r.translation.z()};
}
Rigid3d FromBlock(const std::array<double, 6>& b) {
  return Rigid3d(AngleAxisToRotation<double>(Eigen::Vector3d(b[0], b[1], b[2])), Eigen::Vector3d(b[3], b[4], b[5]));
}

}  // namespace

RigErrors CompareRigs(const Rig& estimate, const Rig& truth, bool align) {
  if (estimate.size() != truth.size())
    throw Error("compare rigs: " + std::to_string(estimate.size()) + " cameras against " + std::to_string(truth.size()));
  const int n = truth.size();
  Rigid3d truth_from_estimate;
  if (align && n >= 3) {
    Eigen::Vector3d me = Eigen::Vector3d::Zero(), mt = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      me += estimate[k].CenterInWorld();
      mt += truth[k].CenterInWorld();
    }
    me /= n;
    mt /= n;
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    for (int k = 0; k < n; ++k) h += (estimate[k].CenterInWorld() - me) * (truth[k].CenterInWorld() - mt).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1 : 1;
    const Eigen::Matrix3d r = svd.matrixV() * d * svd.matrixU().transpose();
    truth_from_estimate = Rigid3d(r, mt - r * me);
  }
  RigErrors e;
  for (int k = 0; k < n; ++k) {
    const Camera& a = estimate[k];
    const Camera& t = truth[k];
    const Rigid3d cam_from_truthworld = a.cam_from_world * truth_from_estimate.Inverse();
    e.rot_err_deg.push_back(RotationAngleBetween(cam_from_truthworld.rotation, t.cam_from_world.rotation) * 180.0 / M_PI);
    e.pos_err_mm.push_back(1000.0 * ((truth_from_estimate * a.CenterInWorld()) - t.CenterInWorld()).norm());
    e.focal_err_pct.push_back(100.0 * std::max(std::abs(a.fx / t.fx - 1), std::abs(a.fy / t.fy - 1)));
    e.principal_err_px.push_back(std::hypot(a.cx - t.cx, a.cy - t.cy));
    double ray = 0;
    const Eigen::Matrix3d truthworld_from_cam = cam_from_truthworld.rotation.transpose();
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 9; ++i) {
        const Eigen::Vector2d px(i * (t.width - 1) / 8.0, j * (t.height - 1) / 6.0);
        // The estimate's ray in its camera's frame, turned into the truth's world (aligned).
        const Eigen::Vector3d de = truthworld_from_cam * (a.cam_from_world.rotation * a.RayThrough(px).direction);
        const Eigen::Vector3d dt = t.RayThrough(px).direction;
        ray = std::max(ray, std::atan2(de.cross(dt).norm(), de.dot(dt)) * 180.0 / M_PI);
      }
    e.ray_err_deg.push_back(ray);
  }
  auto max_of = [](const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); };
  e.max_rot_err_deg = max_of(e.rot_err_deg);
  e.max_pos_err_mm = max_of(e.pos_err_mm);
  e.max_focal_err_pct = max_of(e.focal_err_pct);
  e.max_principal_err_px = max_of(e.principal_err_px);
  e.max_ray_err_deg = max_of(e.ray_err_deg);
  e.median_rot_err_deg = Median(e.rot_err_deg);
  e.median_pos_err_mm = Median(e.pos_err_mm);
  return e;
}

// The board frame turned 180 degrees about x: the floor board's z (into the board, away from the
// camera above it) becomes up.
Rigid3d WorldFromFloorBoard() { return Rigid3d(Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix(), Eigen::Vector3d::Zero()); }

std::string FloorPointName(int corner) {
  char name[16];
  std::snprintf(name, sizeof name, "floor%03d", corner);
  return name;
}

PointObservations FloorBoardPoints(const BoardSpec& board, const std::vector<std::string>& camera_names, const std::vector<BoardDetection>& found) {
  if (camera_names.size() != found.size()) throw Error("floor board: one detection per camera is needed");
  PointObservations out;
  const std::vector<Eigen::Vector3d> corners = board.Corners();
  for (size_t i = 0; i < corners.size(); ++i) out.points[FloorPointName(static_cast<int>(i))] = WorldFromFloorBoard() * corners[i];
  for (size_t k = 0; k < found.size(); ++k)
    for (size_t i = 0; i < found[k].ids.size(); ++i) out.pixels[camera_names[k]][FloorPointName(found[k].ids[i])] = found[k].pixels[i];
  return out;
}

RigCalibrationResult CalibrateRig(const Rig& cameras, const BoardObservations* boards, const PointObservations* points,
                                  const RigCalibrationOptions& o) {
  if (!boards && !points) throw Error("calibrate rig: neither board images nor points to pose the cameras by");
  const int nc = cameras.size();
  if (nc == 0) throw Error("calibrate rig: no cameras");
  const int nv = boards ? static_cast<int>(boards->detections.empty() ? 0 : boards->detections[0].size()) : 0;
  if (boards && static_cast<int>(boards->detections.size()) != nc)
    throw Error("calibrate rig: board detections for " + std::to_string(boards->detections.size()) + " cameras, the rig has " + std::to_string(nc));
  RigCalibrationResult res;
  res.rig = cameras;
  Timer timer;

  // PnP of every board view in every camera that found it.
  const std::vector<Eigen::Vector3d> corners = boards ? boards->board.Corners() : std::vector<Eigen::Vector3d>();
  std::vector<std::vector<bool>> seen(nc, std::vector<bool>(nv, false));
  std::vector<std::vector<Rigid3d>> cam_from_board(nc, std::vector<Rigid3d>(nv));
  std::vector<std::vector<std::vector<bool>>> use(nc, std::vector<std::vector<bool>>(nv));  // per corner; empty: all
  for (int k = 0; k < nc && boards; ++k) {
    for (int v = 0; v < nv; ++v) {
      const BoardDetection& d = boards->detections[k][v];
      if (!d.found()) continue;
      std::vector<Eigen::Vector3d> obj;
      for (int id : d.ids) obj.push_back(corners.at(id));
      if (SolvePnP(cameras[k], obj, d.pixels, &cam_from_board[k][v])) {
        seen[k][v] = true;
        // Corners the view's own pose does not explain (a detector's slip on a steep or blurred
        // board) are left out of the adjustment: over max(2 px, 4 x the view's median error).
        std::vector<double> err(d.ids.size());
        for (size_t i = 0; i < d.ids.size(); ++i) {
          Eigen::Vector2d p;
          err[i] = cameras[k].Project(cam_from_board[k][v] * obj[i], &p) ? (p - d.pixels[i]).norm() : 1e9;
        }
        std::vector<double> sorted = err;
        std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
        const double limit = std::max(2.0, 4 * sorted[sorted.size() / 2]);
        std::vector<bool> keep(d.ids.size(), true);
        int dropped = 0;
        for (size_t i = 0; i < d.ids.size(); ++i) dropped += !(keep[i] = err[i] <= limit);
        if (dropped > 0) {
          use[k][v] = keep;
          res.notes.push_back(cameras[k].name + ": view " + std::to_string(v) + ": " + std::to_string(dropped) + " of " +
                              std::to_string(d.ids.size()) + " corners left out (over " + std::to_string(static_cast<int>(std::ceil(limit))) +
                              " px from the view's pose)");
        }
      } else {
        res.notes.push_back(cameras[k].name + ": view " + std::to_string(v) + ": no board pose (too few corners or degenerate)");
      }
    }
  }

  std::vector<bool> cam_known(nc, false), view_known(nv, false);
  std::vector<Rigid3d> world_from_board(nv);
  // Cameras posed by the points.
  if (points) {
    for (int k = 0; k < nc; ++k) {
      const auto it = points->pixels.find(cameras[k].name);
      if (it == points->pixels.end()) continue;
      std::vector<Eigen::Vector3d> obj;
      std::vector<Eigen::Vector2d> px;
      for (const auto& [name, uv] : it->second) {
        obj.push_back(points->points.at(name));
        px.push_back(uv);
      }
      if (obj.size() < 4) {
        res.notes.push_back(cameras[k].name + ": " + std::to_string(obj.size()) + " points, 4 are needed for its pose from the points");
        continue;
      }
      Rigid3d pose;
      if (SolvePnP(cameras[k], obj, px, &pose)) {
        res.rig.cameras[k].cam_from_world = pose;
        cam_known[k] = true;
      } else {
        res.notes.push_back(cameras[k].name + ": no pose from its " + std::to_string(obj.size()) + " points (collinear, or PnP failed)");
      }
    }
  } else if (nv > 0) {
    // The floor view: given, else the first seen by the most cameras.
    int best = -1, best_count = 0;
    for (int v = 0; v < nv; ++v) {
      int n = 0;
      for (int k = 0; k < nc; ++k) n += seen[k][v];
      if (n > best_count) best = v, best_count = n;
    }
    const int f = o.floor_view >= 0 ? o.floor_view : best;
    if (f < 0 || f >= nv) throw Error("calibrate rig: no board view found by any camera");
    int seen_f = 0;
    for (int k = 0; k < nc; ++k) seen_f += seen[k][f];
    if (seen_f == 0) throw Error("calibrate rig: the floor view " + std::to_string(f) + " shows the board to no camera");
    res.floor_view = f;
    world_from_board[f] = WorldFromFloorBoard();
    view_known[f] = true;
  }
  // Chain: cameras through known views, views through known cameras, until nothing changes.
  for (bool changed = true; changed && boards;) {
    changed = false;
    for (int k = 0; k < nc; ++k) {
      if (cam_known[k]) continue;
      for (int v = 0; v < nv; ++v) {
        if (!view_known[v] || !seen[k][v]) continue;
        res.rig.cameras[k].cam_from_world = cam_from_board[k][v] * world_from_board[v].Inverse();
        cam_known[k] = changed = true;
        break;
      }
    }
    for (int v = 0; v < nv; ++v) {
      if (view_known[v]) continue;
      for (int k = 0; k < nc; ++k) {
        if (!cam_known[k] || !seen[k][v]) continue;
        world_from_board[v] = res.rig.cameras[k].cam_from_world.Inverse() * cam_from_board[k][v];
        view_known[v] = changed = true;
        break;
      }
    }
  }
  std::vector<std::string> unposed;
  for (int k = 0; k < nc; ++k)
    if (!cam_known[k]) unposed.push_back(cameras[k].name);
  if (!unposed.empty()) {
    std::string names;
    for (const std::string& n : unposed) names += (names.empty() ? "" : ", ") + n;
    std::string why = points && !boards ? "sees none of the points (or too few: 4 are needed)"
                                        : "shares no board view with the posed cameras and sees too few points";
    if (!points && boards) why = "shares no board view with the cameras posed from the floor view";
    throw Error("calibrate rig: camera " + names + " " + why + "; it cannot be posed");
  }
  // An observation the chained poses do not explain (a board detected turned half round, or a
  // camera whose view was read wrong) is left out: its error through the camera's pose and the
  // view's board pose over max(10 px, 10 x the median observation's).
  if (boards) {
    std::vector<std::pair<double, std::pair<int, int>>> errs;
    for (int k = 0; k < nc; ++k)
      for (int v = 0; v < nv; ++v) {
        if (!seen[k][v] || !view_known[v]) continue;
        const BoardDetection& d = boards->detections[k][v];
        const Rigid3d cam_from_board_chained = res.rig.cameras[k].cam_from_world * world_from_board[v];
        double s2 = 0;
        int n = 0;
        for (size_t i = 0; i < d.ids.size(); ++i) {
          Eigen::Vector2d p;
          const bool ok = cameras[k].Project(cam_from_board_chained * corners[d.ids[i]], &p);
          s2 += ok ? (p - d.pixels[i]).squaredNorm() : 1e12;
          ++n;
        }
        errs.push_back({std::sqrt(s2 / std::max(1, n)), {k, v}});
      }
    if (!errs.empty()) {
      std::vector<double> e;
      for (const auto& x : errs) e.push_back(x.first);
      std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
      const double limit = std::max(10.0, 10 * e[e.size() / 2]);
      for (const auto& [err, kv] : errs) {
        if (err <= limit) continue;
        seen[kv.first][kv.second] = false;
        std::ostringstream m;
        m.precision(3);
        m << cameras[kv.first].name << ": view " << kv.second << ": left out: " << err << " px RMS through the poses the other views give (over "
          << limit << "; a board detected turned half round?)";
        res.notes.push_back(m.str());
      }
    }
  }
  res.ms_pnp = timer.ElapsedMs();

  // Bundle adjustment.
  std::vector<std::array<double, 6>> cam_block(nc), board_block(nv);
  std::vector<std::array<double, 9>> intr(nc);
  for (int k = 0; k < nc; ++k) {
    const Camera& c = cameras[k];
    cam_block[k] = Block(res.rig.cameras[k].cam_from_world);
    intr[k] = {c.fx, c.fy, c.cx, c.cy, c.distortion[0], c.distortion[1], c.distortion[2], c.distortion[3], c.distortion[4]};
  }
  for (int v = 0; v < nv; ++v) board_block[v] = Block(world_from_board[v]);
  ceres::Problem problem;
  auto loss = [&]() -> ceres::LossFunction* { return o.huber_px > 0 ? new ceres::HuberLoss(o.huber_px) : nullptr; };
  std::vector<int> per_camera(nc, 0);
  int residuals = 0;
  for (int k = 0; k < nc; ++k) {
    const Camera& c = cameras[k];
    const Lens lens{c.skew, c.distortion[5], c.distortion[6], c.distortion[7]};
    for (int v = 0; v < nv; ++v) {
      if (!seen[k][v] || !view_known[v]) continue;
      const BoardDetection& d = boards->detections[k][v];
      for (size_t i = 0; i < d.ids.size(); ++i) {
        if (!use[k][v].empty() && !use[k][v][i]) continue;
        auto* cost = new ceres::AutoDiffCostFunction<BoardCornerCost, 2, 6, 6, 9>(new BoardCornerCost{corners[d.ids[i]], d.pixels[i], lens});
        problem.AddResidualBlock(cost, loss(), cam_block[k].data(), board_block[v].data(), intr[k].data());
        ++per_camera[k];
      }
    }
    if (points) {
      const auto it = points->pixels.find(c.name);
      if (it != points->pixels.end())
        for (const auto& [name, uv] : it->second) {
          auto* cost = new ceres::AutoDiffCostFunction<WorldPointCost, 2, 6, 9>(new WorldPointCost{points->points.at(name), uv, lens});
          problem.AddResidualBlock(cost, loss(), cam_block[k].data(), intr[k].data());
          ++per_camera[k];
        }
    }
    residuals += 2 * per_camera[k];
  }
  int free_params = 0;
  for (int v = 0; v < nv; ++v) {
    if (!problem.HasParameterBlock(board_block[v].data())) continue;
    if (!points && v == res.floor_view)
      problem.SetParameterBlockConstant(board_block[v].data());
    else
      free_params += 6;
  }
  for (int k = 0; k < nc; ++k) {
    free_params += 6;
    if (!problem.HasParameterBlock(intr[k].data())) continue;
    if (!o.refine_intrinsics) {
      problem.SetParameterBlockConstant(intr[k].data());
      continue;
    }
    // fx fy cx cy, and the coefficients the camera's model has (those it holds at zero stay zero).
    std::vector<int> fixed;
    for (int i = 4; i < 9; ++i)
      if (intr[k][i] == 0) fixed.push_back(i);
    if (!fixed.empty()) problem.SetManifold(intr[k].data(), new ceres::SubsetManifold(9, fixed));
    free_params += 9 - static_cast<int>(fixed.size());
  }
  for (int k = 0; k < nc; ++k) {
    res.observations[cameras[k].name] = per_camera[k];
  }
  // PnP's own errors, for the report.
  auto rms_of = [&](std::map<std::string, double>* out) {
    double all = 0;
    int n = 0;
    for (int k = 0; k < nc; ++k) {
      double s = 0;
      int m = 0;
      const Lens lens{cameras[k].skew, cameras[k].distortion[5], cameras[k].distortion[6], cameras[k].distortion[7]};
      for (int v = 0; v < nv; ++v) {
        if (!seen[k][v] || !view_known[v]) continue;
        const BoardDetection& d = boards->detections[k][v];
        for (size_t i = 0; i < d.ids.size(); ++i) {
          if (!use[k][v].empty() && !use[k][v][i]) continue;
          double r[2];
          BoardCornerCost{corners[d.ids[i]], d.pixels[i], lens}(cam_block[k].data(), board_block[v].data(), intr[k].data(), r);
          s += r[0] * r[0] + r[1] * r[1];
          ++m;
        }
      }
      if (points && points->pixels.count(cameras[k].name))
        for (const auto& [name, uv] : points->pixels.at(cameras[k].name)) {
          double r[2];
          WorldPointCost{points->points.at(name), uv, lens}(cam_block[k].data(), intr[k].data(), r);
          s += r[0] * r[0] + r[1] * r[1];
          ++m;
        }
      (*out)[cameras[k].name] = m ? std::sqrt(s / m) : 0;
      all += s;
      n += m;
    }
    return n ? std::sqrt(all / n) : 0.0;
  };
  rms_of(&res.rms_pnp_px);

  timer.Reset();
  ceres::Solver::Options so;
  so.linear_solver_type = nv > 0 ? ceres::SPARSE_SCHUR : ceres::DENSE_QR;
  so.max_num_iterations = o.max_iterations;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 2;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.ms_adjust = timer.ElapsedMs();
  if (!summary.IsSolutionUsable()) throw Error("calibrate rig: the bundle adjustment failed: " + summary.message);
  res.rms_all_px = rms_of(&res.rms_px);
  for (int k = 0; k < nc; ++k) {
    Camera& c = res.rig.cameras[k];
    c.cam_from_world = FromBlock(cam_block[k]);
    c.fx = intr[k][0];
    c.fy = intr[k][1];
    c.cx = intr[k][2];
    c.cy = intr[k][3];
    for (int i = 0; i < 5; ++i) c.distortion[i] = intr[k][4 + i];
  }
  res.world_from_board.assign(nv, Rigid3d());
  res.view_used.assign(nv, false);
  for (int v = 0; v < nv; ++v) {
    res.view_used[v] = problem.HasParameterBlock(board_block[v].data());
    if (res.view_used[v]) res.world_from_board[v] = FromBlock(board_block[v]);
  }

  // Standard deviations: the covariance of the parameters, scaled by the residuals' variance.
  timer.Reset();
  res.uncertainty.assign(nc, CameraUncertainty());
  const double dof = std::max(1, residuals - free_params);
  const double sigma2 = 2.0 * summary.final_cost / dof;
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.null_space_rank = -1;
  co.min_reciprocal_condition_number = 1e-14;
  if (free_params > 300) co.algorithm_type = ceres::SPARSE_QR;  // DENSE_SVD is cubic in the parameters
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  for (int k = 0; k < nc; ++k) {
    blocks.emplace_back(cam_block[k].data(), cam_block[k].data());
    if (o.refine_intrinsics) blocks.emplace_back(intr[k].data(), intr[k].data());
  }
  if (cov.Compute(blocks, &problem)) {
    for (int k = 0; k < nc; ++k) {
      Eigen::Matrix<double, 6, 6, Eigen::RowMajor> s;
      cov.GetCovarianceBlock(cam_block[k].data(), cam_block[k].data(), s.data());
      s *= sigma2;
      CameraUncertainty& u = res.uncertainty[k];
      for (int i = 0; i < 3; ++i) u.rotation_deg(i) = std::sqrt(std::max(0.0, s(i, i))) * 180.0 / M_PI;
      // The centre -R^T t: its Jacobian by central differences.
      Eigen::Matrix<double, 3, 6> j;
      for (int i = 0; i < 6; ++i) {
        std::array<double, 6> a = cam_block[k], b = cam_block[k];
        const double h = 1e-7;
        a[i] += h;
        b[i] -= h;
        j.col(i) = (FromBlock(a).Inverse().translation - FromBlock(b).Inverse().translation) / (2 * h);
      }
      const Eigen::Matrix3d sc = j * s * j.transpose();
      for (int i = 0; i < 3; ++i) u.centre_mm(i) = 1000.0 * std::sqrt(std::max(0.0, sc(i, i)));
      if (o.refine_intrinsics) {
        const int m = problem.ParameterBlockTangentSize(intr[k].data());
        Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> si(m, m);
        cov.GetCovarianceBlockInTangentSpace(intr[k].data(), intr[k].data(), si.data());  // fx fy cx cy come first
        for (int i = 0; i < 4; ++i) u.intrinsics_px(i) = std::sqrt(std::max(0.0, sigma2 * si(i, i)));
      }
    }
  } else {
    res.notes.push_back("the covariance could not be computed (a parameter the observations do not fix): no standard deviations");
  }
  res.ms_covariance = timer.ElapsedMs();
  for (int v = 0; v < nv; ++v)
    if (boards && !res.view_used[v]) {
      int n = 0;
      for (int k = 0; k < nc; ++k) n += boards->detections[k][v].found();
      res.notes.push_back("view " + (v < static_cast<int>(boards->view_names.size()) ? boards->view_names[v] : std::to_string(v)) + ": left out (" +
                          (n ? "its board's pose is not linked to the world" : "no camera found the board") + ")");
    }
  return res;
}

}  // namespace mmt::calib
