#pragma once
// Pieces the strategies share (strategies.cc, gicp.cc).

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include "mmt/align/nearest.h"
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

// Nearest neighbours among a frame's surface voxels.
using SurfaceIndex = NearestIndex;

// The motion is parametrised about a centre c near the points (the source's centroid):
// M x = R(w) (x - c) + c + t. About the world origin, a scene far from it couples rotation and
// translation so strongly (a 1e-6 rad step moves points by 1 mm at 1 km) that the solver stalls.

// What every start of one Align call reuses: the nearest-neighbour index of each frame's surface
// voxels, built on first use.
struct Strategy::PairCache {
  // It keeps references to both frames, which must outlive it (temporaries are refused).
  PairCache(const FrameObservation& from, const FrameObservation& to) : from_(from), to_(to) {}
  PairCache(FrameObservation&&, const FrameObservation&) = delete;
  PairCache(const FrameObservation&, FrameObservation&&) = delete;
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
