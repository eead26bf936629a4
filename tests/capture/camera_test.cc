#include "mmt/capture/camera.h"

#include <gtest/gtest.h>

#include <opencv2/calib3d.hpp>
#include <random>

#include "mmt/core/error.h"

namespace mmt::capture {
namespace {

Camera TestCamera(bool distorted) {
  Camera c;
  c.name = "cam";
  c.width = 640;
  c.height = 480;
  c.fx = 612.5;
  c.fy = 608.0;
  c.cx = 321.0;
  c.cy = 236.5;
  if (distorted) c.distortion = {-0.21, 0.08, 0.0012, -0.0007, -0.012, 0.0, 0.0, 0.0};
  c.cam_from_world = LookAt({3.0, -2.0, 1.4}, {0.0, 0.0, 0.9});
  return c;
}

std::vector<Eigen::Vector3d> PointsInView(const Camera& c, int n, std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.05, 0.95), z(1.5, 6.0);
  std::vector<Eigen::Vector3d> out;
  while (static_cast<int>(out.size()) < n) {
    // Through the undistorted pinhole: a point whose ideal projection is inside the image.
    const double x = (u(rng) * c.width - c.cx) / c.fx, y = (u(rng) * c.height - c.cy) / c.fy, d = z(rng);
    out.push_back(c.cam_from_world.Inverse() * Eigen::Vector3d(x * d, y * d, d));
  }
  return out;
}

TEST(Camera, ProjectionMatchesOpenCV) {
  std::mt19937 rng(3);
  for (bool distorted : {false, true}) {
    const Camera c = TestCamera(distorted);
    const auto pts = PointsInView(c, 200, rng);
    std::vector<cv::Point3d> obj;
    for (const auto& p : pts) obj.emplace_back(p.x(), p.y(), p.z());
    cv::Mat rvec, r(3, 3, CV_64F), t(3, 1, CV_64F), k(3, 3, CV_64F), d(1, 8, CV_64F);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        r.at<double>(i, j) = c.cam_from_world.rotation(i, j);
        k.at<double>(i, j) = c.K()(i, j);
      }
      t.at<double>(i) = c.cam_from_world.translation[i];
    }
    for (int i = 0; i < 8; ++i) d.at<double>(i) = c.distortion[i];
    cv::Rodrigues(r, rvec);
    std::vector<cv::Point2d> img;
    cv::projectPoints(obj, rvec, t, k, d, img);
    for (size_t i = 0; i < pts.size(); ++i) {
      Eigen::Vector2d px;
      ASSERT_TRUE(c.Project(pts[i], &px));
      EXPECT_NEAR(px.x(), img[i].x, 1e-8);
      EXPECT_NEAR(px.y(), img[i].y, 1e-8);
      const Eigen::Vector2d templ = ProjectToPixel<double>(c, pts[i]);
      EXPECT_LT((templ - px).norm(), 1e-12);
    }
  }
}

TEST(Camera, UndistortMatchesOpenCVAndInvertsDistort) {
  const Camera c = TestCamera(true);
  std::vector<cv::Point2d> in;
  for (int v = 10; v < 480; v += 47) {
    for (int u = 10; u < 640; u += 63) in.emplace_back(u, v);
  }
  cv::Mat k(3, 3, CV_64F), d(1, 5, CV_64F);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) k.at<double>(i, j) = c.K()(i, j);
  }
  for (int i = 0; i < 5; ++i) d.at<double>(i) = c.distortion[i];
  std::vector<cv::Point2d> out;
  cv::undistortPoints(in, out, k, d, cv::noArray(), cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 100, 1e-14));
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d xd((in[i].x - c.cx) / c.fx, (in[i].y - c.cy) / c.fy);
    const Eigen::Vector2d xn = c.Undistort(xd);
    EXPECT_NEAR(xn.x(), out[i].x, 1e-7);
    EXPECT_NEAR(xn.y(), out[i].y, 1e-7);
    EXPECT_LT((c.Distort(xn) - xd).norm(), 1e-12);
  }
}

TEST(Camera, UnprojectAndRaysInvertProjection) {
  std::mt19937 rng(4);
  for (bool distorted : {false, true}) {
    const Camera c = TestCamera(distorted);
    for (const auto& p : PointsInView(c, 100, rng)) {
      Eigen::Vector2d px;
      double depth = 0;
      ASSERT_TRUE(c.Project(p, &px, &depth));
      EXPECT_LT((c.Unproject(px, depth) - p).norm(), 1e-9);
      const Ray ray = c.RayThrough(px);
      EXPECT_NEAR(ray.direction.norm(), 1.0, 1e-12);
      EXPECT_LT((ray.origin - c.CenterInWorld()).norm(), 1e-12);
      // The point lies on the ray.
      const Eigen::Vector3d v = p - ray.origin;
      EXPECT_LT((v - v.dot(ray.direction) * ray.direction).norm(), 1e-9);
      EXPECT_GT(v.dot(ray.direction), 0.0);
    }
  }
}

