#include "model/mixer.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::model {
namespace {

using quadtune::testing::kMixerRelTol;
using quadtune::testing::MatricesNear;

TEST(MixerTest, MatrixHasThePlusLayoutOfEquation3) {
  Airframe a;
  a.b = 2.0;
  a.l = 3.0;
  a.c = 5.0;
  Eigen::Matrix4d expected;
  expected << 2, 2, 2, 2,  //
      0, -6, 0, 6,         //
      -6, 0, 6, 0,         //
      -5, 5, -5, 5;
  EXPECT_TRUE(MatricesNear(MixerMatrix(a), expected, 0.0));
}

TEST(MixerTest, InverseUndoesForwardAtRandomSquaredSpeeds) {
  const Airframe a = quadtune::testing::PaperAirframe();
  const double w2_max = a.w_max * a.w_max;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> w2(0.0, w2_max);
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector4d w_squared(w2(rng), w2(rng), w2(rng), w2(rng));
    const Eigen::Vector4d u = MixForward(a, w_squared);
    const RotorCommand back = MixInverse(a, u[0], u.tail<3>());
    ASSERT_TRUE(MatricesNear(back.w_squared, w_squared, kMixerRelTol * w2_max))
        << "w^2 = " << w_squared.transpose();
    EXPECT_FALSE(back.negative);
  }
}

TEST(MixerTest, ForwardUndoesInverseAtRandomCommands) {
  const Airframe a = quadtune::testing::PaperAirframe();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> force(-50.0, 200.0), torque(-5.0, 5.0);
  for (int trial = 0; trial < 500; ++trial) {
    const double F = force(rng);
    const Eigen::Vector3d tau(torque(rng), torque(rng), torque(rng));
    const RotorCommand rc = MixInverse(a, F, tau);
    Eigen::Vector4d expected;
    expected << F, tau;
    ASSERT_TRUE(MatricesNear(MixForward(a, rc.w_squared), expected, kMixerRelTol * 200.0))
        << "F = " << F << ", tau = " << tau.transpose();
  }
}

TEST(MixerTest, ClosedFormInverseAgreesWithLuInverseOfTheMatrix) {
  const Airframe a = quadtune::testing::PaperAirframe();
  const Eigen::Matrix4d Minv = MixerMatrix(a).fullPivLu().inverse();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> force(0.0, 150.0), torque(-3.0, 3.0);
  for (int trial = 0; trial < 100; ++trial) {
    Eigen::Vector4d u(force(rng), torque(rng), torque(rng), torque(rng));
    const RotorCommand rc = MixInverse(a, u[0], u.tail<3>());
    const Eigen::Vector4d w2 = Minv * u;
    ASSERT_TRUE(MatricesNear(rc.w_squared, w2, kMixerRelTol * w2.cwiseAbs().maxCoeff()));
  }
}

TEST(MixerTest, HoverCommandGivesFourEqualSquares) {
  const Airframe a = quadtune::testing::PaperAirframe();
  const RotorCommand rc = MixInverse(a, a.HoverThrust(), Eigen::Vector3d::Zero());
  const double expected = a.m * a.g / (4.0 * a.b);
  EXPECT_TRUE(
      MatricesNear(rc.w_squared, Eigen::Vector4d::Constant(expected), kMixerRelTol * expected));
  EXPECT_FALSE(rc.negative);
  EXPECT_FALSE(rc.above_limit);
  EXPECT_FALSE(rc.saturated());
}

TEST(MixerTest, FlagsAreSetExactlyWhenASquareIsOutOfRange) {
  const Airframe a = quadtune::testing::PaperAirframe();
  const double w2_max = a.w_max * a.w_max;
  const Eigen::Matrix4d Minv = MixerMatrix(a).fullPivLu().inverse();
  std::mt19937_64 rng(6);
  std::uniform_real_distribution<double> force(-20.0, 200.0), torque(-8.0, 8.0);
  int n_negative = 0, n_above = 0, n_both = 0, n_none = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector4d u(force(rng), torque(rng), torque(rng), torque(rng));
    const Eigen::Vector4d w2 = Minv * u;
    // Stay clear of the boundaries, where rounding could decide either way.
    const double margin = 1e-6 * w2_max;
    if ((w2.array().abs() < margin).any() || ((w2.array() - w2_max).abs() < margin).any()) continue;
    const bool negative = (w2.array() < 0.0).any();
    const bool above = (w2.array() > w2_max).any();
    const RotorCommand rc = MixInverse(a, u[0], u.tail<3>());
    ASSERT_EQ(rc.negative, negative) << "u = " << u.transpose() << ", w^2 = " << w2.transpose();
    ASSERT_EQ(rc.above_limit, above) << "u = " << u.transpose() << ", w^2 = " << w2.transpose();
    ASSERT_EQ(rc.saturated(), negative || above);
    n_negative += negative && !above;
    n_above += above && !negative;
    n_both += negative && above;
    n_none += !negative && !above;
  }
  // The draws cover every combination of flags.
  EXPECT_GT(n_negative, 0);
  EXPECT_GT(n_above, 0);
  EXPECT_GT(n_both, 0);
  EXPECT_GT(n_none, 0);
}

TEST(MixerTest, HandPickedSaturatedCommands) {
  const Airframe a = quadtune::testing::PaperAirframe();
  // Thrust just above 4 b w_max^2 with no torque: all four above the limit, none negative.
  RotorCommand rc = MixInverse(a, 1.001 * a.MaxThrust(), Eigen::Vector3d::Zero());
  EXPECT_TRUE(rc.above_limit);
  EXPECT_FALSE(rc.negative);
  // Zero thrust with a small yaw torque: rotors 1 and 3 would have to spin backwards.
  rc = MixInverse(a, 0.0, Eigen::Vector3d(0.0, 0.0, 1e-3));
  EXPECT_TRUE(rc.negative);
  EXPECT_FALSE(rc.above_limit);
  EXPECT_LT(rc.w_squared[0], 0.0);
  EXPECT_LT(rc.w_squared[2], 0.0);
  EXPECT_GT(rc.w_squared[1], 0.0);
  EXPECT_GT(rc.w_squared[3], 0.0);
  // Negative thrust: every square negative.
  rc = MixInverse(a, -1.0, Eigen::Vector3d::Zero());
  EXPECT_TRUE(rc.negative);
  EXPECT_TRUE((rc.w_squared.array() < 0.0).all());
  // Just below the limit (by more than the rounding of F / 4b) is flyable.
  rc = MixInverse(a, (1.0 - 1e-9) * a.MaxThrust(), Eigen::Vector3d::Zero());
  EXPECT_FALSE(rc.above_limit) << rc.w_squared.transpose() << " vs " << a.w_max * a.w_max;
}

}  // namespace
}  // namespace quadtune::model
