// DisturbanceFrequencyResponse (cost/frequency_response.h): the closed forms against a direct
// evaluation of the linear loops they come from, the coupling bound against the coupled loop,
// the sinusoid fit, and quad_450's measured response against the closed forms. Planted faults
// and failing configurations show that each check can fail.
#include "cost/frequency_response.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <ctime>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <Eigen/Dense>

#include "control/observer_response.h"
#include "cost/run.h"
#include "problem/problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::cost {
namespace {

using Complex = std::complex<double>;
using quadtune::testing::kRoundoffTol;
constexpr double kPi = std::numbers::pi;

// ---- Named tolerances, each with the reason for its size ----------------------------------

/// A 2x2 or 3x3 complex solve of (sI - A) x = b with entries up to ~1e3 (w in [1e-3, 1e3],
/// gains up to 50): relative error ~ cond * eps, cond <= ~1e4 here, so ~1e-12; 1e-10 leaves a
/// margin and still fails any wrong coefficient (dropping the +1 of K L + 1 moves the value 3%).
constexpr double kDirectEvalRel = 1e-10;

/// The least-squares fit of exact samples: normal equations summed over a few hundred O(1)
/// products, ~n eps |y| ~ 1e-13; 1e-12 is above that and far below any fitting error.
constexpr double kFitTol = 1e-12;

/// The z observer loop, measured against its closed form. On z nothing was dropped (e13' =
/// -k13 e13 + dtilde_3 is exact), so only the integrator (quad_450: Dormand-Prince at rtol 1e-5,
/// atol 1e-7, errors that the fit averages over the window) and the observer's transient
/// (modes -3.3 and -9.7 1/s, down by exp(-23) after the 7 s discarded) remain. Seen: 1.4e-9.
/// 1e-4 is loose against that and far below what a modelling slip would give (a wrong sign of
/// the +1 of K L + 1 moves the gain by 2/(K L) ~ 6%).
constexpr double kExactObserverRel = 1e-4;

/// The z position error against its exact closed form: the slowest mode (-Gamma_p = -1 1/s,
/// which the position error does carry) is discarded for 7 time constants (frequency_response.cc),
/// leaving exp(-7) = 9e-4 of a transient of the order of the steady amplitude. 2 exp(-7) allows
/// a transient twice the steady amplitude. Seen: 1.4e-4, the same at rtol 1e-5 and 1e-9.
const double kTransientRel = 2.0 * std::exp(-7.0);

/// What ObserverCouplingBound's linear model leaves out on x and roll: second order in the
/// amplitude ((A/g)^2 = (0.45/9.81)^2 = 2e-3 on the force channel, the tilt it asks for), the
/// DSC filters (Gamma = 10 ms, entering the residual through the same 1/((s + L)(s + K))
/// factor the bound carries), the integrator and the transient as above. 5e-3 covers their sum.
constexpr double kUnmodelledRel = 5e-3;

/// Low-frequency log-slope of a tracking error: with a disturbance observer every tracking error
/// is ~ s (the residual's zero at s = 0), slope 1, corrected by O((w / w_c)^2) at the grid's
/// lowest points, 0.1 and 0.2 of the slowest corner w_c: <= 4%, and the coupling of x and roll
/// to the attitude loop shifts it a little more (seen: 0.97-0.99). 0.15 keeps those in and
/// leaves out a loop without integral action (slope 0) or with two integrators (slope 2).
constexpr double kSlopeTol = 0.15;

/// The sampled loop at 500 Hz against the continuous loop's closed form on z: the hold delays
/// the command by Tc/2 = 1 ms and forward Euler steps the observer; on a loop whose corners are
/// below 13 rad/s that moves the residual by ~ (K1 + L1) Tc/2 = 1.3%. Seen: <= 1.1%.
constexpr double kZeroOrderHoldRel = 0.03;

// ---- Helpers -----------------------------------------------------------------------------

double Rel(double measured, double model) { return std::abs(measured / model - 1.0); }

/// dtilde / d and e_z / d by solving (sI - A) X = [s; 0; 0] D for the states (dtilde, u, e_z)
/// of the header: dtilde' = d' - L dtilde - u, u' = -K u + dtilde, e_z' = -gp e_z + u.
Eigen::Vector3cd DirectObserverLoop(double K, double L, double gp, double w) {
  const Complex s(0.0, w);
  Eigen::Matrix3cd A;
  A << -L, -1.0, 0.0,  //
      1.0, -K, 0.0,    //
      0.0, 1.0, -gp;
  const Eigen::Vector3cd b(s, 0.0, 0.0);
  return (s * Eigen::Matrix3cd::Identity() - A).partialPivLu().solve(b);
}

/// The x force residual with the attitude coupling kept (header comment): pitch chain H, loop
/// G = 1/(s + K1 + zeta^2 H), residual s / (s + L1 + G).
Complex CoupledForceResidual(const control::DobDscGains& g, double zeta, double w) {
  const Complex s(0.0, w);
  const Complex P = 1.0 / (s + g.K3[1] + 1.0 / (s + g.L2[1]));
  const Complex H = 1.0 / (s + g.K2[1] + P);
  const Complex G = 1.0 / (s + g.K1[0] + zeta * zeta * H);
  return s / (s + g.L1[0] + G);
}

/// The roll torque residual with the coupling kept: the roll chain through the y position loop.
Complex CoupledTorqueResidual(const control::DobDscGains& g, double zeta, double w) {
  const Complex s(0.0, w);
  const Complex P = 1.0 / (s + g.K1[1] + 1.0 / (s + g.L1[1]));
  const Complex H = 1.0 / (s + g.K2[0] + zeta * zeta * P);
  const Complex G = 1.0 / (s + g.K3[0] + H);
  return s / (s + g.L2[0] + G);
}

control::DobDscGains Gains(double K1, double K2, double K3, double L1, double L2) {
  control::DobDscGains g;
  g.K1.setConstant(K1);
  g.K2.setConstant(K2);
  g.K3.setConstant(K3);
  g.L1.setConstant(L1);
  g.L2.setConstant(L2);
  return g;
}

/// Every way the measured `points` disagree with the closed forms of the `claimed` gains beyond
/// the tolerances above (empty: they agree). A point not measured is a disagreement.
std::vector<std::string> ClosedFormDisagreements(const std::vector<FrequencyPoint>& points,
                                                 const control::DobDscGains& g) {
  std::vector<std::string> out;
  auto check = [&](const FrequencyPoint& p, const char* what, const std::optional<double>& m,
                   double model, double tol) {
    if (!m) {
      out.push_back("w = " + std::to_string(p.w) + ": " + what + " not measured");
    } else if (!(Rel(*m, model) <= tol)) {
      out.push_back("w = " + std::to_string(p.w) + ": " + what + " " + std::to_string(*m) +
                    " against " + std::to_string(model) + " (tolerance " + std::to_string(tol) +
                    " relative)");
    }
  };
  for (const FrequencyPoint& p : points) {
    if (!p.measured()) {
      out.push_back("w = " + std::to_string(p.w) + ": " + p.failure);
      continue;
    }
    check(p, "z observer", p.force_z.observer, ForceObserverResidualGain(g.K1[2], g.L1[2], p.w),
          kExactObserverRel);
    check(p, "z position error", p.force_z.error,
          VerticalPositionErrorGain(g.Gamma_p[2], g.K1[2], g.L1[2], p.w), kTransientRel);
    check(p, "x observer", p.force_x.observer, ForceObserverResidualGain(g.K1[0], g.L1[0], p.w),
          ObserverCouplingBound(g.K1[0], g.L1[0], p.w) + kUnmodelledRel);
    check(p, "roll observer", p.torque_roll.observer,
          control::TorqueObserverResidualGain(g.K3[0], g.L2[0], p.w),
          ObserverCouplingBound(g.K3[0], g.L2[0], p.w) + kUnmodelledRel);
  }
  return out;
}

/// Every tracking error whose log-slope between the two lowest points and between the second and
/// third is not 1 within kSlopeTol: the observer must remove slow disturbances.
std::vector<std::string> LowFrequencyRejectionFailures(const std::vector<FrequencyPoint>& p) {
  std::vector<std::string> out;
  if (p.size() < 3) return {"fewer than three points"};
  auto slope = [&](const char* what, auto error_of) {
    for (std::size_t k = 0; k + 1 < 3; ++k) {
      const std::optional<double> a = error_of(p[k]), b = error_of(p[k + 1]);
      if (!a || !b) {
        out.push_back(std::string(what) + ": not measured at w = " + std::to_string(p[k].w));
        continue;
      }
      const double s = std::log(*b / *a) / std::log(p[k + 1].w / p[k].w);
      if (!(std::abs(s - 1.0) <= kSlopeTol)) {
        out.push_back(std::string(what) + ": log-slope " + std::to_string(s) + " at w = " +
                      std::to_string(p[k].w));
      }
    }
  };
  slope("x position error", [](const FrequencyPoint& q) { return q.force_x.error; });
  slope("z position error", [](const FrequencyPoint& q) { return q.force_z.error; });
  slope("roll attitude error", [](const FrequencyPoint& q) { return q.torque_roll.error; });
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& line : v) s += line + "\n";
  return s;
}