TEST(Camera, PointsBehindTheCameraDoNotProject) {
  const Camera c = TestCamera(false);
  const Eigen::Vector3d behind = c.cam_from_world.Inverse() * Eigen::Vector3d(0.1, 0.1, -2.0);
  Eigen::Vector2d px;
  double depth = 0;
  EXPECT_FALSE(c.Project(behind, &px, &depth));
  EXPECT_NEAR(depth, -2.0, 1e-12);
}

TEST(Camera, LookAtCentresTheTargetWithUpUp) {
  Camera c = TestCamera(false);
  c.cx = 319.5;
  c.cy = 239.5;
  Eigen::Vector2d px;
  ASSERT_TRUE(c.Project({0.0, 0.0, 0.9}, &px));
  EXPECT_NEAR(px.x(), 319.5, 1e-9);
  EXPECT_NEAR(px.y(), 239.5, 1e-9);
  Eigen::Vector2d above;
  ASSERT_TRUE(c.Project({0.0, 0.0, 1.5}, &above));
  EXPECT_LT(above.y(), px.y()) << "world up must be image up";
  EXPECT_NEAR(c.cam_from_world.rotation.determinant(), 1.0, 1e-12);
  // Looking straight down still gives a valid rotation.
  const Rigid3d down = LookAt({0, 0, 5}, {0, 0, 0});
  EXPECT_NEAR(down.rotation.determinant(), 1.0, 1e-12);
  EXPECT_LT((down * Eigen::Vector3d(0, 0, 0) - Eigen::Vector3d(0, 0, 5)).norm(), 1e-12);
}

TEST(Camera, CheckRejectsBadCameras) {
  Camera c = TestCamera(false);
  EXPECT_NO_THROW(c.Check());
  c.fx = -1;
  EXPECT_THROW(c.Check(), Error);
  c = TestCamera(false);
  c.cam_from_world.rotation(0, 0) = 3;
  EXPECT_THROW(c.Check(), Error);
  c = TestCamera(false);
  c.distortion[0] = std::nan("");
  EXPECT_THROW(c.Check(), Error);
}

// Skew (K(0,1), as real calibrations give it): the pixel is K times the distorted point, exactly,
// in Project, in the Ceres template and back through Unproject and RayThrough.
TEST(Camera, SkewIsKTimesTheDistortedPoint) {
  std::mt19937 rng(11);
  for (bool distorted : {false, true}) {
    Camera c = TestCamera(distorted);
    c.skew = 4.75;
    for (const Eigen::Vector3d& x : PointsInView(c, 100, rng)) {
      const Eigen::Vector3d p = c.cam_from_world * x;
      const Eigen::Vector2d xd = c.Distort(Eigen::Vector2d(p.x() / p.z(), p.y() / p.z()));
      const Eigen::Vector3d k = c.K() * Eigen::Vector3d(xd.x(), xd.y(), 1.0);
      Eigen::Vector2d px;
      ASSERT_TRUE(c.Project(x, &px));
      EXPECT_NEAR(px.x(), k.x(), 1e-9);
      EXPECT_NEAR(px.y(), k.y(), 1e-9);
      EXPECT_NEAR(px.x() - c.skew * xd.y(), c.fx * xd.x() + c.cx, 1e-9) << "the skew term is there";
      const Eigen::Vector2d templ = ProjectToPixel<double>(c, x);
      EXPECT_LT((templ - px).norm(), 1e-9);
      EXPECT_LT((c.Unproject(px, p.z()) - x).norm(), 1e-8);
      const Ray ray = c.RayThrough(px);
      EXPECT_LT((ray.origin + ray.direction * (x - ray.origin).norm() - x).norm(), 1e-8);
    }
  }
}

// The analytic Jacobian of the pixel (through skew and the rational distortion model) against
// central differences of Project, to 1e-6 of its size.
TEST(Camera, ProjectionJacobianMatchesFiniteDifferences) {
  std::mt19937 rng(12);
  for (int model = 0; model < 3; ++model) {
    Camera c = TestCamera(model > 0);
    c.skew = model == 0 ? 0.0 : -2.5;
    if (model == 2) c.distortion = {0.4, -0.3, 0.001, -0.002, 0.05, 0.3, -0.2, 0.04};
    for (const Eigen::Vector3d& x : PointsInView(c, 50, rng)) {
      Eigen::Vector2d px;
      Eigen::Matrix<double, 2, 3> j;
      ASSERT_TRUE(c.ProjectWithJacobian(x, &px, &j));
      Eigen::Vector2d ref;
      ASSERT_TRUE(c.Project(x, &ref));
      EXPECT_LT((px - ref).norm(), 1e-10);
      constexpr double h = 1e-6;
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector2d a, b;
        ASSERT_TRUE(c.Project(x + h * Eigen::Vector3d::Unit(k), &a));
        ASSERT_TRUE(c.Project(x - h * Eigen::Vector3d::Unit(k), &b));
        const Eigen::Vector2d fd = (a - b) / (2 * h);
        EXPECT_LT((j.col(k) - fd).norm(), 1e-6 * std::max(1.0, fd.norm())) << "model " << model << ", column " << k;
      }
    }
  }
}

}  // namespace
}  // namespace mmt::capture
