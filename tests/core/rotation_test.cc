#include "mmt/core/rotation.h"

#include <gtest/gtest.h>

#include <random>

namespace mmt {
namespace {

constexpr double kDeg = M_PI / 180.0;

Eigen::Vector3d RandomVector(std::mt19937& rng, double scale) {
  std::uniform_real_distribution<double> u(-scale, scale);
  return {u(rng), u(rng), u(rng)};
}

TEST(Rotation, AngleAxisMatchesEigen) {
  std::mt19937 rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d w = RandomVector(rng, 3.0);
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LT((AngleAxisToRotation<double>(w) - expected).norm(), 1e-13);
  }
}

TEST(Rotation, AngleAxisNearZeroIsExactToMachinePrecision) {
  for (double t : {0.0, 1e-12, 1e-9, 1.4e-8, 2e-8, 1e-6}) {
    const Eigen::Vector3d w = Eigen::Vector3d(1, -2, 0.5).normalized() * t;
    const Eigen::Matrix3d expected = t > 0 ? Eigen::AngleAxisd(t, w.normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    EXPECT_LT((AngleAxisToRotation<double>(w) - expected).norm(), 1e-15) << t;
  }
}

TEST(Rotation, RotationToAngleAxisInvertsIncludingNearPi) {
  std::mt19937 rng(2);
  for (int i = 0; i < 200; ++i) {
    Eigen::Vector3d w = RandomVector(rng, 1.8);
    if (i % 4 == 0) w = w.normalized() * (M_PI - 1e-9);  // just below pi
    const Eigen::Matrix3d r = AngleAxisToRotation<double>(w);
    const Eigen::Vector3d back = RotationToAngleAxis(r);
    EXPECT_LT((AngleAxisToRotation<double>(back) - r).norm(), 1e-12);
    EXPECT_LE(back.norm(), M_PI + 1e-12);
  }
}

TEST(Rotation, EulerRoundTripsInEveryTaitBryanOrder) {
  std::mt19937 rng(3);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (int i = 0; i < 100; ++i) {
      Eigen::Vector3d e = RandomVector(rng, M_PI);
      e[1] *= 0.49;  // middle angle inside (-pi/2, pi/2)
      const Eigen::Matrix3d r = RotationFromEuler(order, e);
      const Eigen::Vector3d back = EulerFromRotation(order, r);
      EXPECT_LT((back - e).norm(), 1e-11) << order;
    }
  }
}

TEST(Rotation, EulerCompositionOrderIsFirstListedOutermost) {
  const Eigen::Vector3d e(0.3, -0.4, 1.1);
  const Eigen::Matrix3d expected = AxisRotation(2, e[0]) * AxisRotation(0, e[1]) * AxisRotation(1, e[2]);
  EXPECT_LT((RotationFromEuler("ZXY", e) - expected).norm(), 1e-15);
  // Elementary rotation about z by +90 degrees takes x to y (right-handed).
  EXPECT_LT((AxisRotation(2, M_PI / 2) * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

// Gimbal lock: the middle angle at +-90 degrees. The decomposition is not unique there, but the
// rotation it returns must be exactly the same rotation.
TEST(Rotation, EulerAtGimbalLockComposesBackExactly) {
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (double pitch : {90.0, -90.0, 90.0 - 1e-7, -90.0 + 1e-10}) {
      for (double a : {0.0, 30.0, -120.0}) {
        for (double c : {0.0, 45.0, 170.0}) {
          const Eigen::Matrix3d r = RotationFromEuler(order, Eigen::Vector3d(a, pitch, c) * kDeg);
          const Eigen::Vector3d e = EulerFromRotation(order, r);
          EXPECT_LT((RotationFromEuler(order, e) - r).norm(), 1e-9) << order << " pitch " << pitch;
          EXPECT_NEAR(std::abs(e[1]), std::abs(pitch) * kDeg, 1e-6);
        }
      }
    }
  }
}

TEST(Rotation, TwistAboutAnAxis) {
  const Eigen::Vector3d h = Eigen::Vector3d(1, 2, -1).normalized();
  // A pure rotation about h is all twist.
  double swing = -1;
  EXPECT_NEAR(TwistAngleAbout(AxisAngleToRotation<double>(h, 1.2), h, &swing), 1.2, 1e-12);
  EXPECT_NEAR(swing, 0.0, 1e-7);
  EXPECT_NEAR(TwistAngleAbout(AxisAngleToRotation<double>(h, -2.5), h, &swing), -2.5, 1e-12);
  // A rotation about an axis perpendicular to h has no twist; its whole angle is swing.
  const Eigen::Vector3d p = h.unitOrthogonal();
  EXPECT_NEAR(TwistAngleAbout(AxisAngleToRotation<double>(p, 0.7), h, &swing), 0.0, 1e-12);
  EXPECT_NEAR(swing, 0.7, 1e-12);
  // swing * twist: both recovered.
  const Eigen::Matrix3d r = AxisAngleToRotation<double>(p, 0.3) * AxisAngleToRotation<double>(h, 0.9);
  EXPECT_NEAR(TwistAngleAbout(r, h, &swing), 0.9, 1e-12);
  EXPECT_NEAR(swing, 0.3, 1e-12);
}

TEST(Rotation, ProjectToRotationGivesTheNearestRotation) {
  const Eigen::Matrix3d r = AngleAxisToRotation<double>(Eigen::Vector3d(0.2, -0.5, 0.9));
  Eigen::Matrix3d noisy = r;
  noisy(0, 1) += 1e-4;
  const Eigen::Matrix3d p = ProjectToRotation(noisy);
  EXPECT_LT((p.transpose() * p - Eigen::Matrix3d::Identity()).norm(), 1e-14);
  EXPECT_NEAR(p.determinant(), 1.0, 1e-14);
  EXPECT_LT(RotationAngleBetween(p, r), 1e-4);
}

TEST(Rotation, InvalidEulerOrdersAreRejected) {
  EXPECT_FALSE(IsTaitBryanOrder("XXY"));
  EXPECT_FALSE(IsTaitBryanOrder("XY"));
  EXPECT_FALSE(IsTaitBryanOrder("XYW"));
  EXPECT_TRUE(IsTaitBryanOrder("zxy"));
  EXPECT_THROW(EulerFromRotation("ZXZ", Eigen::Matrix3d::Identity()), std::invalid_argument);
  EXPECT_THROW(RotationFromEuler("ZQ", Eigen::Vector3d::Zero()), std::invalid_argument);
  // Proper Euler sequences still compose (BVH allows any channel order).
  EXPECT_LT((RotationFromEuler("ZXZ", Eigen::Vector3d(0.1, 0.2, 0.3)) - AxisRotation(2, 0.1) * AxisRotation(0, 0.2) * AxisRotation(2, 0.3)).norm(),
            1e-15);
}

}  // namespace
}  // namespace mmt