/// quad_450 (the problem the report runs most), its default grid, measured once.
struct Quad450Run {
  problem::Problem problem;
  std::vector<double> w;
  std::vector<FrequencyPoint> points;
};

const Quad450Run& Quad450() {
  static const Quad450Run run = [] {
    Quad450Run r;
    r.problem = problem::LoadProblemFile("problems/quad_450.yaml");
    r.w = DefaultFrequencyGrid(r.problem.controller.dob_dsc);
    r.points = DisturbanceFrequencyResponse(r.problem.airframe, r.problem.controller,
                                            r.problem.simulation, r.w);
    return r;
  }();
  return run;
}

// ---- Closed forms ------------------------------------------------------------------------

TEST(FrequencyResponseClosedForms, MatchTheLinearLoopsTheyComeFrom) {
  for (const auto& [K, L, gp] : {std::tuple{3.0, 10.0, 1.0}, std::tuple{0.6, 0.6, 0.2},
                                 std::tuple{20.0, 50.0, 5.0}, std::tuple{5.0, 1.0, 1.0}}) {
    for (double w = 1e-3; w <= 1e3; w *= 1.7) {
      const Eigen::Vector3cd x = DirectObserverLoop(K, L, gp, w);
      EXPECT_NEAR(ForceObserverResidualGain(K, L, w), std::abs(x[0]),
                  kDirectEvalRel * std::abs(x[0]))
          << "K " << K << " L " << L << " w " << w;
      // The torque observer's form (control/observer_response.h) is the same loop with (K3, L2).
      EXPECT_NEAR(control::TorqueObserverResidualGain(K, L, w), std::abs(x[0]),
                  kDirectEvalRel * std::abs(x[0]));
      EXPECT_NEAR(VerticalPositionErrorGain(gp, K, L, w), std::abs(x[2]),
                  kDirectEvalRel * std::abs(x[2]))
          << "K " << K << " L " << L << " gp " << gp << " w " << w;
    }
  }
}

