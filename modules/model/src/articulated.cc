// Articulated shape from silhouette across time (articulated.h): what the estimate sees of each
// frame, the estimate of one exercise from start to end, and the public entry points. The
// estimator's parts are in part_motion.cc, joint_centre.cc and segmentation.cc (exercise_estimator.h).

#include "mmt/model/articulated.h"

#include "exercise_estimator.h"

#include <algorithm>
#include <cmath>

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

using Vec3 = Eigen::Vector3d;

namespace {

// Capped silhouette distance (pixels) of a point in one camera, or -1 when it leaves the image.
float SilhouetteCost(const capture::Camera& cam, const ImageF& dt, const Vec3& p, float cap) {
  Eigen::Vector2d px;
  double z = 0;
  if (!cam.Project(p, &px, &z) || z <= 0) return -1.0f;
  const int x = static_cast<int>(std::lround(px.x())), y = static_cast<int>(std::lround(px.y()));
  if (x < 0 || y < 0 || x >= dt.width || y >= dt.height) return -1.0f;
  return std::min(dt.at(x, y), cap);
}

}  // namespace

float PointCost(const std::vector<capture::Camera>& cams, const ExerciseFrame& f, const Vec3& p, float cap) {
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

namespace {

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

}  // namespace

void ExerciseEstimator::Observe(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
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
          throw Error("exercise frame " + std::to_string(t) + ": " + std::to_string(im.mask.size()) + " masks for " + std::to_string(cams_.size()) +
                      " cameras");
        }
        ExerciseFrame& f = frames_[t];
        f.masks = im.mask;
        std::vector<const Image8*> masks;
        for (size_t k = 0; k < cams_.size(); ++k) {
          f.dt.push_back(align::SilhouetteDistance(im.mask[k]));
          masks.push_back(&f.masks[k]);
        }
        for (const ImageF& d : f.dt) {
          f.dt_grid.push_back(std::make_unique<DistanceGrid>(d.data.data(), 0, d.height, 0, d.width));
          f.dt_interp.push_back(std::make_unique<DistanceInterpolator>(*f.dt_grid.back()));
        }
        if (im.color.size() == cams_.size() && !model_.colors.empty()) {
          f.colors = im.color;
          for (const Image8& c : f.colors) {
            f.color_grid.push_back(std::make_unique<ColorGrid>(c.data.data(), 0, c.height, 0, c.width));
            f.color_interp.push_back(std::make_unique<ColorInterpolator>(*f.color_grid.back()));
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

void ExerciseEstimator::Prepare(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
  Timer t;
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
  InitialSegmentation();
  relative_.assign(F, Rigid3d::Identity());
}

void ExerciseEstimator::AlignBaseMotions() {
  std::vector<int> base_idx;
  for (size_t i = 0; i < points_.size(); ++i) {
    if (!moving_[i]) base_idx.push_back(static_cast<int>(i));
  }
  const std::vector<int> sub = Spread(base_idx, options_.base_points);
  const std::vector<Rigid3d> base_prev = base_motion_;
  ParallelFor(
      static_cast<int>(frames_.size()) - 1, [&](int k) { base_motion_[k + 1] = AlignBase(k + 1, base_prev[k + 1], sub); }, options_.threads);
  IndexParts();
}

std::vector<Rigid3d> ExerciseEstimator::Candidates(int f) const {
  std::vector<Rigid3d> cand = {Rigid3d::Identity(), relative_[f - 1]};
  if (f >= 2) cand.push_back(relative_[f - 1] * relative_[f - 2].Inverse() * relative_[f - 1]);
  // Exercises move smoothly: the search spans up to search_deg about the last frame's motion.
  static const std::vector<Vec3> kAxes = SphereDirections(40);
  for (const Vec3& ax : kAxes) {
    for (double deg = 10; deg <= options_.search_deg + 1e-9; deg += 10)
      cand.push_back(MotionAbout(ax * deg * M_PI / 180, centre_) * relative_[f - 1]);
  }
  return cand;
}

ExerciseResult ExerciseEstimator::Run(const std::vector<capture::FrameImages>& images, const hull::HullVolume& volume) {
  Timer total;
  Prepare(images, volume);
  const int F = static_cast<int>(frames_.size());
  const Rigid3d P = result_.exercise_from_model;
  Timer t;
  double ms_align = 0, ms_joint = 0, ms_segment = 0;
  for (int round = 0; round < std::max(1, options_.alternations); ++round) {
    t.Reset();
    AlignBaseMotions();
    const std::vector<Rigid3d> prev = relative_;
    for (int f = 1; f < F; ++f) {
      // The first round searches; later ones refine the last round's motion under the new labels.
      const std::vector<Rigid3d> cand = round > 0 ? std::vector<Rigid3d>{prev[f]} : Candidates(f);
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

ExerciseResult EstimateJoint(const std::vector<capture::Camera>& cameras, const std::vector<capture::FrameImages>& frames, const ModelSurface& model,
                             bool hinge, const hull::HullVolume& volume, const ExerciseOptions& options) {
  if (cameras.empty()) throw Error("exercise: no cameras");
  ExerciseEstimator e(cameras, model, hinge, options);
  return e.Run(frames, volume);
}

ExerciseResult EstimateJoint(const capture::CaptureFolder& capture, const std::string& sequence, int joint, const ModelSurface& model,
                             const ExerciseOptions& options) {
  const capture::SequenceInfo& seq = capture.Sequence(sequence);
  std::vector<capture::FrameImages> frames(seq.frames);
  ParallelFor(
      seq.frames, [&](int f) { frames[f] = capture.LoadFrame(sequence, f, options.color_weight > 0 && !model.colors.empty()); }, options.threads);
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
