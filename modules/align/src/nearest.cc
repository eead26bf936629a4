#include "mmt/align/nearest.h"

#include <flann/flann.hpp>

#include <limits>

namespace mmt::align {

struct NearestIndex::Impl {
  std::vector<float> data;
  std::unique_ptr<flann::Index<flann::L2_Simple<float>>> index;
};

namespace {
std::vector<float> Flatten(const std::vector<Eigen::Vector3f>& pts) {
  std::vector<float> d(pts.size() * 3);
  for (size_t i = 0; i < pts.size(); ++i) {
    for (int k = 0; k < 3; ++k) d[i * 3 + k] = pts[i][k];
  }
  return d;
}
}  // namespace

NearestIndex::NearestIndex(const std::vector<Eigen::Vector3f>& pts) : impl_(std::make_unique<Impl>()), size_(pts.size()) {
  impl_->data = Flatten(pts);
  if (pts.empty()) return;
  impl_->index = std::make_unique<flann::Index<flann::L2_Simple<float>>>(flann::Matrix<float>(impl_->data.data(), pts.size(), 3),
                                                                         flann::KDTreeSingleIndexParams(10));
  impl_->index->buildIndex();
}

NearestIndex::~NearestIndex() = default;

void NearestIndex::Nearest(const std::vector<Eigen::Vector3f>& q, std::vector<int>* idx, std::vector<float>* d2) const {
  idx->assign(q.size(), -1);
  d2->assign(q.size(), std::numeric_limits<float>::infinity());
  if (!impl_->index || q.empty()) return;
  std::vector<float> qd = Flatten(q);
  flann::Matrix<float> qm(qd.data(), q.size(), 3);
  flann::Matrix<int> im(idx->data(), q.size(), 1);
  flann::Matrix<float> dm(d2->data(), q.size(), 1);
  impl_->index->knnSearch(qm, im, dm, 1, flann::SearchParams(flann::FLANN_CHECKS_UNLIMITED));
}

std::vector<std::vector<int>> NearestIndex::Within(const std::vector<Eigen::Vector3f>& q, double radius) const {
  std::vector<std::vector<int>> out(q.size());
  if (!impl_->index || q.empty()) return out;
  std::vector<float> qd = Flatten(q);
  flann::Matrix<float> qm(qd.data(), q.size(), 3);
  std::vector<std::vector<float>> dist;
  flann::SearchParams sp(flann::FLANN_CHECKS_UNLIMITED);
  sp.sorted = false;
  // FLANN's radius is squared for the L2 distances.
  impl_->index->radiusSearch(qm, out, dist, static_cast<float>(radius * radius), sp);
  return out;
}

}  // namespace mmt::align
