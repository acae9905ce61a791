#include "tune/search_space.h"

#include <gtest/gtest.h>

namespace quadtune::tune {
namespace {

// Round trips through exp/log: a few ulps of relative error on O(1) numbers.
constexpr double kRoundTripTol = 1e-12;

SearchSpace Space() {
  return SearchSpace({{"K1", "K1", {0, 1, 2}, 0.6, 20.0, true},
                      {"L2[0,1]", "L2", {0, 1}, 1.0, 50.0, false},
                      {"L2[2]", "L2", {2}, 1.0, 50.0, true},
                      {"eps2", "eps2", {0}, 0.1, 2.0, false}});
}

TEST(SearchSpaceTest, UnitAndPhysicalRoundTrip) {
  const SearchSpace s = Space();
  for (double v : {0.0, 0.1, 0.5, 0.93, 1.0}) {
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(s.size(), v);
    EXPECT_LT((s.ToUnit(s.ToPhysical(u)) - u).cwiseAbs().maxCoeff(), kRoundTripTol) << v;
  }
  const Eigen::VectorXd x = s.ToPhysical(Eigen::VectorXd::Constant(4, 0.5));
  EXPECT_NEAR(x[0], std::sqrt(0.6 * 20.0), kRoundTripTol * 20);  // log midpoint: geometric mean
  EXPECT_NEAR(x[1], 25.5, kRoundTripTol * 50);                     // linear midpoint
  EXPECT_DOUBLE_EQ(s.ToPhysical(Eigen::VectorXd::Zero(4))[0], 0.6);
  EXPECT_DOUBLE_EQ(s.ToPhysical(Eigen::VectorXd::Ones(4))[0], 20.0);
}

TEST(SearchSpaceTest, ApplySetsTiedEntriesAndExtractReadsThem) {
  const SearchSpace s = Space();
  control::ControllerSpec spec;
  Eigen::VectorXd x(4);
  x << 4.0, 7.0, 9.0, 0.25;
  s.Apply(x, &spec);
  EXPECT_EQ(spec.dob_dsc.K1, Eigen::Vector3d(4, 4, 4));
  EXPECT_EQ(spec.dob_dsc.L2, Eigen::Vector3d(7, 7, 9));
  EXPECT_EQ(spec.dob_dsc.eps2, 0.25);
  EXPECT_EQ(spec.dob_dsc.K2, control::DobDscGains{}.K2);  // untouched
  EXPECT_EQ(s.Extract(spec), x);
}

TEST(SearchSpaceTest, ValidateNamesBadParameters) {
  const SearchSpace s({{"K9", "K9", {0}, 1.0, 2.0, false},
                       {"K1", "K1", {5}, 1.0, 2.0, false},
                       {"L1", "L1", {0}, 0.0, 2.0, true},
                       {"L2", "L2", {0}, 3.0, 2.0, false},
                       {"K3a", "K3", {0}, 1.0, 2.0, false},
                       {"K3b", "K3", {0}, 1.0, 2.0, false}});
  const auto errors = s.Validate(control::ControllerSpec{}, "tuning.gains.");
  ASSERT_EQ(errors.size(), 5u);
  EXPECT_EQ(errors[0].key_path, "tuning.gains.K9");
  EXPECT_NE(errors[1].message.find("out of range"), std::string::npos);
  EXPECT_EQ(errors[2].key_path, "tuning.gains.L1.min");
  EXPECT_NE(errors[3].message.find("min < max"), std::string::npos);
  EXPECT_NE(errors[4].message.find("two parameters"), std::string::npos);
}

}  // namespace
}  // namespace quadtune::tune