TEST(FrequencyResponseClosedForms, LimitsAndAHandValue) {
  // w -> 0: a slow disturbance is estimated (residual ~ w K / (K L + 1)); w -> inf: nothing is
  // (residual 1 - L / w + ...). The position error vanishes at both ends (~ w and ~ 1/w^2).
  EXPECT_NEAR(ForceObserverResidualGain(3, 10, 1e-9), 0.0, 1e-9);
  EXPECT_NEAR(ForceObserverResidualGain(3, 10, 1e9), 1.0, 1e-6);
  EXPECT_LT(ForceObserverResidualGain(3, 10, 1e-3), ForceObserverResidualGain(3, 10, 1e-2));
  EXPECT_NEAR(VerticalPositionErrorGain(1, 3, 10, 1e-9), 0.0, 1e-9);
  EXPECT_NEAR(VerticalPositionErrorGain(1, 3, 10, 1e9), 0.0, 1e-9);
  // At w^2 = K L + 1 = 31 the denominator is (K + L) jw: |jw + K| / (K + L) = sqrt(40) / 13.
  EXPECT_NEAR(ForceObserverResidualGain(3, 10, std::sqrt(31.0)), std::sqrt(40.0) / 13.0,
              kRoundoffTol);
}

TEST(FrequencyResponseClosedForms, CouplingBoundHoldsForTheCoupledLoop) {
  // The bound of the header, against the loops with the coupling kept, for gains from the
  // tuning boxes' lower ends to their upper ends and zeta from g to 2 g.
  for (const control::DobDscGains& g :
       {Gains(3, 5, 5, 10, 10), Gains(0.6, 0.6, 0.5, 0.6, 0.6), Gains(20, 30, 50, 50, 100),
        Gains(1, 10, 2, 30, 3)}) {
    for (double zeta : {9.81, 19.62}) {
      for (double w = 1e-2; w <= 1e3; w *= 1.3) {
        const double force_gap =
            std::abs(std::abs(CoupledForceResidual(g, zeta, w)) /
                         ForceObserverResidualGain(g.K1[0], g.L1[0], w) -
                     1.0);
        EXPECT_LE(force_gap, ObserverCouplingBound(g.K1[0], g.L1[0], w) + kRoundoffTol)
            << "K1 " << g.K1[0] << " L1 " << g.L1[0] << " zeta " << zeta << " w " << w;
        const double torque_gap =
            std::abs(std::abs(CoupledTorqueResidual(g, zeta, w)) /
                         control::TorqueObserverResidualGain(g.K3[0], g.L2[0], w) -
                     1.0);
        EXPECT_LE(torque_gap, ObserverCouplingBound(g.K3[0], g.L2[0], w) + kRoundoffTol)
            << "K3 " << g.K3[0] << " L2 " << g.L2[0] << " zeta " << zeta << " w " << w;
      }
    }
  }
  // And it says something for Section 4's gains: (2/K1)/L1 = 6.7% at most, falling as 1/w.
  EXPECT_LE(ObserverCouplingBound(3, 10, 1e-3), 2.0 / 30.0 + kRoundoffTol);
  EXPECT_LT(ObserverCouplingBound(3, 10, 100.0), 0.004);
}

