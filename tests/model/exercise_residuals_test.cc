// The exercise residuals' closed-form derivatives (FreeImageCost) against Ceres' automatic ones
// (FreeMotion under AutoDiffCostFunction) on a camera with lens distortion and skew, smooth images
// and motions from small to large. The residuals are the model module's private interface
// (modules/model/src/exercise_residuals.h).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../support/derivative_fixtures.h"
#include "exercise_residuals.h"

namespace mmt::model {
namespace {

using mmt::testing::DistortedCamera;
using mmt::testing::SmoothField;

// The residual under FreeImageCost against the same under Ceres' automatic derivatives, at (w, t).
template <class Residual>
void ExpectSameDerivatives(const Residual& r, const Eigen::Vector3d& c0, const Eigen::Vector3d& w, const Eigen::Vector3d& t) {
  constexpr int n = Residual::kResiduals;
  const FreeImageCost<Residual> analytic(r, c0);
  const ceres::AutoDiffCostFunction<FreeMotion<Residual>, n, 3, 3> automatic(new FreeMotion<Residual>{r, c0});
  mmt::testing::ExpectSameDerivatives<n>(analytic, automatic, w, t);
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
