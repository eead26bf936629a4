#pragma once
// Nearest neighbours among 3D points: FLANN, a single kd-tree (leaf 10; 7-15x faster than
// randomised trees on 3D points here). FLANN's headers stay in nearest.cc.

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace mmt::align {

class NearestIndex {
 public:
  explicit NearestIndex(const std::vector<Eigen::Vector3f>& points);
  ~NearestIndex();
  NearestIndex(const NearestIndex&) = delete;
  NearestIndex& operator=(const NearestIndex&) = delete;

  size_t size() const { return size_; }
  // Index and squared distance of the nearest point to each query (-1 and +inf when empty).
  void Nearest(const std::vector<Eigen::Vector3f>& queries, std::vector<int>* index, std::vector<float>* squared_distance) const;
  // Indices of the points within `radius` of each query (itself included when it is one).
  std::vector<std::vector<int>> Within(const std::vector<Eigen::Vector3f>& queries, double radius) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  size_t size_ = 0;
};

}  // namespace mmt::align