// ---- The sinusoid fit --------------------------------------------------------------------

/// Samples of y(t) = offset + A sin(w t + phase) + h sin(3 w t + 1) on [t0, t0 + periods 2 pi / w)
/// with `per_period` samples per period.
void Signal(double w, double t0, double periods, int per_period, double offset, double A,
            double phase, double h, std::vector<double>* t, std::vector<double>* y) {
  const double dt = 2.0 * kPi / w / per_period;
  const int n = static_cast<int>(std::lround(periods * per_period));
  t->clear();
  y->clear();
  for (int k = 0; k < n; ++k) {
    const double tk = t0 + k * dt;
    t->push_back(tk);
    y->push_back(offset + A * std::sin(w * tk + phase) + h * std::sin(3.0 * w * tk + 1.0));
  }
}

TEST(FitSinusoid, RecoversAmplitudePhaseAndOffset) {
  std::vector<double> t, y;
  // Whole periods: the harmonic at 3 w is orthogonal to the regressors and drops out.
  Signal(2.0, 7.3, 5, 37, 0.3, 2.0, 0.4, 0.2, &t, &y);
  SinusoidFit f = FitSinusoid(t, y, 2.0);
  EXPECT_NEAR(f.amplitude, 2.0, kFitTol);
  EXPECT_NEAR(f.phase, 0.4, kFitTol);
  EXPECT_NEAR(f.offset, 0.3, kFitTol);
  EXPECT_NEAR(f.residual_rms, 0.2 / std::sqrt(2.0), kFitTol);  // the harmonic is what is left
  // Not whole periods, no harmonic: least squares is still exact.
  Signal(2.0, 0.0, 2.3, 40, -1.0, 0.5, -2.0, 0.0, &t, &y);
  f = FitSinusoid(t, y, 2.0);
  EXPECT_NEAR(f.amplitude, 0.5, kFitTol);
  EXPECT_NEAR(f.phase, -2.0, kFitTol);
  EXPECT_NEAR(f.offset, -1.0, kFitTol);
}

