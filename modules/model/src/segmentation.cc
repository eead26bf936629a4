// Which model points move with an exercise's part (exercise_estimator.h; NeighbourGraph and
// KeepLargestComponents in articulated.h): the first guess from the rest's motion, then the
// evidence per point spread over the surface graph.

#include "exercise_estimator.h"

#include <algorithm>
#include <deque>

#include "mmt/core/error.h"
#include "mmt/core/parallel.h"

namespace mmt::model {

using Vec3 = Eigen::Vector3d;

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

void ExerciseEstimator::InitialSegmentation() {
  const int N = static_cast<int>(points_.size());
  const int F = static_cast<int>(frames_.size());
  const std::vector<int> sub = Spread(AllIndices(N), options_.base_points);
  base_motion_.assign(F, Rigid3d::Identity());
  ParallelFor(
      F - 1, [&](int t) { base_motion_[t + 1] = AlignBase(t + 1, Rigid3d::Identity(), sub); }, options_.threads);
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
    throw Error("exercise: no part of the body moves out of the first frame's silhouettes (" + std::to_string(count) + " of " + std::to_string(N) +
                " points; " + std::to_string(cams_.size()) + " cameras, " + std::to_string(frames_.size()) +
                " frames: too few to see the limb move? the quick demo's 8 cameras and 12 frames an exercise suffice)");
  }
  turn_centre_ = prior_ = centre_ = ProximalEnd();
}

// Evidence per point: its silhouette cost when it stays with the rest minus when it moves with
// the part, summed over frames; labels where it is clear, spread over the graph elsewhere.
int ExerciseEstimator::Segment() {
  const int N = static_cast<int>(points_.size());
  const int F = static_cast<int>(frames_.size());
  evidence_.assign(N, 0.0f);
  ParallelFor(
      N,
      [&](int i) {
        double s = 0;
        for (int t = 1; t < F; ++t) {
          s += PointCost(cams_, frames_[t], base_motion_[t] * points_[i], cap_px_) -
               PointCost(cams_, frames_[t], base_motion_[t] * (relative_[t] * points_[i]), cap_px_);
        }
        evidence_[i] = static_cast<float>(s);
      },
      options_.threads);
  // Clear labels; of each, only its largest connected piece seeds the rest (a point near a hinge's
  // axis line does not move, so noise there must not start a second part).
  std::vector<int> label(N, -1);
  for (int i = 0; i < N; ++i) {
    if (evidence_[i] > options_.segment_px)
      label[i] = 1;
    else if (evidence_[i] < -options_.segment_px)
      label[i] = 0;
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
        if (!in[j])
          touches = true;
        else if (comp[j] < 0)
          comp[j] = s, stack.push_back(j);
      }
    }
    if (!touches) continue;
    for (int i : members) l[i] = 1, ++changes;
  }
  return changes;
}

}  // namespace mmt::model
