#pragma once
// No NaN or Inf leaves a stage: each stage checks what it hands on and says which frame (or item)
// and what failed, as mmt::Error.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "mmt/core/error.h"
#include "mmt/core/rigid.h"

namespace mmt {

// Throws mmt::Error "<stage>: <what> <index>: not finite (<first bad coefficient>)" when any
// coefficient of `m` is NaN or infinite.
template <typename Derived>
void CheckFinite(const Eigen::MatrixBase<Derived>& m, const std::string& stage, const std::string& what, long long index = -1) {
  if (m.allFinite()) return;
  for (Eigen::Index i = 0; i < m.size(); ++i) {
    const double v = static_cast<double>(m.derived().data()[i]);
    if (!std::isfinite(v)) {
      throw Error(stage + ": " + what + (index >= 0 ? " " + std::to_string(index) : std::string()) + ": not finite (coefficient " +
                  std::to_string(i) + " is " + std::to_string(v) + ")");
    }
  }
}

// A rigid motion: its rotation, then its translation.
template <typename Scalar>
void CheckFinite(const Rigid3<Scalar>& m, const std::string& stage, const std::string& what, long long index = -1) {
  CheckFinite(m.rotation, stage, what, index);
  CheckFinite(m.translation, stage, what, index);
}

// A number.
inline void CheckFinite(double v, const std::string& stage, const std::string& what, long long index = -1) {
  if (!std::isfinite(v))
    throw Error(stage + ": " + what + (index >= 0 ? " " + std::to_string(index) : std::string()) + ": not finite (" + std::to_string(v) + ")");
}

// Every element of a sequence (poses per frame, vertices per index).
template <typename T>
void CheckAllFinite(const std::vector<T>& items, const std::string& stage, const std::string& what) {
  for (size_t i = 0; i < items.size(); ++i) CheckFinite(items[i], stage, what, static_cast<long long>(i));
}

}  // namespace mmt
