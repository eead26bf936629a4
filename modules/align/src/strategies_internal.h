#pragma once
// Pieces the strategies share (strategies.cc, gicp.cc).

#include <flann/flann.hpp>

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include "mmt/align/strategy.h"

namespace mmt::align {

// Up to `max` indices spread evenly over 0..n-1 (all of them when max <= 0).
inline std::vector<int> Subsample(int n, int max) {
  std::vector<int> idx;
  if (n <= 0) return idx;
  const int m = max > 0 ? std::min(n, max) : n;
  idx.reserve(m);
  for (int i = 0; i < m; ++i) idx.push_back(static_cast<int>(static_cast<int64_t>(i) * n / m));
  return idx;
}

// Nearest neighbours among a frame's surface voxels: FLANN, a single kd-tree (leaf 10).
class SurfaceIndex {
 public:
  explicit SurfaceIndex(const std::vector<Eigen::Vector3f>& pts) : data_(pts.size() * 3) {
    for (size_t i = 0; i < pts.size(); ++i) {
      for (int k = 0; k < 3; ++k) data_[i * 3 + k] = pts[i][k];
    }
    if (!pts.empty()) {
      index_ = std::make_unique<flann::Index<flann::L2_Simple<float>>>(flann::Matrix<float>(data_.data(), pts.size(), 3),
                                                                      flann::KDTreeSingleIndexParams(10));
      index_->buildIndex();
    }
  }
  // Index and squared distance of the nearest point to each query.
  void Nearest(const std::vector<Eigen::Vector3f>& q, std::vector<int>* idx, std::vector<float>* d2) const {
    idx->assign(q.size(), -1);
    d2->assign(q.size(), std::numeric_limits<float>::infinity());
    if (!index_ || q.empty()) return;
    std::vector<float> qd(q.size() * 3);
    for (size_t i = 0; i < q.size(); ++i) {
      for (int k = 0; k < 3; ++k) qd[i * 3 + k] = q[i][k];
    }
    flann::Matrix<float> qm(qd.data(), q.size(), 3);
    flann::Matrix<int> im(idx->data(), q.size(), 1);
    flann::Matrix<float> dm(d2->data(), q.size(), 1);
    index_->knnSearch(qm, im, dm, 1, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
  }

 private:
  std::vector<float> data_;
  std::unique_ptr<flann::Index<flann::L2_Simple<float>>> index_;
};

// The motion is parametrised about a centre c near the points (the source's centroid):
// M x = R(w) (x - c) + c + t. About the world origin, a scene far from it couples rotation and
// translation so strongly (a 1e-6 rad step moves points by 1 mm at 1 km) that the solver stalls.

// What every start of one Align call reuses: the nearest-neighbour index of each frame's surface
// voxels, built on first use.
struct Strategy::PairCache {
  PairCache(const FrameObservation& from, const FrameObservation& to) : from_(from), to_(to) {}
  const SurfaceIndex& From() {
    if (!from_index_) from_index_ = std::make_unique<SurfaceIndex>(from_.surface.points);
    return *from_index_;
  }
  const SurfaceIndex& To() {
    if (!to_index_) to_index_ = std::make_unique<SurfaceIndex>(to_.surface.points);
    return *to_index_;
  }

 private:
  const FrameObservation& from_;
  const FrameObservation& to_;
  std::unique_ptr<SurfaceIndex> from_index_, to_index_;
};

// PCL's Generalized-ICP (gicp.cc: PCL's registration headers stay in that file).
std::unique_ptr<Strategy> MakeGicpStrategy();

}  // namespace mmt::align
