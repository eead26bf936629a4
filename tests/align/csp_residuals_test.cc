// The csp strategy's residuals with closed-form derivatives (SilhouetteCost, ColorCost) against
// Ceres' automatic ones (SilhouetteResidual, ColorResidual) on a camera with lens distortion and
// skew, smooth images, both directions of the motion and rotations from none to large. The
// residuals are the align module's private interface (modules/align/src/csp_residuals.h).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "../support/derivative_fixtures.h"
#include "csp_residuals.h"

namespace mmt::align {
namespace {

using mmt::testing::DistortedCamera;
using mmt::testing::ExpectSameDerivatives;
using mmt::testing::SmoothField;

TEST(CspResiduals, ClosedFormMatchesAutomaticDerivatives) {
  const capture::Camera cam = DistortedCamera();
  const std::vector<float> dist = SmoothField<1, float>(cam.width, cam.height);
  const std::vector<uint8_t> colour = SmoothField<3, uint8_t>(cam.width, cam.height);
  const DistanceGrid dgrid(dist.data(), 0, cam.height, 0, cam.width);
  const DistanceInterp dinterp(dgrid);
  const ColorGrid cgrid(colour.data(), 0, cam.height, 0, cam.width);
  const ColorInterp cinterp(cgrid);
  // A CSP in front of the camera (the rig looks at the studio's centre, ~1 m up) and the motion's
  // centre near it, as the strategies place it (the source's centroid).
  const Eigen::Vector3d p(0.25, -0.1, 1.3), centre(0.2, -0.05, 1.1), color(50, 30, 60);
  std::mt19937 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  int compared = 0;
  for (const bool inverse : {false, true}) {
    for (double size : {0.0, 1e-8, 0.05, 0.6, 2.5}) {  // rotation angles from none to large
      for (int trial = 0; trial < 4; ++trial) {
        const Eigen::Vector3d w = size * Eigen::Vector3d(n01(rng), n01(rng), n01(rng)).normalized();
        const Eigen::Vector3d t = 0.03 * Eigen::Vector3d(n01(rng), n01(rng), n01(rng));
        // Only where the moved point lands inside the image (the interpolators clamp at the border).
        Eigen::Vector3d q;
        Transform(w.data(), t.data(), centre, inverse, p.data(), q.data());
        Eigen::Vector2d px;
        if (!cam.Project(q, &px) || px.x() < 5 || px.y() < 5 || px.x() > cam.width - 6 || px.y() > cam.height - 6) continue;
        const std::unique_ptr<ceres::CostFunction> sil_auto(SilhouetteResidual::Create(&cam, &dinterp, p, centre, inverse));
        ExpectSameDerivatives<1>(SilhouetteCost(&cam, &dinterp, p, centre, inverse), *sil_auto, w, t);
        const std::unique_ptr<ceres::CostFunction> col_auto(ColorResidual::Create(&cam, &cinterp, p, color, 12.0, centre, inverse));
        ExpectSameDerivatives<3>(ColorCost(&cam, &cinterp, p, color, 12.0, centre, inverse), *col_auto, w, t);
        ++compared;
      }
    }
  }
  EXPECT_GE(compared, 24) << "too few motions kept the point in the image";
}

}  // namespace
}  // namespace mmt::align
