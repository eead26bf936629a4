#pragma once
// What the closed-form derivative tests (tests/align/csp_residuals_test.cc,
// tests/model/exercise_residuals_test.cc) share: a camera with every part of the lens model and
// skew, smooth images over it whose gradients the bicubic interpolators carry, and the comparison
// of a cost function of a motion (w, t) with closed-form derivatives against automatic ones.

#include <ceres/cost_function.h>
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "mmt/capture/camera.h"
#include "mmt/capture/rig.h"

namespace mmt::testing {

// The generated rig's first camera with radial and tangential distortion and skew.
inline capture::Camera DistortedCamera() {
  capture::Camera cam = capture::GenerateRig().cameras[0];
  cam.distortion = {-0.12, 0.02, 0.001, -0.0005, 0, 0, 0, 0};
  cam.skew = 0.4;
  return cam;
}

// A smooth width x height field of C channels (values of a few tens, like distances in pixels or
// 8-bit levels).
template <int C, typename T>
std::vector<T> SmoothField(int width, int height) {
  std::vector<T> v(static_cast<size_t>(width) * height * C);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < C; ++c)
        v[(static_cast<size_t>(y) * width + x) * C + c] = static_cast<T>(40 + 30 * std::sin(0.021 * x + 0.7 * c) * std::cos(0.017 * y - 0.3 * c));
  return v;
}

// Both cost functions of (w, t) at one point: residuals within 1e-9 (relative), Jacobians within
// 1e-7 of their largest entry, which must exceed 1 (a residual that does not move with the motion
// compares nothing); then the analytic one again with only d/dt asked for, and with none.
template <int n>
void ExpectSameDerivatives(const ceres::CostFunction& analytic, const ceres::CostFunction& automatic, const Eigen::Vector3d& w,
                           const Eigen::Vector3d& t) {
  const double* params[2] = {w.data(), t.data()};
  double ra[n], rb[n], ja0[n * 3], ja1[n * 3], jb0[n * 3], jb1[n * 3];
  double* ja[2] = {ja0, ja1};
  double* jb[2] = {jb0, jb1};
  ASSERT_TRUE(analytic.Evaluate(params, ra, ja));
  ASSERT_TRUE(automatic.Evaluate(params, rb, jb));
  double scale = 0;
  for (int k = 0; k < n * 3; ++k) scale = std::max({scale, std::abs(jb0[k]), std::abs(jb1[k])});
  ASSERT_GT(scale, 1.0) << "the residual does not move with the motion: nothing compared";
  for (int k = 0; k < n; ++k) EXPECT_NEAR(ra[k], rb[k], 1e-9 * (1 + std::abs(rb[k]))) << "residual " << k;
  for (int k = 0; k < n * 3; ++k) {
    EXPECT_NEAR(ja0[k], jb0[k], 1e-7 * scale) << "d r / d w, entry " << k;
    EXPECT_NEAR(ja1[k], jb1[k], 1e-7 * scale) << "d r / d t, entry " << k;
  }
  double rc[n], jc1[n * 3];
  double* jc[2] = {nullptr, jc1};
  ASSERT_TRUE(analytic.Evaluate(params, rc, jc));
  for (int k = 0; k < n * 3; ++k) EXPECT_NEAR(jc1[k], ja1[k], 1e-12 * scale) << "d r / d t alone, entry " << k;
  ASSERT_TRUE(analytic.Evaluate(params, rc, nullptr));
  for (int k = 0; k < n; ++k) EXPECT_NEAR(rc[k], ra[k], 1e-12 * (1 + std::abs(ra[k]))) << "residual without Jacobians " << k;
}

}  // namespace mmt::testing
