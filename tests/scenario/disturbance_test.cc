#include "scenario/disturbance.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::scenario {
namespace {

using quadtune::testing::kClosedFormTol;
using quadtune::testing::kRoundoffTol;
using quadtune::testing::MatricesNear;
constexpr double pi = std::numbers::pi;

TEST(DisturbanceTest, DefaultIsZero) {
  const Disturbance d;
  EXPECT_TRUE(d.IsZero());
  EXPECT_TRUE(MatricesNear(d.Value(3.0), Eigen::Vector3d::Zero(), 0.0));
  EXPECT_TRUE(MatricesNear(d.DerivativeBoundPerAxis(), Eigen::Vector3d::Zero(), 0.0));
  EXPECT_EQ(d.DerivativeBound(), 0.0);
}

TEST(DisturbanceTest, IsZeroLooksAtEveryPart) {
  Disturbance d;
  d.axes[1].terms.push_back({0.0, 3.0, 0.0});  // a zero-amplitude term is still zero
  d.steps.push_back({.time = 1.0, .rise_time = 0.5, .value = Eigen::Vector3d::Zero()});
  EXPECT_TRUE(d.IsZero());
  Disturbance offset;
  offset.axes[2].offset = 1e-9;
  EXPECT_FALSE(offset.IsZero());
  Disturbance wave;
  wave.axes[0].terms.push_back({0.1, 1.0, 0.0});
  EXPECT_FALSE(wave.IsZero());
  Disturbance step;
  step.steps.push_back({.time = 1.0, .rise_time = 0.0, .value = Eigen::Vector3d(0.0, 0.0, 1.0)});
  EXPECT_FALSE(step.IsZero());
}

TEST(DisturbanceTest, PaperForceDisturbanceIsConstant) {
  const Disturbance d = quadtune::testing::PaperScenario().d;
  for (double t : {0.0, 7.3, 60.0})
    EXPECT_TRUE(MatricesNear(d.Value(t), Eigen::Vector3d(2.5, 1.25, 2.0), 0.0));
  EXPECT_EQ(d.DerivativeBound(), 0.0);
}

TEST(DisturbanceTest, PaperTorqueDisturbanceMatchesSection4) {
  const Disturbance tau_d = quadtune::testing::PaperScenario().tau_d;
  const double s3 = std::sqrt(3.0);
  for (double t = 0.0; t <= 60.0; t += 0.173) {
    const Eigen::Vector3d expected(std::sin(8 * pi * t) / s3 / 0.082,
                                   std::sin(pi * t) / s3 / 0.0845,
                                   std::cos(4 * pi * t) / s3 / 0.1377);
    // |w t| <= 1.6e3 rad: the argument is rounded to ~2e-13, times amplitudes ~7.
    ASSERT_TRUE(MatricesNear(tau_d.Value(t), expected, 1e3 * kRoundoffTol)) << t;
  }
}

TEST(DisturbanceTest, PaperTorqueDerivativeBoundIsAbout186) {
  const Disturbance tau_d = quadtune::testing::PaperScenario().tau_d;
  const double s3 = std::sqrt(3.0);
  const Eigen::Vector3d per_axis(8 * pi / (s3 * 0.082), pi / (s3 * 0.0845), 4 * pi / (s3 * 0.1377));
  EXPECT_TRUE(MatricesNear(tau_d.DerivativeBoundPerAxis(), per_axis, kRoundoffTol * 200));
  EXPECT_NEAR(tau_d.DerivativeBound(), per_axis.norm(), kRoundoffTol * 200);
  EXPECT_NEAR(tau_d.DerivativeBound(), 186.0, 0.5);
}

TEST(DisturbanceTest, DerivativeBoundPerAxisIsAtLeastTheSampledSlope) {
  // Central differences of a sum of sines (step h = 1e-5) are within h^2/6 sup|d'''| ~ 1e-5 of
  // the derivative here; the bound must dominate them (it is exact per axis for single terms).
  const Disturbance tau_d = quadtune::testing::PaperScenario().tau_d;
  const Eigen::Vector3d bound = tau_d.DerivativeBoundPerAxis();
  Eigen::Vector3d sup = Eigen::Vector3d::Zero();
  const double h = 1e-5;
  for (double t = 0.0; t <= 2.0; t += 1e-4) {
    sup = sup.cwiseMax(((tau_d.Value(t + h) - tau_d.Value(t - h)) / (2 * h)).cwiseAbs());
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(sup[i], bound[i] * (1 + 1e-6)) << i;
    EXPECT_GE(sup[i], bound[i] * (1 - 1e-3)) << i;  // dense sampling reaches the single-term peak
  }
}

TEST(DisturbanceTest, RampStepRisesLinearly) {
  Disturbance d;
  d.axes[0].offset = 1.0;
  d.steps.push_back({.time = 2.0, .rise_time = 0.5, .value = Eigen::Vector3d(0.0, -4.0, 2.0)});
  EXPECT_TRUE(MatricesNear(d.Value(1.9), Eigen::Vector3d(1.0, 0.0, 0.0), 0.0));
  EXPECT_TRUE(MatricesNear(d.Value(2.0), Eigen::Vector3d(1.0, 0.0, 0.0), 0.0));
  EXPECT_TRUE(MatricesNear(d.Value(2.25), Eigen::Vector3d(1.0, -2.0, 1.0), kRoundoffTol));
  EXPECT_TRUE(MatricesNear(d.Value(2.5), Eigen::Vector3d(1.0, -4.0, 2.0), kRoundoffTol));
  EXPECT_TRUE(MatricesNear(d.Value(100.0), Eigen::Vector3d(1.0, -4.0, 2.0), 0.0));
  // |value| / rise_time on the axes that move, nothing on the others.
  EXPECT_TRUE(MatricesNear(d.DerivativeBoundPerAxis(), Eigen::Vector3d(0.0, 8.0, 4.0), 0.0));
  EXPECT_DOUBLE_EQ(d.DerivativeBound(), std::sqrt(80.0));
}

TEST(DisturbanceTest, StepBoundsAddToSinusoidBounds) {
  Disturbance d;
  d.axes[1].terms.push_back({0.5, 4.0, 0.0});  // slope bound 2
  d.steps.push_back({.time = 0.0, .rise_time = 2.0, .value = Eigen::Vector3d(0.0, 3.0, 0.0)});
  d.steps.push_back({.time = 5.0, .rise_time = 1.0, .value = Eigen::Vector3d(0.0, -1.0, 0.0)});
  EXPECT_TRUE(MatricesNear(
      d.DerivativeBoundPerAxis(), Eigen::Vector3d(0.0, 2.0 + 1.5 + 1.0, 0.0), kRoundoffTol));
}

TEST(DisturbanceTest, JumpStepIsDiscontinuousAndHasAnInfiniteBound) {
  Disturbance d;
  d.steps.push_back({.time = 1.0, .rise_time = 0.0, .value = Eigen::Vector3d(3.0, 0.0, 0.0)});
  EXPECT_TRUE(MatricesNear(d.Value(std::nextafter(1.0, 0.0)), Eigen::Vector3d::Zero(), 0.0));
  EXPECT_TRUE(MatricesNear(d.Value(1.0), Eigen::Vector3d(3.0, 0.0, 0.0), 0.0));
  const Eigen::Vector3d bound = d.DerivativeBoundPerAxis();
  EXPECT_TRUE(std::isinf(bound[0]) && bound[0] > 0);
  EXPECT_EQ(bound[1], 0.0);
  EXPECT_EQ(bound[2], 0.0);
  EXPECT_TRUE(std::isinf(d.DerivativeBound()));
}

TEST(DisturbanceTest, DerivativeIsTheSlopeOfValue) {
  // Sinusoids on two axes and a ramp: central differences of Value (h = 1e-6) against
  // Derivative away from the ramp's corners. The truncation error is h^2/6 sup|d'''| <= 1e-10
  // here (sup|d'''| = 0.5 * 4^3 = 32) and the rounding error ~ eps |d| / h ~ 1e-9: 1e-7 covers
  // both with room, and a wrong factor (w, the phase, the ramp slope) is O(1).
  Disturbance d;
  d.axes[0].terms.push_back({0.5, 4.0, 0.3});
  d.axes[2].offset = -1.0;
  d.axes[2].terms.push_back({0.2, 1.5, -1.0});
  d.steps.push_back({.time = 1.0, .rise_time = 0.5, .value = Eigen::Vector3d(0.0, 2.0, -1.0)});
  const double h = 1e-6, tol = 1e-7;
  for (const double t : {0.0, 0.37, 1.2, 1.45, 2.0, 7.9}) {
    const Eigen::Vector3d fd = (d.Value(t + h) - d.Value(t - h)) / (2 * h);
    EXPECT_TRUE(MatricesNear(d.Derivative(t), fd, tol)) << "t = " << t;
  }
  EXPECT_NEAR(d.Derivative(1.2)[1], 4.0, kRoundoffTol);  // the ramp's slope 2 / 0.5
  EXPECT_EQ(d.Derivative(2.0)[1], 0.0);                   // after the ramp
  EXPECT_FALSE(d.HasJump());
}

TEST(DisturbanceTest, HasJumpOnlyForANonZeroStepWithoutRise) {
  Disturbance d;
  d.steps.push_back({.time = 1.0, .rise_time = 0.0, .value = Eigen::Vector3d::Zero()});
  EXPECT_FALSE(d.HasJump());  // a zero step changes nothing
  d.steps.push_back({.time = 2.0, .rise_time = 0.1, .value = Eigen::Vector3d(1.0, 0.0, 0.0)});
  EXPECT_FALSE(d.HasJump());
  d.steps.push_back({.time = 3.0, .rise_time = 0.0, .value = Eigen::Vector3d(0.0, 0.0, 1e-9)});
  EXPECT_TRUE(d.HasJump());
}

}  // namespace
}  // namespace quadtune::scenario
