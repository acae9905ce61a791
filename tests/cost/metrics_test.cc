// MetricsAccumulator on hand-built samples: every metric against its definition in
// cost/metrics.h, with numbers small enough to check by hand.
#include "cost/metrics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "cost/objective.h"
#include "model/mixer.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::cost {
namespace {

using quadtune::testing::kClosedFormTol;
using quadtune::testing::kRoundoffTol;
using quadtune::testing::MatricesNear;
using V3 = Eigen::Vector3d;
constexpr double pi = std::numbers::pi;

/// A flyable hover sample at time t with position error e (p_r = 0).
sim::Sample Hover(const model::Airframe& a, double t, const V3& e = V3::Zero()) {
  sim::Sample s;
  s.t = t;
  // Sample::r is not zero-initialised by default (ReferenceSampleT has plain Eigen members).
  s.r = scenario::Reference::Setpoint(V3::Zero(), 0.0).Sample(t);
  s.x.p = e;
  s.u.F = a.m * a.g;
  return s;
}

sim::SimulationResult Completed(double t_end) {
  sim::SimulationResult r;
  r.status = sim::SimulationStatus::kCompleted;
  r.message = "completed";
  r.t_end = t_end;
  return r;
}

class MetricsTest : public ::testing::Test {
 protected:
  model::Airframe a_ = quadtune::testing::PaperAirframe();
};

TEST_F(MetricsTest, NoSamplesGiveNaNsAndTheStatus) {
  const MetricsAccumulator acc(a_, MetricsOptions{});
  sim::SimulationResult r;
  r.status = sim::SimulationStatus::kNonFinite;
  r.message = "non-finite state at t = 0 s";
  const Metrics m = acc.Finish(r);
  EXPECT_EQ(m.status, "non_finite");
  EXPECT_EQ(m.message, r.message);
  EXPECT_EQ(m.samples, 0);
  EXPECT_TRUE(std::isnan(m.rmse_steady));
  EXPECT_TRUE(std::isnan(m.thrust_min));
  EXPECT_TRUE(std::isnan(m.saturation_fraction));
  EXPECT_TRUE(std::isnan(m.settling_time_attitude));
  EXPECT_FALSE(m.attitude_settled);
}

TEST_F(MetricsTest, SteadyStateErrorsUseOnlyTheWindow) {
  MetricsAccumulator acc(a_, MetricsOptions{.t_ss = 2.0, .keep_steady_errors = true});
  // Before the window: large errors that must not count.
  acc.OnSample(0, Hover(a_, 0.0, V3(10, 10, 10)));
  acc.OnSample(1, Hover(a_, 1.0, V3(-7, 0, 0)));
  // The window [2, 4]: |e| = 5, 1, 3. The sample at 2 - 1e-12 (rounding of k * period) is in it.
  acc.OnSample(2, Hover(a_, 2.0 - 1e-12, V3(3, 4, 0)));
  acc.OnSample(3, Hover(a_, 3.0, V3(0, 0, -1)));
  acc.OnSample(4, Hover(a_, 4.0, V3(1, 2, 2)));
  const Metrics m = acc.Finish(Completed(4.0));
  EXPECT_EQ(m.status, "ok");
  EXPECT_EQ(m.sim_seconds, 4.0);
  EXPECT_EQ(m.samples, 5);
  EXPECT_EQ(m.steady_samples, 3);
  EXPECT_NEAR(m.rmse_steady, std::sqrt((25.0 + 1.0 + 9.0) / 3.0), kRoundoffTol);
  EXPECT_TRUE(MatricesNear(
      m.rmse_steady_axis,
      V3(std::sqrt((9.0 + 0 + 1) / 3), std::sqrt((16.0 + 0 + 4) / 3), std::sqrt((0.0 + 1 + 4) / 3)),
      kRoundoffTol));
  EXPECT_NEAR(m.err_max_steady, 5.0, kRoundoffTol);
  ASSERT_EQ(m.steady_errors.size(), 3u);
  EXPECT_TRUE(MatricesNear(m.steady_errors[0], V3(3, 4, 0), 0.0));
  EXPECT_TRUE(MatricesNear(m.steady_errors[2], V3(1, 2, 2), 0.0));
}

TEST_F(MetricsTest, PositionErrorIsRelativeToTheReference) {
  MetricsAccumulator acc(a_, MetricsOptions{});
  sim::Sample s = Hover(a_, 0.0);
  s.x.p = V3(5, 6, 7);
  s.r.p = V3(5, 2, 4);  // e = (0, 4, 3)
  acc.OnSample(0, s);
  const Metrics m = acc.Finish(Completed(0.0));
  EXPECT_NEAR(m.rmse_steady, 5.0, kRoundoffTol);
  EXPECT_TRUE(m.steady_errors.empty());  // not kept unless asked
}

TEST_F(MetricsTest, EstimationErrorMaximaUseTheWindow) {
  MetricsAccumulator acc(a_, MetricsOptions{.t_ss = 1.0});
  sim::Sample s = Hover(a_, 0.0);
  s.d = V3(2.5, 1.25, 2.0);  // dhat = 0 before the window: dtilde = d, ignored
  s.tau_d = V3(9, 9, 9);
  acc.OnSample(0, s);
  s.t = 1.0;
  s.s.d_hat = V3(2.4, 1.5, 2.0);  // dtilde = (0.1, -0.25, 0)
  s.s.tau_hat = V3(8, 9.5, 9);    // tautilde = (1, -0.5, 0)
  acc.OnSample(1, s);
  s.t = 2.0;
  s.s.d_hat = V3(2.5, 1.3, 2.2);  // dtilde = (0, -0.05, -0.2)
  s.s.tau_hat = V3(9, 9, 9.25);   // tautilde = (0, 0, -0.25)
  acc.OnSample(2, s);
  const Metrics m = acc.Finish(Completed(2.0));
  EXPECT_TRUE(MatricesNear(m.dtilde_max_steady, V3(0.1, 0.25, 0.2), kRoundoffTol));
  EXPECT_TRUE(MatricesNear(m.tautilde_max_steady, V3(1.0, 0.5, 0.25), kRoundoffTol));
}

TEST_F(MetricsTest, ThrustAndTorqueStatisticsCoverTheWholeRun) {
  MetricsAccumulator acc(a_, MetricsOptions{.t_ss = 10.0});
  const double F[] = {30.0, 60.0, 40.0, 50.0};
  const V3 tau[] = {V3(0.1, -0.2, 0.0), V3(-0.4, 0.1, 0.05), V3(0.2, 0.0, -0.1), V3(0.0, 0.3, 0.0)};
  for (int i = 0; i < 4; ++i) {
    sim::Sample s = Hover(a_, i);
    s.u.F = F[i];
    s.u.tau = tau[i];
    acc.OnSample(i, s);
  }
  const Metrics m = acc.Finish(Completed(3.0));
  EXPECT_EQ(m.thrust_min, 30.0);
  EXPECT_EQ(m.thrust_max, 60.0);
  EXPECT_NEAR(m.thrust_rms, std::sqrt((900.0 + 3600 + 1600 + 2500) / 4), kRoundoffTol);
  EXPECT_TRUE(MatricesNear(m.torque_abs_max, V3(0.4, 0.3, 0.1), 0.0));
  EXPECT_TRUE(MatricesNear(m.torque_rms,
                           V3(std::sqrt((0.01 + 0.16 + 0.04) / 4),
                              std::sqrt((0.04 + 0.01 + 0.09) / 4),
                              std::sqrt((0.0025 + 0.01) / 4)),
                           kRoundoffTol));
  // No sample reached t_ss: the steady metrics are undefined.
  EXPECT_EQ(m.steady_samples, 0);
  EXPECT_TRUE(std::isnan(m.rmse_steady));
  EXPECT_TRUE(std::isnan(m.input_overshoot_thrust));
}

TEST_F(MetricsTest, ThrustMinimumCanBeNegative) {
  MetricsAccumulator acc(a_, MetricsOptions{});
  for (const double F : {5.0, -3.0, 2.0}) {
    sim::Sample s = Hover(a_, 0.0);
    s.u.F = F;
    acc.OnSample(0, s);
  }
  const Metrics m = acc.Finish(Completed(0.0));
  EXPECT_EQ(m.thrust_min, -3.0);
  EXPECT_EQ(m.thrust_max, 5.0);
}

TEST_F(MetricsTest, InputOvershootComparesTheRunPeakWithTheSteadyPeak) {
  // (max F - max_ss F) / max_ss F, and the same for each |tau_i|.
  MetricsAccumulator acc(a_, MetricsOptions{.t_ss = 2.0});
  const double F[] = {100.0, 70.0, 50.0, 40.0};
  const V3 tau[] = {V3(-3.0, 0.5, 0.0), V3(1.0, 0.2, 0.1), V3(-1.5, 0.5, 0.0), V3(0.5, -0.25, 0.0)};
  for (int i = 0; i < 4; ++i) {
    sim::Sample s = Hover(a_, i);
    s.u.F = F[i];
    s.u.tau = tau[i];
    acc.OnSample(i, s);
  }
  const Metrics m = acc.Finish(Completed(3.0));
  EXPECT_NEAR(m.input_overshoot_thrust, (100.0 - 50.0) / 50.0, kRoundoffTol);
  EXPECT_NEAR(m.input_overshoot_torque[0], (3.0 - 1.5) / 1.5, kRoundoffTol);
  EXPECT_NEAR(m.input_overshoot_torque[1], 0.0, kRoundoffTol);  // the peak is in the window
  EXPECT_TRUE(std::isnan(m.input_overshoot_torque[2]));         // zero in the window: undefined
}

TEST_F(MetricsTest, TiltAndAttitudeErrorWithYawWrapped) {
  MetricsAccumulator acc(a_, MetricsOptions{});
  sim::Sample s = Hover(a_, 0.0);
  s.x.q = V3(0.3, -0.4, pi - 0.001);
  s.s.q_d = V3(0.3, -0.4, -pi + 0.001);  // yaw error 0.002 across the +-pi cut, not 2 pi - 0.002
  acc.OnSample(0, s);
  s.t = 1.0;
  s.x.q = V3(0.1, 0.0, 0.0);
  s.s.q_d = V3(0.0, 0.0, 0.0);
  acc.OnSample(1, s);
  const Metrics m = acc.Finish(Completed(1.0));
  EXPECT_NEAR(m.tilt_max_deg, std::acos(std::cos(0.3) * std::cos(0.4)) * 180 / pi, kClosedFormTol);
  EXPECT_NEAR(m.attitude_error_max, 0.1, kRoundoffTol);
}

TEST_F(MetricsTest, SettlingTimeIsTheFirstTimeAfterWhichTheErrorStaysInTheBand) {
  // Attitude errors (band 0.01): 0.5, 0.2, 0.005, 0.02, 0.008, 0.001, 0: it leaves the band
  // for the last time at t = 3, so it has settled from t = 4 on.
  MetricsAccumulator acc(a_, MetricsOptions{.settling_band = 0.01});
  const double err[] = {0.5, 0.2, 0.005, 0.02, 0.008, 0.001, 0.0};
  for (int i = 0; i < 7; ++i) {
    sim::Sample s = Hover(a_, i);
    s.x.q = V3(err[i], 0.0, 0.0);
    acc.OnSample(i, s);
  }
  const Metrics m = acc.Finish(Completed(6.0));
  EXPECT_EQ(m.settling_time_attitude, 4.0);
  EXPECT_TRUE(m.attitude_settled);
  EXPECT_NEAR(m.attitude_error_max, 0.5, kRoundoffTol);
}

TEST_F(MetricsTest, SettlingTimeEdgeCases) {
  // Always inside the band: settled from the first sample.
  {
    MetricsAccumulator acc(a_, MetricsOptions{.settling_band = 0.01});
    for (int i = 0; i < 3; ++i) {
      sim::Sample s = Hover(a_, 1.0 + i);
      s.x.q = V3(0.0, 0.005, 0.0);
      acc.OnSample(i, s);
    }
    const Metrics m = acc.Finish(Completed(3.0));
    EXPECT_EQ(m.settling_time_attitude, 1.0);
    EXPECT_TRUE(m.attitude_settled);
  }
  // Outside the band at the end: not settled.
  {
    MetricsAccumulator acc(a_, MetricsOptions{.settling_band = 0.01});
    const double err[] = {0.0, 0.0, 0.05};
    for (int i = 0; i < 3; ++i) {
      sim::Sample s = Hover(a_, i);
      s.x.q = V3(0.0, err[i], 0.0);
      acc.OnSample(i, s);
    }
    const Metrics m = acc.Finish(Completed(2.0));
    EXPECT_FALSE(m.attitude_settled);
  }
  // Exactly on the band counts as inside ("<= band").
  {
    MetricsAccumulator acc(a_, MetricsOptions{.settling_band = 0.25});
    const double err[] = {0.5, 0.25, 0.25};
    for (int i = 0; i < 3; ++i) {
      sim::Sample s = Hover(a_, i);
      s.x.q = V3(err[i], 0.0, 0.0);
      acc.OnSample(i, s);
    }
    EXPECT_EQ(acc.Finish(Completed(2.0)).settling_time_attitude, 1.0);
  }
}

TEST_F(MetricsTest, SaturationCountsNonPositiveThrustAndUnflyableRotorCommands) {
  MetricsAccumulator acc(a_, MetricsOptions{});
  std::vector<sim::Sample> samples;
  auto add = [&](double F, const V3& tau) {
    sim::Sample s = Hover(a_, static_cast<double>(samples.size()));
    s.u.F = F;
    s.u.tau = tau;
    samples.push_back(s);
  };
  add(a_.m * a_.g, V3::Zero());            // hover: flyable
  add(0.0, V3::Zero());                    // F = 0 counts (and all squares are 0, flyable)
  add(-5.0, V3::Zero());                   // F < 0 counts
  add(1.01 * a_.MaxThrust(), V3::Zero());  // above the rotor limit
  add(a_.m * a_.g, V3(0.0, 0.0, 50.0));    // huge yaw torque: a rotor would run backwards
  add(a_.m * a_.g, V3(0.1, -0.1, 0.0));    // flyable
  // The mixer agrees on which commands are saturated (the two counted for rotor reasons).
  EXPECT_FALSE(model::MixInverse(a_, 0.0, V3::Zero()).saturated());
  EXPECT_TRUE(model::MixInverse(a_, 1.01 * a_.MaxThrust(), V3::Zero()).above_limit);
  EXPECT_TRUE(model::MixInverse(a_, a_.m * a_.g, V3(0.0, 0.0, 50.0)).negative);
  EXPECT_FALSE(model::MixInverse(a_, a_.m * a_.g, V3(0.1, -0.1, 0.0)).saturated());
  for (std::size_t i = 0; i < samples.size(); ++i)
    acc.OnSample(static_cast<std::int64_t>(i), samples[i]);
  const Metrics m = acc.Finish(Completed(5.0));
  EXPECT_NEAR(m.saturation_fraction, 4.0 / 6.0, kRoundoffTol);
  EXPECT_NEAR(m.thrust_nonpositive_fraction, 2.0 / 6.0, kRoundoffTol);
}

TEST_F(MetricsTest, RotorUsageIsTheLargestAndSmallestSquaredSpeedOverTheLimitsSquare) {
  // Closed form of the inverse of (3): w_i^2 = F/4b +- tau_1,2/2lb +- tau_3/4c. Hover gives
  // every rotor h = m g / (4 b w_max^2) = m g / MaxThrust; a yaw torque 0.4 c w_max^2 moves two
  // rotors up and two down by exactly 0.1 of w_max^2; half the largest thrust gives 0.5.
  MetricsAccumulator acc(a_, MetricsOptions{});
  const double h = a_.m * a_.g / a_.MaxThrust();
  const double w2max = a_.w_max * a_.w_max;
  sim::Sample s = Hover(a_, 0.0);
  acc.OnSample(0, s);
  s = Hover(a_, 1.0);
  s.u.tau = V3(0.0, 0.0, 0.4 * a_.c * w2max);
  acc.OnSample(1, s);
  s = Hover(a_, 2.0);
  s.u.F = 0.5 * a_.MaxThrust();
  acc.OnSample(2, s);
  const Metrics m = acc.Finish(Completed(2.0));
  EXPECT_NEAR(m.rotor_usage_max, std::max(h + 0.1, 0.5), kRoundoffTol);
  EXPECT_NEAR(m.rotor_usage_min, std::min(h - 0.1, 0.5), kRoundoffTol);
  EXPECT_NEAR(GoalMetricValue(m, "rotor_usage_max"), m.rotor_usage_max, 0.0);
  // A command above the limit reads above 1, one that needs a rotor to push below 0.
  MetricsAccumulator over(a_, MetricsOptions{});
  s = Hover(a_, 0.0);
  s.u.F = 1.25 * a_.MaxThrust();
  over.OnSample(0, s);
  s.u.F = 0.0;
  s.u.tau = V3(0.0, 0.0, 0.4 * a_.c * w2max);
  over.OnSample(1, s);
  const Metrics mo = over.Finish(Completed(1.0));
  EXPECT_NEAR(mo.rotor_usage_max, 1.25, kRoundoffTol);
  EXPECT_NEAR(mo.rotor_usage_min, -0.1, kRoundoffTol);
}

}  // namespace
}  // namespace quadtune::cost
