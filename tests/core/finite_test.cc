#include "mmt/core/finite.h"

#include <gtest/gtest.h>

#include <limits>

namespace mmt {
namespace {

TEST(Finite, NamesTheStageTheItemAndTheCoefficient) {
  std::vector<Eigen::Matrix<double, 4, 1>> poses(5, Eigen::Matrix<double, 4, 1>::Zero());
  EXPECT_NO_THROW(CheckAllFinite(poses, "track", "frame"));
  poses[2][3] = std::numeric_limits<double>::quiet_NaN();
  try {
    CheckAllFinite(poses, "track", "frame");
    FAIL() << "a NaN passed";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("track: frame 2: not finite (coefficient 3", 0), 0u) << e.what();
  }
  poses[2][3] = 0;
  poses[4][0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(CheckAllFinite(poses, "track", "frame"), Error);
  const Eigen::Vector3f v(1, -std::numeric_limits<float>::infinity(), 0);
  EXPECT_THROW(CheckFinite(v, "mesh", "vertex", 7), Error);
}

}  // namespace
}  // namespace mmt