TEST(FitSinusoid, AWrongFrequencyGivesAWrongAmplitude) {
  // The planted fault "wrong w in the fit": 10% off over 10 periods, the phase drifts by 2 pi,
  // the fitted amplitude collapses and the residual is the whole signal.
  std::vector<double> t, y;
  Signal(2.0, 7.0, 10, 32, 0.0, 1.0, 0.0, 0.0, &t, &y);
  const SinusoidFit f = FitSinusoid(t, y, 2.2);
  EXPECT_GT(std::abs(f.amplitude - 1.0), 0.1);
  EXPECT_GT(f.residual_rms, 0.5);
}

TEST(FitSinusoid, DegenerateInputsGiveNaN) {
  std::vector<double> t, y;
  EXPECT_TRUE(std::isnan(FitSinusoid({0.0, 1.0}, {1.0, 2.0}, 1.0).amplitude));
  EXPECT_TRUE(std::isnan(FitSinusoid({0.0, 1.0, 2.0}, {1.0, 2.0}, 1.0).amplitude));
  Signal(2.0, 0.0, 2, 16, 0.0, 1.0, 0.0, 0.0, &t, &y);
  EXPECT_TRUE(std::isnan(FitSinusoid(t, y, 0.0).amplitude));
  EXPECT_TRUE(std::isnan(FitSinusoid(t, y, std::nan("")).amplitude));
  // A window 1e-4 of a period long: sin, cos and 1 are indistinguishable.
  Signal(2.0, 1.0, 1e-4, 1'000'000, 0.0, 1.0, 0.0, 0.0, &t, &y);
  ASSERT_GE(t.size(), 3u);
  EXPECT_TRUE(std::isnan(FitSinusoid(t, y, 2.0).amplitude));
}

// ---- The grid ----------------------------------------------------------------------------

TEST(DefaultFrequencyGrid, ADecadeBeyondTheSlowestAndFastestCorners) {
  // Section 4: corners Gamma_p = 1 ... L = 10 rad/s.
  const std::vector<double> w = DefaultFrequencyGrid(control::DobDscGains::HaPark2022());
  ASSERT_EQ(w.size(), 11u);
  EXPECT_NEAR(w.front(), 0.1, kRoundoffTol);
  EXPECT_NEAR(w.back(), 100.0, kRoundoffTol);
  for (std::size_t k = 1; k + 1 < w.size(); ++k) {
    EXPECT_NEAR(w[k + 1] / w[k], w[1] / w[0], kRoundoffTol);  // log-spaced
  }
  // A cap of 20 s keeps a period within 10 s: the low end rises to 2 pi / 10.
  FrequencyResponseOptions o;
  o.max_duration = 20.0;
  const std::vector<double> capped = DefaultFrequencyGrid(control::DobDscGains::HaPark2022(), o, 5);
  ASSERT_EQ(capped.size(), 5u);
  EXPECT_NEAR(capped.front(), 2.0 * kPi / 10.0, kRoundoffTol);
  EXPECT_NEAR(capped.back(), 100.0, kRoundoffTol);
}

// ---- quad_450 measured -------------------------------------------------------------------

TEST(Quad450FrequencyResponse, MeasuresEveryPointUnsaturated) {
  const Quad450Run& r = Quad450();
  ASSERT_EQ(r.points.size(), 11u);
  for (const FrequencyPoint& p : r.points) {
    EXPECT_TRUE(p.measured()) << "w " << p.w << ": " << p.failure;
    EXPECT_FALSE(p.saturated) << "w " << p.w;
    EXPECT_LT(p.rotor_usage_max, 1.0) << "w " << p.w;
    // The default amplitudes: 5% of the hover headroom (9.06 m/s^2 up, 59.4 rad/s^2 of roll).
    EXPECT_NEAR(p.force_amplitude, 0.05 * (4 * 5.84e-6 * 1100 * 1100 - 1.5 * 9.81) / 1.5, 1e-9);
    EXPECT_NEAR(p.torque_amplitude,
                0.05 * 0.2555 * 5.84e-6 * 2 * (1100.0 * 1100.0 - 1.5 * 9.81 / (4 * 5.84e-6)) /
                    0.029125,
                1e-9);
    // Whole periods from fit_from to the end, after at least 7 s (sigma = 1/s) of transient.
    EXPECT_GE(p.fit_from, 7.0 - 1e-9);
    const double periods = (p.duration - p.fit_from) * p.w / (2.0 * kPi);
    EXPECT_NEAR(periods, std::round(periods), 1e-6) << "w " << p.w;
  }
}

