// Tests of the test helper test_utils/matrices_near.h.
#include "test_utils/matrices_near.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <limits>

namespace quadtune::testing {
namespace {

using ::testing::HasSubstr;

TEST(MatricesNearTest, AcceptsEntriesWithinTheTolerance) {
  EXPECT_TRUE(MatricesNear(Eigen::Vector3d(1, 2, 3), Eigen::Vector3d(1, 2 + 1e-10, 3), 1e-9));
  EXPECT_TRUE(MatricesNear(Eigen::Matrix2d::Identity(), Eigen::Matrix2d::Identity(), 0.0));
}

TEST(MatricesNearTest, NamesTheFirstBadEntry) {
  Eigen::Matrix2d a = Eigen::Matrix2d::Zero(), b = a;
  b(1, 0) = 0.5;
  b(0, 1) = 0.7;
  const ::testing::AssertionResult r = MatricesNear(a, b, 0.1);
  ASSERT_FALSE(r);
  EXPECT_THAT(r.message(), HasSubstr("entry (1, 0)"));  // column-major: (1,0) before (0,1)
}

TEST(MatricesNearTest, NaNIsNeverNearAndEqualInfinitiesAre) {
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(MatricesNear(Eigen::Vector2d(nan, 0), Eigen::Vector2d(nan, 0), 1.0));
  EXPECT_FALSE(MatricesNear(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, nan), 1.0));
  EXPECT_THAT(MatricesNear(Eigen::Vector2d(0, 0), Eigen::Vector2d(0, nan), 1.0).message(),
              HasSubstr("NaN"));
  EXPECT_TRUE(MatricesNear(Eigen::Vector2d(inf, 0), Eigen::Vector2d(inf, 0), 0.0));
  EXPECT_FALSE(MatricesNear(Eigen::Vector2d(inf, 0), Eigen::Vector2d(-inf, 0), 1e300));
  EXPECT_FALSE(MatricesNear(Eigen::Vector2d(inf, 0), Eigen::Vector2d(1e308, 0), 1e300));
}

TEST(MatricesNearTest, RejectsDifferentSizes) {
  EXPECT_FALSE(MatricesNear(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(3), 1.0));
}

}  // namespace
}  // namespace quadtune::testing
