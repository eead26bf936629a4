// The exercise residuals' closed-form derivatives (FreeImageCost) against Ceres' automatic ones
// (FreeMotion under AutoDiffCostFunction) on a camera with lens distortion and skew, smooth images
// and motions from small to large. The residuals are the model module's private interface
// (modules/model/src/exercise_residuals.h).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "exercise_residuals.h"
#include "mmt/capture/rig.h"

namespace mmt::model {
namespace {

capture::Camera DistortedCamera() {
  capture::Camera cam = capture::GenerateRig().cameras[0];
  cam.distortion = {-0.12, 0.02, 0.001, -0.0005, 0, 0, 0, 0};
  cam.skew = 0.4;
  return cam;
}

// A smooth 640x480 field (values of a few tens, like distances in pixels or 8-bit levels).
template <int C, typename T>
std::vector<T> SmoothField(int width, int height) {
  std::vector<T> v(static_cast<size_t>(width) * height * C);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < C; ++c)
        v[(static_cast<size_t>(y) * width + x) * C + c] = static_cast<T>(40 + 30 * std::sin(0.021 * x + 0.7 * c) * std::cos(0.017 * y - 0.3 * c));
  return v;
}

// Evaluates both cost functions at (w, t) and compares residuals and Jacobians.
template <class Residual>
void ExpectSameDerivatives(const Residual& r, const Eigen::Vector3d& c0, const Eigen::Vector3d& w, const Eigen::Vector3d& t) {
  constexpr int n = Residual::kResiduals;
  const FreeImageCost<Residual> analytic(r, c0);
  const ceres::AutoDiffCostFunction<FreeMotion<Residual>, n, 3, 3> automatic(new FreeMotion<Residual>{r, c0});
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
  // Without Jacobians: the same residual.
  double rc[n];
  ASSERT_TRUE(analytic.Evaluate(params, rc, nullptr));
  for (int k = 0; k < n; ++k) EXPECT_NEAR(rc[k], rb[k], 1e-9 * (1 + std::abs(rb[k])));
}

TEST(ExerciseResiduals, AnalyticFreeMotionMatchesAutomaticDerivatives) {
  const capture::Camera cam = DistortedCamera();
  const std::vector<float> dist = SmoothField<1, float>(cam.width, cam.height);
  const std::vector<uint8_t> colour = SmoothField<3, uint8_t>(cam.width, cam.height);
  const DistanceGrid dgrid(dist.data(), 0, cam.height, 0, cam.width);
  const DistanceInterpolator dinterp(dgrid);
  const ColorGrid cgrid(colour.data(), 0, cam.height, 0, cam.width);
  const ColorInterpolator cinterp(cgrid);
  // A point in front of the camera (the rig looks at the studio's centre, ~1 m up).
  const Eigen::Vector3d y(0.25, -0.1, 1.3), c0(0.2, -0.05, 1.45);
  const Rigid3d post(AngleAxisToRotation<double>(Eigen::Vector3d(0.02, -0.05, 0.1)), Eigen::Vector3d(0.01, 0.02, -0.03));
  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  int compared = 0;
  for (double size : {0.0, 1e-8, 0.05, 0.6, 2.5}) {  // rotation angles from none to large
    for (int trial = 0; trial < 4; ++trial) {
      const Eigen::Vector3d w = size * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
      const Eigen::Vector3d t = 0.03 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
      // Only where the moved point lands inside the image (the interpolators clamp at the border).
      Eigen::Vector2d px;
      Eigen::Vector3d q;
      ceres::AngleAxisRotatePoint(w.data(), Eigen::Vector3d(y - c0).data(), q.data());
      if (!cam.Project(post * (q + c0 + t), &px) || px.x() < 5 || px.y() < 5 || px.x() > cam.width - 6 || px.y() > cam.height - 6) continue;
      SilhouetteResidual s;
      s.cam = &cam;
      s.dt = &dinterp;
      s.post = post;
      s.y = y;
      s.weight = 0.7;
      ExpectSameDerivatives(s, c0, w, t);
      PixelResidual p;
      p.cam = &cam;
      p.post = post;
      p.y = y;
      p.u = px + Eigen::Vector2d(3, -2);
      p.weight = 1.3;
      ExpectSameDerivatives(p, c0, w, t);
      ColorResidual c;
      c.cam = &cam;
      c.image = &cinterp;
      c.post = post;
      c.y = y;
      c.color = Eigen::Vector3d(50, 30, 60);
      c.weight = 0.05;
      ExpectSameDerivatives(c, c0, w, t);
      ++compared;
    }
  }
  EXPECT_GE(compared, 12) << "too few motions kept the point in the image";
}

}  // namespace
}  // namespace mmt::model