TEST(Quad450FrequencyResponse, ObserversAgreeWithTheClosedForms) {
  const Quad450Run& r = Quad450();
  EXPECT_EQ(Join(ClosedFormDisagreements(r.points, r.problem.controller.dob_dsc)), "");
  // The closed forms and bounds the points carry are those of the gains.
  const control::DobDscGains& g = r.problem.controller.dob_dsc;
  for (const FrequencyPoint& p : r.points) {
    EXPECT_EQ(p.force_x.model, ForceObserverResidualGain(g.K1[0], g.L1[0], p.w));
    EXPECT_EQ(p.force_x.bound, ObserverCouplingBound(g.K1[0], g.L1[0], p.w));
    EXPECT_EQ(p.force_z.bound, 0.0);
    EXPECT_EQ(p.torque_roll.model, control::TorqueObserverResidualGain(g.K3[0], g.L2[0], p.w));
    ASSERT_TRUE(p.force_z.error_model.has_value());
    EXPECT_FALSE(p.force_x.error_model.has_value());
  }
}

TEST(Quad450FrequencyResponse, TrackingErrorsFallAtLowFrequency) {
  const Quad450Run& r = Quad450();
  EXPECT_EQ(Join(LowFrequencyRejectionFailures(r.points)), "");
  // And they are small there against their peak: the observer removes slow disturbances.
  double peak = 0.0;
  for (const FrequencyPoint& p : r.points) peak = std::max(peak, p.force_x.error.value_or(0.0));
  EXPECT_LT(r.points.front().force_x.error.value_or(1.0), 0.1 * peak);
}

TEST(Quad450FrequencyResponse, APlantedTinyObserverGainFailsTheChecks) {
  // The same airframe flown with L1 = L2 = 0.01, checked against the closed forms of the gains
  // the problem claims. The hover loop then decays at ~0.05/s: a longer cap fits the transient.
  const Quad450Run& r = Quad450();
  control::ControllerSpec faulty = r.problem.controller;
  faulty.dob_dsc.L1.setConstant(0.01);
  faulty.dob_dsc.L2.setConstant(0.01);
  FrequencyResponseOptions o;
  o.max_duration = 400.0;
  const std::vector<double> low(r.w.begin(), r.w.begin() + 3);
  const std::vector<FrequencyPoint> p =
      DisturbanceFrequencyResponse(r.problem.airframe, faulty, r.problem.simulation, low, o);
  for (const FrequencyPoint& q : p) ASSERT_TRUE(q.measured()) << q.failure;
  EXPECT_NE(Join(ClosedFormDisagreements(p, r.problem.controller.dob_dsc)), "");
  EXPECT_NE(Join(LowFrequencyRejectionFailures(p)), "");
  // The same checks on the correct gains over the same frequencies pass.
  const std::vector<FrequencyPoint> good(r.points.begin(), r.points.begin() + 3);
  EXPECT_EQ(Join(ClosedFormDisagreements(good, r.problem.controller.dob_dsc)), "");
  EXPECT_EQ(Join(LowFrequencyRejectionFailures(good)), "");
}

TEST(Quad450FrequencyResponse, SaturationIsMarkedAndRetriedSmaller) {
  const Quad450Run& r = Quad450();
  FrequencyResponseOptions o;
  o.force_amplitude = 8.0;    // m/s^2, most of the 9.06 of headroom
  o.torque_amplitude = 40.0;  // rad/s^2, of 59.4
  o.saturation_retries = 0;
  const FrequencyPoint big = DisturbanceFrequencyResponse(r.problem.airframe, r.problem.controller,
                                                          r.problem.simulation, {100.0}, o)[0];
  EXPECT_TRUE(big.saturated);
  EXPECT_GT(big.rotor_usage_max, 1.0);
  EXPECT_EQ(big.force_amplitude, 8.0);
  o.saturation_retries = 2;
  const FrequencyPoint retried = DisturbanceFrequencyResponse(
      r.problem.airframe, r.problem.controller, r.problem.simulation, {100.0}, o)[0];
  EXPECT_FALSE(retried.saturated);
  EXPECT_LT(retried.force_amplitude, 8.0);
  EXPECT_LT(retried.rotor_usage_max, 1.0);
  // The ideal plant flies the command whatever the rotors could: the gain does not depend on the
  // amplitude (linearity over a factor 10-100).
  ASSERT_TRUE(big.measured() && retried.measured());
  EXPECT_LT(Rel(*retried.force_x.observer, *big.force_x.observer), kUnmodelledRel);
  EXPECT_LT(Rel(*retried.torque_roll.observer, *big.torque_roll.observer), kUnmodelledRel);
}

TEST(Quad450FrequencyResponse, FixedStepLoopsRunOnTheirGrids) {
  const Quad450Run& r = Quad450();
  const std::vector<double> w = {0.5, 5.0, 50.0};
  sim::SimulationOptions rk4 = r.problem.simulation;
  rk4.integrator = sim::IntegratorType::kRk4;
  rk4.step = 1e-3;
  sim::SimulationOptions sampled = rk4;
  sampled.loop = sim::LoopType::kSampled;
  sampled.control_period = 2e-3;  // 500 Hz
  sampled.sample_period = 4e-3;
  for (const auto& [o, grid, tol] :
       {std::tuple{rk4, rk4.step, kTransientRel},
        std::tuple{sampled, sampled.control_period, kZeroOrderHoldRel}}) {
    for (const FrequencyPoint& p :
         DisturbanceFrequencyResponse(r.problem.airframe, r.problem.controller, o, w)) {
      ASSERT_TRUE(p.measured()) << p.failure;
      const double n = p.duration / grid;
      EXPECT_NEAR(n, std::round(n), 1e-6) << "w " << p.w;
      EXPECT_LT(Rel(*p.force_z.observer, p.force_z.model), tol) << "w " << p.w;
    }
  }
}

// ---- Failures are points with reasons -----------------------------------------------------

// The samples of a run are bounded like its steps. Dormand-Prince's dense output samples (and
// evaluates the law) every sample period whatever its step count, so a problem's very fine
// sample_period (5e-7 s: 3e7 samples in 15 s, gigabytes of recorded window) must not set the
// grid: the samples are capped at max_steps, and the points are still measured on a coarser grid.
TEST(Quad450FrequencyResponse, AFineSamplePeriodDoesNotSetTheNumberOfSamples) {
  const Quad450Run& r = Quad450();
  sim::SimulationOptions fine = r.problem.simulation;
  ASSERT_EQ(fine.integrator, sim::IntegratorType::kDopri5) << "the adaptive case is the one to bound";
  fine.sample_period = 5e-7;
  FrequencyResponseOptions o;
  o.max_steps = 20'000;
  for (const FrequencyPoint& p : DisturbanceFrequencyResponse(r.problem.airframe, r.problem.controller, fine, {0.5, 5.0}, o)) {
    ASSERT_TRUE(p.measured()) << "w " << p.w << ": " << p.failure;
    EXPECT_LT(Rel(*p.force_z.observer, p.force_z.model), kTransientRel) << "w " << p.w;
  }
}

TEST(FrequencyResponseFailures, ADivergingRunIsAPointWithAReason) {
  // 1e4 rad/s^2 of roll torque at 12.6 rad/s tips the vehicle past the tilt limit.
  const Quad450Run& r = Quad450();
  FrequencyResponseOptions o;
  o.torque_amplitude = 1e4;
  o.saturation_retries = 0;
  std::vector<FrequencyPoint> p;
  ASSERT_NO_THROW(p = DisturbanceFrequencyResponse(r.problem.airframe, r.problem.controller,
                                                   r.problem.simulation, {12.6}, o));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_FALSE(p[0].measured());
  EXPECT_NE(p[0].failure.find("tilt_limit"), std::string::npos) << p[0].failure;
  EXPECT_FALSE(p[0].force_x.observer || p[0].force_z.error || p[0].torque_roll.observer);
  EXPECT_TRUE(std::isfinite(p[0].torque_roll.model));  // closed forms need no run
}

TEST(FrequencyResponseFailures, AnUnstableHoverIsRefusedAndDoesDiverge) {
  // DSC filters of 0.5 s behind Section 4's gains: the linearised hover loop has an
  // oscillation growing at 2.4/s.
  const Quad450Run& r = Quad450();
  control::ControllerSpec slow = r.problem.controller;
  slow.dob_dsc.Gamma1.setConstant(0.5);
  slow.dob_dsc.Gamma2.setConstant(0.5);
  const std::vector<FrequencyPoint> p =
      DisturbanceFrequencyResponse(r.problem.airframe, slow, r.problem.simulation, {1.0, 10.0});
  for (const FrequencyPoint& q : p) {
    EXPECT_NE(q.failure.find("not asymptotically stable"), std::string::npos) << q.failure;
  }
  // The refusal is right: the hover, nudged by a small disturbance, leaves.
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  s.d.axes[0].terms.push_back({.amplitude = 0.01, .omega = 1.0, .phase = 0.0});
  const std::unique_ptr<control::Controller> law =
      control::MakeController(slow, r.problem.airframe);
  sim::SimulationOptions o = r.problem.simulation;
  o.duration = 60.0;
  const RunOutput run = RunScenario(r.problem.airframe, *law, s, o, MetricsOptions{}, 0);
  EXPECT_NE(run.metrics.status, "ok");
}

TEST(FrequencyResponseFailures, BadInputsArePointsWithReasons) {
  const Quad450Run& r = Quad450();
  const model::Airframe& a = r.problem.airframe;
  const sim::SimulationOptions& sim = r.problem.simulation;
  auto only_failure = [](const std::vector<FrequencyPoint>& p, const std::string& needle) {
    for (const FrequencyPoint& q : p) {
      EXPECT_FALSE(q.measured());
      EXPECT_NE(q.failure.find(needle), std::string::npos) << q.failure;
    }
  };
  control::ControllerSpec rb = r.problem.controller;
  rb.type = "rb_smc";
  only_failure(DisturbanceFrequencyResponse(a, rb, sim, {1.0}), "needs a dob_dsc controller");
  control::ControllerSpec zero = r.problem.controller;
  zero.dob_dsc.K1[0] = 0.0;
  only_failure(DisturbanceFrequencyResponse(a, zero, sim, {1.0}), "controller.gains.K1[0]");
  // Frequencies: not positive, not finite, and one whose period exceeds the cap.
  const std::vector<FrequencyPoint> p = DisturbanceFrequencyResponse(
      a, r.problem.controller, sim, {0.0, -1.0, std::nan(""), 1e-3, 1.0});
  ASSERT_EQ(p.size(), 5u);
  only_failure({p[0], p[1], p[2]}, "expected a finite angular frequency > 0");
  only_failure({p[3]}, "above max_duration");
  EXPECT_TRUE(p[4].measured()) << p[4].failure;
  // A fixed step too fine for the step budget is refused before it runs.
  sim::SimulationOptions fine = sim;
  fine.integrator = sim::IntegratorType::kRk4;
  fine.step = 1e-6;
  fine.sample_period = 1e-3;
  fine.noise_period = 0.0;
  only_failure(DisturbanceFrequencyResponse(a, r.problem.controller, fine, {10.0}),
               "above max_steps");
  FrequencyResponseOptions bad;
  bad.force_amplitude = -1.0;
  only_failure(DisturbanceFrequencyResponse(a, r.problem.controller, sim, {1.0}, bad),
               "amplitudes");
}

}  // namespace
}  // namespace quadtune::cost
