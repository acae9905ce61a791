// The uncertainty class of src/assure and the `uncertainty:` section of problem files:
// the scenario-approach sample size against its closed form and a direct binomial sum, the
// counter-based member draws and their statistics, every target applied to a known scenario,
// the margins of hand-made outcomes, and the loader (round trip, errors naming file:line and
// key) with PlantAirframe.
#include "assure/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "cost/objective.h"
#include "problem/problem.h"
#include "scenario/scenario.h"
#include "test_utils/tolerances.h"

namespace quadtune::assure {
namespace {

using quadtune::testing::kClosedFormTol;
using quadtune::testing::kRoundoffTol;
using quadtune::testing::kStatSigmas;

constexpr double kDeg = std::numbers::pi / 180.0;

/// BinomialTail against a sum of a handful of terms computed here: lgamma and exp of
/// arguments up to ~1e4 lose ~1e-12 relative (lgamma(1e4) ~ 8e4 has an ulp of 1.5e-11 in
/// absolute terms, which exp turns into that relative error of a term); 1e-9 leaves a factor
/// ~100 and still detects any wrong coefficient or exponent (they change the sum by O(1)).
constexpr double kTailRelTol = 1e-9;

// ---------------------------------------------------------------------------------------------
// 1. BinomialTail and ScenarioSampleSize.

/// C(n, i) for small n, exactly (products of integers below 2^53).
double Choose(int n, int i) {
  double c = 1.0;
  for (int j = 1; j <= i; ++j) c = c * (n - i + j) / j;
  return c;
}

/// P[Bin(n, eps) <= k] by the ratio recurrence of consecutive terms, an independent route:
/// t_0 = (1 - eps)^n, t_{i+1} = t_i (n - i) / (i + 1) eps / (1 - eps).
double TailByRecurrence(long long n, int k, double eps) {
  double t = std::exp(static_cast<double>(n) * std::log1p(-eps));
  double sum = t;
  for (int i = 0; i < k && i < n; ++i) {
    t *= static_cast<double>(n - i) / static_cast<double>(i + 1) * eps / (1.0 - eps);
    sum += t;
  }
  return sum;
}

TEST(BinomialTail, MatchesADirectSumWithExactBinomials) {
  constexpr int kN = 10;
  constexpr double kEps = 0.3;
  double direct = 0.0;
  for (int k = 0; k <= 3; ++k) {
    direct += Choose(kN, k) * std::pow(kEps, k) * std::pow(1.0 - kEps, kN - k);
    EXPECT_NEAR(BinomialTail(kN, k, kEps), direct, kTailRelTol * direct) << "k = " << k;
  }
  // C(10, i) themselves, so that the direct sum is what it claims to be.
  EXPECT_EQ(Choose(10, 2), 45.0);
  EXPECT_EQ(Choose(10, 3), 120.0);
}

TEST(BinomialTail, KnownIdentities) {
  for (double eps : {0.01, 0.3, 0.9}) {
    SCOPED_TRACE("eps = " + std::to_string(eps));
    // At least k of n draws can never exceed n: the tail is the whole distribution.
    EXPECT_EQ(BinomialTail(5, 5, eps), 1.0);
    EXPECT_EQ(BinomialTail(5, 7, eps), 1.0);
    EXPECT_EQ(BinomialTail(0, 0, eps), 1.0);
    // k = 0: no violation in n draws, (1 - eps)^n.
    EXPECT_NEAR(BinomialTail(7, 0, eps), std::pow(1.0 - eps, 7), kTailRelTol * std::pow(1.0 - eps, 7));
    // k = n - 1: everything but "all n violate", 1 - eps^n.
    EXPECT_NEAR(BinomialTail(6, 5, eps), 1.0 - std::pow(eps, 6), kTailRelTol);
    // Decreasing in n, increasing in k.
    EXPECT_LT(BinomialTail(40, 2, eps), BinomialTail(39, 2, eps));
    EXPECT_GT(BinomialTail(40, 3, eps), BinomialTail(40, 2, eps));
  }
}

TEST(ScenarioSampleSize, ZeroViolationsIsTheClosedForm) {
  struct Case {
    double eps, beta;
  };
  for (const Case c : {Case{0.01, 1e-6}, Case{0.05, 1e-3}, Case{0.2, 1e-2}, Case{0.1, 0.5},
                       Case{0.3, 1e-9}, Case{1e-3, 1e-6}, Case{1e-4, 1e-9}}) {
    SCOPED_TRACE("eps = " + std::to_string(c.eps) + ", beta = " + std::to_string(c.beta));
    const double ratio = std::log(c.beta) / std::log1p(-c.eps);
    // Away from an integer, so that the ceiling does not depend on the last bits of the logs
    // (both logs are exact to ~1e-16 relative, so ratio to ~1e-16 * 2e5 at most).
    constexpr double kAwayFromInteger = 1e-6;
    ASSERT_GT(std::abs(ratio - std::round(ratio)), kAwayFromInteger);
    EXPECT_EQ(ScenarioSampleSize(c.eps, c.beta, 0), static_cast<long long>(std::ceil(ratio)));
  }
  // The number the documentation quotes.
  EXPECT_EQ(ScenarioSampleSize(0.01, 1e-6, 0), 1375);
}

TEST(ScenarioSampleSize, WithViolationsIsTheSmallestNWhoseTailIsBelowBeta) {
  for (const int k : {1, 2, 5}) {
    for (const double eps : {0.01, 0.05, 0.2}) {
      for (const double beta : {1e-2, 1e-6}) {
        SCOPED_TRACE("k = " + std::to_string(k) + ", eps = " + std::to_string(eps) +
                     ", beta = " + std::to_string(beta));
        const long long n = ScenarioSampleSize(eps, beta, k);
        ASSERT_GT(n, k);
        EXPECT_LE(BinomialTail(n, k, eps), beta);
        EXPECT_GT(BinomialTail(n - 1, k, eps), beta);
        // The tail at these N by an independent route.
        for (const long long m : {n - 1, n}) {
          const double want = TailByRecurrence(m, k, eps);
          EXPECT_NEAR(BinomialTail(m, k, eps), want, kTailRelTol * want) << "N = " << m;
        }
        // Allowing violations needs more members than allowing fewer.
        EXPECT_GT(n, ScenarioSampleSize(eps, beta, k - 1));
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// 2. DrawMember.

UncertainParameter Param(const std::string& name, Target target, double min, double max,
                         int index = -1, Family family = Family::kNone) {
  return {.name = name, .unit = "1", .target = target, .family = family, .index = index,
          .min = min, .max = max};
}

UncertainParameter Normal(UncertainParameter q, double mean, double sd) {
  q.distribution = Distribution::kNormal;
  q.mean = mean;
  q.sd = sd;
  return q;
}

UncertaintyClass DrawClass() {
  UncertaintyClass u;
  u.present = true;
  u.parameters = {Param("plant.mass_scale", Target::kMassScale, 0.8, 1.2),
                  // Wide clip: essentially N(0, 2^2).
                  Normal(Param("initial_state.p[0]", Target::kInitialPosition, -20.0, 20.0, 0),
                         0.0, 2.0),
                  // Narrow clip, large sd: most draws land on a bound.
                  Normal(Param("plant.lift_scale", Target::kLiftScale, 0.9, 1.1), 1.0, 0.5),
                  Param("reference.time_scale", Target::kReferenceTimeScale, 0.5, 2.0)};
  return u;
}

TEST(DrawMember, IsAPureFunctionOfSeedAndIndex) {
  const UncertaintyClass u = DrawClass();
  const UncertaintyClass copy = DrawClass();
  for (std::uint64_t i : {0ull, 1ull, 17ull, 123456789ull}) {
    EXPECT_EQ(u.DrawMember(3, i), u.DrawMember(3, i));
    EXPECT_EQ(u.DrawMember(3, i), copy.DrawMember(3, i));
    EXPECT_NE(u.DrawMember(3, i), u.DrawMember(4, i));
    EXPECT_NE(u.DrawMember(3, i), u.DrawMember(3, i + 1));
  }
  // Drawing in another order gives the same members.
  std::vector<Eigen::VectorXd> forward, backward(10);
  for (std::uint64_t i = 0; i < 10; ++i) forward.push_back(u.DrawMember(8, i));
  for (std::uint64_t i = 10; i-- > 0;) backward[i] = u.DrawMember(8, i);
  EXPECT_EQ(forward, backward);
}

TEST(DrawMember, SampleStatisticsMatchTheDeclaredDistributions) {
  const UncertaintyClass u = DrawClass();
  constexpr int kDraws = 20000;
  const double n = kDraws;
  std::vector<double> sum(4, 0.0), sum2(4, 0.0);
  Eigen::Matrix4d cross = Eigen::Matrix4d::Zero();
  int lift_at_min = 0, lift_at_max = 0;
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::VectorXd x = u.DrawMember(11, static_cast<std::uint64_t>(i));
    ASSERT_EQ(x.size(), 4);
    for (int j = 0; j < 4; ++j) {
      const auto& q = u.parameters[static_cast<std::size_t>(j)];
      ASSERT_GE(x[j], q.min) << q.name;
      ASSERT_LE(x[j], q.max) << q.name;
      sum[static_cast<std::size_t>(j)] += x[j];
      sum2[static_cast<std::size_t>(j)] += x[j] * x[j];
    }
    cross += x * x.transpose();
    lift_at_min += x[2] == 0.9;
    lift_at_max += x[2] == 1.1;
  }
  auto mean = [&](int j) { return sum[static_cast<std::size_t>(j)] / n; };
  auto var = [&](int j) { return sum2[static_cast<std::size_t>(j)] / n - mean(j) * mean(j); };

  // Uniform [a, b]: mean (a + b)/2 with standard error (b - a)/sqrt(12 n); variance
  // (b - a)^2/12, whose estimator has standard error sqrt((m4 - sigma^4)/n) = sigma^2
  // sqrt(0.8/n) for a uniform (m4 = 1.8 sigma^4).
  for (const int j : {0, 3}) {
    const auto& q = u.parameters[static_cast<std::size_t>(j)];
    const double w = q.max - q.min, sigma2 = w * w / 12.0;
    EXPECT_NEAR(mean(j), 0.5 * (q.min + q.max), kStatSigmas * w / std::sqrt(12.0 * n)) << q.name;
    EXPECT_NEAR(var(j), sigma2, kStatSigmas * sigma2 * std::sqrt(0.8 / n)) << q.name;
  }
  // Normal with a clip at 10 sd: mean 0 with standard error sd/sqrt(n); variance sd^2 with
  // standard error sd^2 sqrt(2/n).
  EXPECT_NEAR(mean(1), 0.0, kStatSigmas * 2.0 / std::sqrt(n));
  EXPECT_NEAR(var(1), 4.0, kStatSigmas * 4.0 * std::sqrt(2.0 / n));
  // Independent parameters: the sample covariance of two of them has standard error
  // sigma_i sigma_j / sqrt(n) (each parameter must have its own stream).
  for (int i = 0; i < 4; ++i) {
    for (int j = i + 1; j < 4; ++j) {
      const double cov = cross(i, j) / n - mean(i) * mean(j);
      EXPECT_NEAR(cov, 0.0, kStatSigmas * std::sqrt(var(i) * var(j) / n)) << i << ", " << j;
    }
  }
  // N(1, 0.5^2) clipped to [0.9, 1.1]: P(at min) = P(Z <= -0.2) = Phi(-0.2), the same at max;
  // each count is binomial with standard deviation sqrt(n p (1 - p)).
  const double p_bound = 0.5 * std::erfc(0.2 / std::sqrt(2.0));
  const double count_sd = std::sqrt(n * p_bound * (1.0 - p_bound));
  EXPECT_NEAR(lift_at_min, n * p_bound, kStatSigmas * count_sd);
  EXPECT_NEAR(lift_at_max, n * p_bound, kStatSigmas * count_sd);
}

TEST(NominalMember, IsEachParametersNominalClampedToItsBox) {
  UncertaintyClass u;
  u.parameters = {Param("plant.mass_scale", Target::kMassScale, 0.8, 1.2),
                  Param("plant.drag_scale", Target::kDragScale, 1.1, 1.3),   // 1 below the box
                  Param("initial_state.p[2]", Target::kInitialPosition, -0.5, 0.5, 2),
                  Param("force_disturbance.phase_deg[0]", Target::kPhaseShift, 10.0, 20.0, 0,
                        Family::kForce)};  // 0 below the box
  const Eigen::VectorXd x = u.NominalMember();
  ASSERT_EQ(x.size(), 4);
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], 1.1);
  EXPECT_EQ(x[2], 0.0);
  EXPECT_EQ(x[3], 10.0);
}

// ---------------------------------------------------------------------------------------------
// A small problem with every kind of signal, and an uncertainty section over every key.

std::string BaseProblemText() {
  return R"(schema_version: 1
name: assure_unit
description: "uncertainty section tests"
airframe:
  mass: 1.5
  inertia: [0.029125, 0.029125, 0.055225]
  gravity: 9.81
  arm_length: 0.2555
  lift_coefficient: 5.84e-6
  drag_coefficient: 3.504e-7
  rotor_speed_max: 1100
controller:
  type: dob_dsc
  gains:
    K1: [3, 3, 3]
    K2: [5, 5, 5]
    K3: [5, 5, 5]
    L1: [10, 10, 10]
    L2: [10, 10, 10]
    Gamma_p: [1, 1, 1]
    Gamma1: [0.01, 0.01]
    Gamma2: [0.01, 0.01, 0.01]
    eps2: 0.5
simulation:
  duration: 2
  integrator: rk4
  step: 0.002
  sample_period: 0.01
metrics:
  steady_state_from: 1
output:
  trace_period: 0.05
scenarios:
  - name: gusty
    reference:
      type: sinusoids
      x: {offset: 0.1, terms: [{amplitude: 0.5, omega: 1, phase_deg: 90}]}
      y: {terms: [{amplitude: 0.5, omega: 1}, {amplitude: 0.1, omega: 3}]}
      z: {offset: 1, terms: [{amplitude: 0.2, omega: 0.5}]}
      psi: {offset: 0.2, terms: [{amplitude: 0.3, omega: 0.7}]}
    initial_state:
      p: [0.5, 0, 1]
      p_dot: [0, 0.5, 0.1]
      q_deg: [2, -3, 10]
      q_dot: [0.1, 0, 0]
    force_disturbance:
      constant: [0.2, 0.1, -0.3]
      sinusoids:
        - {axis: x, amplitude: 0.3, omega: 1.5}
        - {axis: x, amplitude: 0.1, omega: 4, phase: 0.25}
        - {axis: z, amplitude: 0.2, omega: 2, phase_deg: 30}
      steps:
        - {time: 0.8, rise_time: 0.1, value: [0.5, 0, 0]}
        - {time: 1.2, rise_time: 0, value: [0, 0.4, 0]}
    torque_disturbance:
      constant_rad_s2: [0.5, -0.5, 0.1]
      sinusoids:
        - {axis: y, amplitude_rad_s2: 0.2, omega: 6, phase: 0.5}
      steps:
        - {time: 0.3, rise_time: 0.05, value: [0, 0, 0.2]}
  - name: calm
    reference: {type: setpoint, position: [0, 0, 1], yaw: 0}
    initial_state: {p: [0, 0, 1], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {}
    torque_disturbance: {}
    noise: {q_variance_rad2: 1.0e-6, q_dot_variance_rad2_s2: 1.0e-5, seed: 3}
)";
}

std::string FullUncertaintyText() {
  return R"(uncertainty:
  plant:
    mass_scale: {min: 0.8, max: 1.2}
    inertia_scale: {min: [0.7, 1, 0.9], max: [1.3, 1, 1.1]}
    lift_scale: {min: 0.9, max: 1.1, distribution: normal, mean: 1, sd: 0.05}
    drag_scale: {min: 0.5, max: 1.5}
    rotor_speed_scale: {min: 0.95, max: 1.05}
  force_disturbance:
    amplitude_scale: {min: 0, max: 2}
    constant_scale: {min: 0, max: 2}
    step_scale: {min: 0.5, max: 1.5}
    frequency_scale: {min: 0.8, max: 1.25}
    phase_deg: {min: 0, max: 360}
    step_time_shift: {min: -0.5, max: 0.5}
  torque_disturbance:
    amplitude_scale: {min: 0, max: 2}
    phase_deg: {min: -90, max: 90, distribution: normal, mean: 0, sd: 30}
  initial_state:
    p: {min: -0.1, max: 0.1}
    q_deg: {min: [-3, -3, 0], max: [3, 3, 0]}
    q_dot: {min: [-0.1, -0.1, -0.1], max: [0.1, 0.2, 0.3]}
  reference:
    time_scale: {min: 0.9, max: 1.1}
  noise_seeds: vary
  hard_goals: false
  requirements:
    - {metric: rmse_steady, max: 0.05}
    - {metric: rotor_usage_max, max: 0.95}
  stress:
    starts: 2
    seed: 9
    stages:
      - {algorithm: GN_CRS2_LM, evaluations: 30}
      - {algorithm: LN_BOBYQA, evaluations: 20}
  guarantee: {epsilon: 0.1, beta: 0.001, violations: 1, seed: 5}
)";
}

problem::Problem BaseProblem() { return problem::LoadProblemString(BaseProblemText(), "base.yaml"); }

// ---------------------------------------------------------------------------------------------
// 3. MemberScenarios: each target on a known scenario.

/// The scenarios of member {v} of the one-parameter class {q}.
std::vector<scenario::Scenario> Apply(const std::vector<scenario::Scenario>& base,
                                      const UncertainParameter& q, double v) {
  UncertaintyClass u;
  u.present = true;
  u.parameters = {q};
  return MemberScenarios(base, u, Eigen::VectorXd::Constant(1, v));
}

struct TargetCase {
  std::string what;
  UncertainParameter q;
  double v;
  std::function<void(scenario::Scenario&)> expect;  ///< Applied to a copy of each base scenario.
};

TEST(MemberScenarios, EachTargetChangesExactlyWhatItShould) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  ASSERT_EQ(base.size(), 2u);
  ASSERT_EQ(base[0].d.axes[0].terms.size(), 2u);
  ASSERT_EQ(base[0].d.axes[2].terms.size(), 1u);
  const std::vector<TargetCase> cases = {
      {"mass", Param("m", Target::kMassScale, 0.5, 2), 1.3,
       [](auto& s) { s.mass_scale *= 1.3; }},
      {"inertia, all axes", Param("J", Target::kInertiaScale, 0.5, 2), 0.7,
       [](auto& s) { s.inertia_scale *= 0.7; }},
      {"inertia, axis 1", Param("J1", Target::kInertiaScale, 0.5, 2, 1), 1.4,
       [](auto& s) { s.inertia_scale[1] *= 1.4; }},
      {"lift", Param("b", Target::kLiftScale, 0.5, 2), 0.9, [](auto& s) { s.lift_scale *= 0.9; }},
      {"drag", Param("c", Target::kDragScale, 0.5, 2), 1.6, [](auto& s) { s.drag_scale *= 1.6; }},
      {"rotor speed", Param("w", Target::kRotorSpeedScale, 0.5, 2), 0.95,
       [](auto& s) { s.rotor_speed_scale *= 0.95; }},
      {"force amplitudes", Param("A", Target::kAmplitudeScale, 0, 2, -1, Family::kForce), 1.5,
       [](auto& s) {
         for (auto& a : s.d.axes)
           for (auto& t : a.terms) t.amplitude *= 1.5;
       }},
      {"torque amplitudes", Param("A", Target::kAmplitudeScale, 0, 2, -1, Family::kTorque), 0.5,
       [](auto& s) {
         for (auto& a : s.tau_d.axes)
           for (auto& t : a.terms) t.amplitude *= 0.5;
       }},
      {"force constant", Param("C", Target::kConstantScale, 0, 2, -1, Family::kForce), 2.0,
       [](auto& s) {
         for (auto& a : s.d.axes) a.offset *= 2.0;
       }},
      {"torque constant", Param("C", Target::kConstantScale, 0, 2, -1, Family::kTorque), 0.0,
       [](auto& s) {
         for (auto& a : s.tau_d.axes) a.offset *= 0.0;
       }},
      {"force steps", Param("S", Target::kStepScale, 0, 2, -1, Family::kForce), 1.25,
       [](auto& s) {
         for (auto& st : s.d.steps) st.value *= 1.25;
       }},
      {"torque steps", Param("S", Target::kStepScale, 0, 2, -1, Family::kTorque), 1.75,
       [](auto& s) {
         for (auto& st : s.tau_d.steps) st.value *= 1.75;
       }},
      {"force frequencies", Param("f", Target::kFrequencyScale, 0.5, 2, -1, Family::kForce), 1.1,
       [](auto& s) {
         for (auto& a : s.d.axes)
           for (auto& t : a.terms) t.omega *= 1.1;
       }},
      {"step 1 time", Param("T1", Target::kStepTimeShift, -1, 1, 1, Family::kForce), -0.5,
       [](auto& s) {
         if (s.d.steps.size() > 1) s.d.steps[1].time += -0.5;
       }},
      {"step 0 time clipped at 0", Param("T0", Target::kStepTimeShift, -1, 1, 0, Family::kTorque),
       -0.75,
       [](auto& s) {
         if (!s.tau_d.steps.empty()) s.tau_d.steps[0].time = 0.0;  // 0.3 - 0.75 < 0
       }},
      {"step 5 (none)", Param("T5", Target::kStepTimeShift, -1, 1, 5, Family::kForce), 0.5,
       [](auto&) {}},
      {"phase of term 9 (none)", Param("P9", Target::kPhaseShift, 0, 360, 9, Family::kForce),
       90.0, [](auto&) {}},
      {"initial position z", Param("p2", Target::kInitialPosition, -1, 1, 2), 0.25,
       [](auto& s) { s.initial.p[2] += 0.25; }},
      {"initial velocity x", Param("v0", Target::kInitialVelocity, -1, 1, 0), -0.3,
       [](auto& s) { s.initial.p_dot[0] += -0.3; }},
      {"initial rate y", Param("w1", Target::kInitialRate, -1, 1, 1), 0.2,
       [](auto& s) { s.initial.q_dot[1] += 0.2; }},
  };
  for (const TargetCase& c : cases) {
    SCOPED_TRACE(c.what);
    const std::vector<scenario::Scenario> got = Apply(base, c.q, c.v);
    ASSERT_EQ(got.size(), base.size());
    for (std::size_t j = 0; j < base.size(); ++j) {
      scenario::Scenario want = base[j];
      c.expect(want);
      EXPECT_TRUE(got[j] == want) << "scenario " << base[j].name;
    }
  }
  // The cases above do change something (a no-op implementation would pass the equalities
  // only for the "none" cases).
  EXPECT_FALSE(Apply(base, Param("m", Target::kMassScale, 0.5, 2), 1.3)[0] == base[0]);
}

TEST(MemberScenarios, PhaseShiftInDegreesGoesToTheKthSinusoidInXYZOrder) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  // Force terms: x has two (k = 0, 1), y none, z one (k = 2).
  struct Where {
    int k, axis, term;
  };
  for (const Where w : {Where{0, 0, 0}, Where{1, 0, 1}, Where{2, 2, 0}}) {
    SCOPED_TRACE("k = " + std::to_string(w.k));
    const auto got =
        Apply(base, Param("P", Target::kPhaseShift, -180, 180, w.k, Family::kForce), 45.0);
    scenario::Scenario want = base[0];
    double& phase = want.d.axes[static_cast<std::size_t>(w.axis)].terms[static_cast<std::size_t>(w.term)].phase;
    const double shifted = phase + 45.0 * kDeg;
    // One addition and a degree conversion: rounding only.
    EXPECT_NEAR(got[0].d.axes[static_cast<std::size_t>(w.axis)].terms[static_cast<std::size_t>(w.term)].phase,
                shifted, kRoundoffTol);
    phase = got[0].d.axes[static_cast<std::size_t>(w.axis)].terms[static_cast<std::size_t>(w.term)].phase;
    EXPECT_TRUE(got[0] == want);  // nothing else moved
    EXPECT_TRUE(got[1] == base[1]);  // "calm" has no sinusoid to shift
  }
  // The torque family has its own count: its term 0 is tau_d's y term.
  const auto got = Apply(base, Param("P", Target::kPhaseShift, -180, 180, 0, Family::kTorque), -30.0);
  EXPECT_NEAR(got[0].tau_d.axes[1].terms[0].phase, 0.5 - 30.0 * kDeg, kRoundoffTol);
  EXPECT_TRUE(got[0].d == base[0].d);
}

TEST(MemberScenarios, InitialAttitudeOffsetIsInDegrees) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  const auto got = Apply(base, Param("q1", Target::kInitialAttitude, -5, 5, 1), 4.0);
  EXPECT_NEAR(got[0].initial.q[1], base[0].initial.q[1] + 4.0 * kDeg, kRoundoffTol);
  EXPECT_NEAR(got[1].initial.q[1], 4.0 * kDeg, kRoundoffTol);
  scenario::Scenario want = base[0];
  want.initial.q[1] = got[0].initial.q[1];
  EXPECT_TRUE(got[0] == want);
}

TEST(MemberScenarios, ReferenceTimeScaleFliesTheReferenceFaster) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  for (const double s : {0.8, 1.25}) {
    SCOPED_TRACE("s = " + std::to_string(s));
    const auto got = Apply(base, Param("ts", Target::kReferenceTimeScale, 0.5, 2), s);
    // p_m(t) = p_r(s t): p_m^(n)(t) = s^n p_r^(n)(s t). Bounds of the base signal scale the
    // closed-form tolerance (arguments up to ~6 rad, amplitudes <= 1.2, s^3 <= 2).
    const scenario::ReferenceBounds b = base[0].reference.Bounds();
    for (const double t : {0.0, 0.3, 1.1, 2.0, 7.7}) {
      const scenario::ReferenceSample m = got[0].reference.Sample(t);
      const scenario::ReferenceSample r = base[0].reference.Sample(s * t);
      for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(m.p[i], r.p[i], kClosedFormTol * (1.0 + b.p[0]));
        EXPECT_NEAR(m.v[i], s * r.v[i], kClosedFormTol * (1.0 + b.p[1]));
        EXPECT_NEAR(m.a[i], s * s * r.a[i], kClosedFormTol * (1.0 + b.p[2]));
        EXPECT_NEAR(m.j[i], s * s * s * r.j[i], kClosedFormTol * (1.0 + b.p[3]));
      }
      EXPECT_NEAR(m.psi, r.psi, kClosedFormTol);
      EXPECT_NEAR(m.psi_dot, s * r.psi_dot, kClosedFormTol);
      EXPECT_NEAR(m.psi_ddot, s * s * r.psi_ddot, kClosedFormTol);
    }
    // Nothing but the reference moved; a setpoint does not change.
    scenario::Scenario want = base[0];
    want.reference = got[0].reference;
    EXPECT_TRUE(got[0] == want);
    EXPECT_FALSE(got[0].reference == base[0].reference);
    EXPECT_TRUE(got[1] == base[1]);
  }
}

TEST(MemberScenarios, ScalesOfSeveralParametersCompose) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  UncertaintyClass u;
  u.parameters = {Param("m1", Target::kMassScale, 0.5, 2), Param("m2", Target::kMassScale, 0.5, 2),
                  Param("p0", Target::kInitialPosition, -1, 1, 0)};
  const auto got = MemberScenarios(base, u, Eigen::Vector3d(1.2, 0.5, 0.1));
  for (std::size_t j = 0; j < base.size(); ++j) {
    EXPECT_EQ(got[j].mass_scale, base[j].mass_scale * 1.2 * 0.5);
    EXPECT_EQ(got[j].initial.p[0], base[j].initial.p[0] + 0.1);
  }
}

TEST(MemberScenarios, NoiseStreamReseedsOnlyNoisyScenarios) {
  const std::vector<scenario::Scenario> base = BaseProblem().scenarios;
  ASSERT_FALSE(base[0].noise.enabled());
  ASSERT_TRUE(base[1].noise.enabled());
  UncertaintyClass u;
  u.parameters = {Param("m", Target::kMassScale, 0.5, 2)};
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(1);
  EXPECT_EQ(MemberScenarios(base, u, one, 0), base);
  const auto got = MemberScenarios(base, u, one, 77);
  EXPECT_EQ(got[0], base[0]);
  EXPECT_EQ(got[1].noise.seed, SplitSeed(77, 1));
  scenario::Scenario want = base[1];
  want.noise.seed = SplitSeed(77, 1);
  EXPECT_EQ(got[1], want);
}

TEST(MemberScenarios, NominalMemberLeavesTheScenariosAsWritten) {
  const problem::Problem p =
      problem::LoadProblemString(BaseProblemText() + FullUncertaintyText(), "full.yaml");
  ASSERT_TRUE(p.uncertainty.present);
  const Eigen::VectorXd x = p.uncertainty.NominalMember();
  EXPECT_EQ(MemberScenarios(p.scenarios, p.uncertainty, x), p.scenarios);
  // And a drawn member does not (every parameter has a continuous distribution).
  EXPECT_NE(MemberScenarios(p.scenarios, p.uncertainty, p.uncertainty.DrawMember(1, 0)),
            p.scenarios);
}

// ---------------------------------------------------------------------------------------------
// 4. Requirements and Margins.

cost::ScenarioOutcome Outcome(const std::string& name, const std::string& status, double t_end,
                              double rmse, double usage, double saturation) {
  cost::ScenarioOutcome o;
  o.scenario = name;
  o.metrics.status = status;
  o.metrics.sim_seconds = t_end;
  o.metrics.rmse_steady = rmse;
  o.metrics.rotor_usage_max = usage;
  o.metrics.saturation_fraction = saturation;
  return o;
}

std::vector<RequirementSpec> ThreeRequirements() {
  UncertaintyClass u;
  u.hard_goals = true;
  u.requirements = {{.metric = "rmse_steady", .max = 0.04}, {.metric = "rotor_usage_max", .max = 0.95}};
  cost::ObjectiveOptions goals;
  goals.goals = {{.metric = "torque_abs_max", .target = 2.0},  // soft: not a requirement
                 {.metric = "saturation_fraction", .target = 1e-6, .hard = true}};
  return Requirements(u, goals);
}

TEST(Requirements, CompletesThenHardGoalsThenTheClasssBounds) {
  const std::vector<RequirementSpec> r = ThreeRequirements();
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].name, "every run completes (the vehicle is not lost)");
  EXPECT_TRUE(r[0].metric.empty());
  EXPECT_EQ(r[0].metric, "");
  EXPECT_EQ(r[1].metric, "saturation_fraction");
  EXPECT_EQ(r[1].max, 1e-6);
  EXPECT_EQ(r[1].name, "hard goal saturation_fraction <= 1e-06");
  EXPECT_EQ(r[2].metric, "rmse_steady");
  EXPECT_EQ(r[2].max, 0.04);
  EXPECT_EQ(r[3].metric, "rotor_usage_max");
  // Without hard goals only the class's bounds follow "completes".
  UncertaintyClass u;
  u.hard_goals = false;
  u.requirements = {{.metric = "tilt_max_deg", .max = 30.0}};
  cost::ObjectiveOptions goals;
  goals.goals = {{.metric = "saturation_fraction", .target = 1e-6, .hard = true}};
  const auto r2 = Requirements(u, goals);
  ASSERT_EQ(r2.size(), 2u);
  EXPECT_EQ(r2[1].metric, "tilt_max_deg");
}

TEST(Margins, AreOneMinusTheWorstValueOverTheBound) {
  const auto req = ThreeRequirements();
  const std::vector<cost::ScenarioOutcome> runs = {Outcome("a", "ok", 2.0, 0.01, 0.5, 0.0),
                                                   Outcome("b", "ok", 2.0, 0.03, 0.7, 0.0),
                                                   Outcome("c", "ok", 2.0, 0.02, 0.9, 0.0)};
  const MemberOutcome m = Margins(req, runs, 2.0);
  ASSERT_EQ(m.margins.size(), 4u);
  EXPECT_EQ(m.margins[0], 1.0);
  EXPECT_DOUBLE_EQ(m.margins[1], 1.0);  // no saturated sample
  EXPECT_DOUBLE_EQ(m.margins[2], 1.0 - 0.03 / 0.04);
  EXPECT_DOUBLE_EQ(m.margins[3], 1.0 - 0.9 / 0.95);
  EXPECT_EQ(m.worst_requirement, 3);
  EXPECT_EQ(m.margin, m.margins[3]);
  EXPECT_TRUE(m.ok());
  ASSERT_EQ(m.scenarios.size(), 3u);
  EXPECT_EQ(m.scenarios[1].scenario, "b");

  // A bound violated in one scenario: negative margin, bound by that requirement.
  auto worse = runs;
  worse[0].metrics.rmse_steady = 0.05;
  worse[2].metrics.saturation_fraction = 2e-6;
  const MemberOutcome w = Margins(req, worse, 2.0);
  EXPECT_DOUBLE_EQ(w.margins[2], 1.0 - 0.05 / 0.04);
  EXPECT_DOUBLE_EQ(w.margins[1], 1.0 - 2e-6 / 1e-6);
  EXPECT_EQ(w.worst_requirement, 1);  // -1 < -0.25
  EXPECT_FALSE(w.ok());
}

TEST(Margins, AFailedRunIsTheSmallestMarginAndWorseTheEarlierItFails) {
  const auto req = ThreeRequirements();
  constexpr double kT = 2.0;
  // Scenario b fails at 0.6 s with absurd metrics; they are not graded.
  const std::vector<cost::ScenarioOutcome> runs = {Outcome("a", "ok", kT, 0.03, 0.9, 0.0),
                                                   Outcome("b", "tilt_limit", 0.6, 100.0, 50.0, 1.0),
                                                   Outcome("c", "ok", kT, 0.01, 0.5, 0.0)};
  const MemberOutcome m = Margins(req, runs, kT);
  const double completes = -cost::kFailurePenalty * (2.0 - 0.6 / kT);
  EXPECT_DOUBLE_EQ(m.margins[0], completes);
  EXPECT_DOUBLE_EQ(m.margins[2], 1.0 - 0.03 / 0.04);  // over a and c only
  EXPECT_DOUBLE_EQ(m.margins[3], 1.0 - 0.9 / 0.95);
  EXPECT_EQ(m.worst_requirement, 0);
  EXPECT_EQ(m.margin, completes);
  for (double v : m.margins) EXPECT_GE(v, m.margin);
  EXPECT_FALSE(m.ok());

  // Two failures: the earlier decides; a later failure alone is a larger (less bad) margin.
  auto two = runs;
  two[2] = Outcome("c", "non_finite", 0.2, 0.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(Margins(req, two, kT).margin, -cost::kFailurePenalty * (2.0 - 0.2 / kT));
  auto late = runs;
  late[1].metrics.sim_seconds = 1.8;
  EXPECT_GT(Margins(req, late, kT).margin, m.margin);
  EXPECT_LT(Margins(req, late, kT).margin, -cost::kFailurePenalty);

  // Every run failed: each metric's margin is the completion margin too.
  std::vector<cost::ScenarioOutcome> all = {Outcome("a", "position_error_limit", 1.0, 0, 0, 0),
                                            Outcome("b", "tilt_limit", 1.5, 0, 0, 0)};
  const MemberOutcome f = Margins(req, all, kT);
  for (double v : f.margins) EXPECT_DOUBLE_EQ(v, -cost::kFailurePenalty * (2.0 - 1.0 / kT));
}

// The floor: a completed run with an absurd metric (1e9 x its bound) is not worse than a run
// that failed at the very end (completes = -kFailurePenalty (2 - 1) = -kFailurePenalty).
TEST(Margins, AFailedRunIsNeverBetterThanAGradedViolation) {
  const auto req = ThreeRequirements();
  constexpr double kT = 2.0;
  const std::vector<cost::ScenarioOutcome> runs = {Outcome("a", "ok", kT, 0.04e9, 0.5, 0.0),
                                                   Outcome("b", "tilt_limit", kT, 0.0, 0.0, 0.0)};
  const MemberOutcome m = Margins(req, runs, kT);
  EXPECT_DOUBLE_EQ(m.margins[2], -cost::kFailurePenalty);  // floored, not 1 - 1e9
  EXPECT_LE(m.margins[0], m.margins[2]);
  EXPECT_EQ(m.worst_requirement, 0);  // the failure binds (the first of the ties)
}

TEST(Margins, AMissingMetricIsAViolationNotANaN) {
  const auto req = ThreeRequirements();
  // rmse_steady is NaN (no steady samples): the metric counts as kFailurePenalty, and its
  // margin 1 - 1e6 / 0.04 is floored at -kFailurePenalty (a failed run stays the worst).
  const std::vector<cost::ScenarioOutcome> runs = {
      Outcome("a", "ok", 2.0, std::numeric_limits<double>::quiet_NaN(), 0.5, 0.0)};
  const MemberOutcome m = Margins(req, runs, 2.0);
  EXPECT_TRUE(std::isfinite(m.margins[2]));
  EXPECT_DOUBLE_EQ(m.margins[2], -cost::kFailurePenalty);
  EXPECT_FALSE(m.ok());
  EXPECT_EQ(m.worst_requirement, 2);
}

// ---------------------------------------------------------------------------------------------
// 5. The `uncertainty:` section of problem files.

TEST(UncertaintySection, ReadsEveryKeyIntoParameters) {
  const problem::Problem p =
      problem::LoadProblemString(BaseProblemText() + FullUncertaintyText(), "full.yaml");
  const UncertaintyClass& u = p.uncertainty;
  ASSERT_TRUE(u.present);
  std::vector<std::string> names;
  for (const auto& q : u.parameters) names.push_back(q.name);
  const std::vector<std::string> want = {
      "plant.mass_scale", "plant.inertia_scale[0]", "plant.inertia_scale[2]", "plant.lift_scale",
      "plant.drag_scale", "plant.rotor_speed_scale",
      "force_disturbance.amplitude_scale", "force_disturbance.constant_scale",
      "force_disturbance.step_scale", "force_disturbance.frequency_scale",
      // one shift per sinusoid of the scenario with the most (gusty: 3), and per step (2)
      "force_disturbance.phase_deg[0]", "force_disturbance.phase_deg[1]",
      "force_disturbance.phase_deg[2]", "force_disturbance.step_time_shift[0]",
      "force_disturbance.step_time_shift[1]",
      "torque_disturbance.amplitude_scale", "torque_disturbance.phase_deg[0]",
      // a scalar range of a per-axis key applies to each axis; a fixed axis is left out
      "initial_state.p[0]", "initial_state.p[1]", "initial_state.p[2]",
      "initial_state.q_deg[0]", "initial_state.q_deg[1]",
      "initial_state.q_dot[0]", "initial_state.q_dot[1]", "initial_state.q_dot[2]",
      "reference.time_scale"};
  EXPECT_EQ(names, want);
  auto find = [&](const std::string& n) -> const UncertainParameter& {
    return *std::find_if(u.parameters.begin(), u.parameters.end(),
                         [&](const auto& q) { return q.name == n; });
  };
  EXPECT_EQ(find("plant.inertia_scale[2]").index, 2);
  EXPECT_EQ(find("plant.inertia_scale[2]").min, 0.9);
  EXPECT_EQ(find("plant.inertia_scale[2]").target, Target::kInertiaScale);
  EXPECT_EQ(find("plant.lift_scale").distribution, Distribution::kNormal);
  EXPECT_EQ(find("plant.lift_scale").sd, 0.05);
  EXPECT_EQ(find("force_disturbance.phase_deg[1]").index, 1);
  EXPECT_EQ(find("force_disturbance.phase_deg[1]").family, Family::kForce);
  EXPECT_EQ(find("force_disturbance.phase_deg[1]").max, 360.0);
  EXPECT_EQ(find("torque_disturbance.phase_deg[0]").family, Family::kTorque);
  EXPECT_EQ(find("torque_disturbance.phase_deg[0]").sd, 30.0);
  EXPECT_EQ(find("initial_state.q_deg[1]").unit, "deg");
  EXPECT_EQ(find("initial_state.q_deg[1]").min, -3.0);  // in degrees, as written
  EXPECT_EQ(find("initial_state.q_dot[2]").max, 0.3);
  EXPECT_EQ(find("reference.time_scale").target, Target::kReferenceTimeScale);
  EXPECT_TRUE(u.vary_noise_seeds);
  EXPECT_FALSE(u.hard_goals);
  ASSERT_EQ(u.requirements.size(), 2u);
  EXPECT_EQ(u.requirements[1].metric, "rotor_usage_max");
  EXPECT_EQ(u.requirements[1].max, 0.95);
  EXPECT_EQ(u.stress.starts, 2);
  EXPECT_EQ(u.stress.seed, 9u);
  ASSERT_EQ(u.stress.stages.size(), 2u);
  EXPECT_EQ(u.stress.stages[1].algorithm, "LN_BOBYQA");
  EXPECT_EQ(u.stress.stages[1].evaluations, 20);
  EXPECT_EQ(u.guarantee.epsilon, 0.1);
  EXPECT_EQ(u.guarantee.beta, 0.001);
  EXPECT_EQ(u.guarantee.violations, 1);
  EXPECT_EQ(u.guarantee.seed, 5u);
  // A problem without the section has none.
  EXPECT_FALSE(BaseProblem().uncertainty.present);
}

TEST(UncertaintySection, RoundTripsThroughSave) {
  for (const std::string& section :
       {FullUncertaintyText(),
        std::string("uncertainty:\n  plant:\n    inertia_scale: {min: 0.5, max: 1.5}\n"
                    "  initial_state:\n    p: {min: [-1, -2, 0], max: [1, 2, 0], distribution: normal, "
                    "mean: [0, 0.5, 0], sd: [0.1, 0.2, 1]}\n")}) {
    const problem::Problem a = problem::LoadProblemString(BaseProblemText() + section, "a.yaml");
    ASSERT_TRUE(a.uncertainty.present);
    const std::string saved = problem::SaveProblemString(a);
    const problem::Problem b = problem::LoadProblemString(saved, "b.yaml");
    EXPECT_TRUE(a.uncertainty == b.uncertainty) << saved;
    EXPECT_TRUE(a == b);
    EXPECT_EQ(saved, problem::SaveProblemString(b));
  }
  // A member written out as a scenario (plant scales and all) round-trips too.
  problem::Problem m = BaseProblem();
  m.scenarios[0].inertia_scale = Eigen::Vector3d(0.7, 1.1, 1.3);
  m.scenarios[0].lift_scale = 0.9;
  m.scenarios[0].drag_scale = 1.05;
  m.scenarios[0].rotor_speed_scale = 0.97;
  m.scenarios[1].mass_scale = 1.2;
  const problem::Problem back = problem::LoadProblemString(problem::SaveProblemString(m));
  EXPECT_TRUE(back == m);
  EXPECT_EQ(back.scenarios[0].rotor_speed_scale, 0.97);
}

/// 1-based line of the first line of `text` that contains `needle`.
int LineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return -1;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

struct BadCase {
  std::string what;
  std::string from, to;       ///< Edit of the full uncertainty section.
  std::string key_path;       ///< Of the error.
  std::string line_of;        ///< Text on the line the error must name (after the edit).
  std::string message_part;   ///< Part of its message.
};

TEST(UncertaintySection, BadEntriesNameTheFileLineAndKey) {
  const std::vector<BadCase> cases = {
      {"min above max", "mass_scale: {min: 0.8, max: 1.2}", "mass_scale: {min: 1.2, max: 0.8}",
       "uncertainty.plant.mass_scale.min", "mass_scale: {min: 1.2", "min <= max"},
      {"zero-width range", "mass_scale: {min: 0.8, max: 1.2}", "mass_scale: {min: 1.1, max: 1.1}",
       "uncertainty.plant.mass_scale.max", "mass_scale: {min: 1.1", "zero-width"},
      {"scale not positive", "drag_scale: {min: 0.5, max: 1.5}", "drag_scale: {min: 0, max: 1.5}",
       "uncertainty.plant.drag_scale.min", "drag_scale: {min: 0,", "scale > 0"},
      {"unknown key", "    drag_scale:", "    drag_scal:", "uncertainty.plant.drag_scal",
       "drag_scal:", "did you mean 'drag_scale'"},
      {"unknown top key", "  noise_seeds: vary", "  noise_seed: vary", "uncertainty.noise_seed",
       "noise_seed:", "unknown key"},
      {"normal without sd", "mass_scale: {min: 0.8, max: 1.2}",
       "mass_scale: {min: 0.8, max: 1.2, distribution: normal, mean: 1}",
       "uncertainty.plant.mass_scale", "distribution: normal, mean: 1}", "needs mean and sd"},
      {"unknown distribution", "drag_scale: {min: 0.5, max: 1.5}",
       "drag_scale: {min: 0.5, max: 1.5, distribution: beta}",
       "uncertainty.plant.drag_scale.distribution", "distribution: beta", "'uniform' or 'normal'"},
      {"unknown requirement metric", "{metric: rmse_steady, max: 0.05}",
       "{metric: rmse_stedy, max: 0.05}", "uncertainty.requirements[0].metric", "rmse_stedy",
       "unknown metric 'rmse_stedy'"},
      {"requirement bound not positive", "{metric: rotor_usage_max, max: 0.95}",
       "{metric: rotor_usage_max, max: -1}", "uncertainty.requirements[1].max",
       "rotor_usage_max, max: -1", "bound > 0"},
      {"epsilon above 1", "epsilon: 0.1,", "epsilon: 1.5,", "uncertainty.guarantee.epsilon",
       "epsilon: 1.5", "0 < epsilon < 1"},
      {"epsilon zero", "epsilon: 0.1,", "epsilon: 0,", "uncertainty.guarantee.epsilon",
       "epsilon: 0,", "0 < epsilon < 1"},
      {"beta of 1", "beta: 0.001,", "beta: 1,", "uncertainty.guarantee.beta", "beta: 1,",
       "0 < beta < 1"},
      {"negative violations", "violations: 1,", "violations: -1,",
       "uncertainty.guarantee.violations", "violations: -1", "allowed violations"},
      {"ceres stage", "{algorithm: LN_BOBYQA, evaluations: 20}",
       "{algorithm: ceres, evaluations: 20}", "uncertainty.stress.stages[1].algorithm",
       "algorithm: ceres", "not ceres"},
      {"unknown algorithm", "{algorithm: GN_CRS2_LM, evaluations: 30}",
       "{algorithm: GN_CRS3, evaluations: 30}", "uncertainty.stress.stages[0].algorithm",
       "GN_CRS3", "NLopt algorithm"},
      {"no starts", "    starts: 2", "    starts: 0", "uncertainty.stress.starts", "starts: 0",
       "1 to 64 starts"},
  };
  const std::string good = FullUncertaintyText();
  for (const BadCase& c : cases) {
    SCOPED_TRACE(c.what);
    std::string section = good;
    const std::size_t at = section.find(c.from);
    ASSERT_NE(at, std::string::npos) << c.from;
    section.replace(at, c.from.size(), c.to);
    const std::string text = BaseProblemText() + section;
    const int line = LineOf(text, c.line_of);
    ASSERT_GT(line, 0) << c.line_of;
    try {
      (void)problem::LoadProblemString(text, "bad.yaml");
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      const std::string what = e.what();
      const auto it = std::find_if(e.errors().begin(), e.errors().end(),
                                   [&](const ValidationError& v) { return v.key_path == c.key_path; });
      ASSERT_NE(it, e.errors().end()) << "no error at " << c.key_path << ":\n" << what;
      EXPECT_EQ(it->file, "bad.yaml");
      EXPECT_EQ(it->line, line) << it->ToString();
      EXPECT_NE(it->message.find(c.message_part), std::string::npos) << it->ToString();
      EXPECT_NE(what.find("bad.yaml:" + std::to_string(line) + ":"), std::string::npos) << what;
      EXPECT_NE(what.find(c.key_path), std::string::npos) << what;
      EXPECT_EQ(e.errors().size(), 1u) << what;  // one defect, one error
    }
  }
}

TEST(UncertaintySection, ShiftsNeedSomethingToShiftAndAClassNeedsAParameter) {
  // Only the "calm" scenario: no sinusoid, no step.
  std::string calm = BaseProblemText();
  calm.erase(calm.find("  - name: gusty"), calm.find("  - name: calm") - calm.find("  - name: gusty"));
  ASSERT_NO_THROW((void)problem::LoadProblemString(calm));
  struct Case {
    std::string section, key_path, message_part;
  };
  for (const Case& c :
       {Case{"uncertainty:\n  force_disturbance:\n    phase_deg: {min: 0, max: 360}\n",
             "uncertainty.force_disturbance.phase_deg", "has a sinusoid to shift"},
        Case{"uncertainty:\n  torque_disturbance:\n    step_time_shift: {min: -1, max: 1}\n",
             "uncertainty.torque_disturbance.step_time_shift", "has a step to shift"},
        Case{"uncertainty:\n  noise_seeds: fixed\n", "uncertainty", "at least one uncertain parameter"}}) {
    SCOPED_TRACE(c.section);
    const std::string text = calm + c.section;
    try {
      (void)problem::LoadProblemString(text, "calm.yaml");
      ADD_FAILURE() << "no InputError";
    } catch (const InputError& e) {
      ASSERT_FALSE(e.errors().empty());
      const ValidationError& v = e.errors().front();
      EXPECT_EQ(v.key_path, c.key_path) << e.what();
      EXPECT_NE(v.message.find(c.message_part), std::string::npos) << e.what();
      EXPECT_EQ(v.file, "calm.yaml");
      const int line = LineOf(text, c.key_path == "uncertainty"
                                        ? "noise_seeds"
                                        : c.key_path.substr(c.key_path.rfind('.') + 1) + ":");
      EXPECT_EQ(v.line, line) << e.what();
      EXPECT_NE(std::string(e.what()).find("calm.yaml:" + std::to_string(v.line) + ":"),
                std::string::npos);
    }
  }
}

TEST(PlantAirframe, AppliesEveryScale) {
  model::Airframe a;
  a.m = 1.5;
  a.J = Eigen::Vector3d(0.03, 0.04, 0.05);
  a.b = 6e-6;
  a.c = 3e-7;
  a.w_max = 1100;
  scenario::Scenario s;
  EXPECT_TRUE(s.PlantIsModel());
  EXPECT_EQ(scenario::PlantAirframe(a, s), a);
  s.mass_scale = 1.2;
  s.inertia_scale = Eigen::Vector3d(0.5, 1.0, 2.0);
  s.lift_scale = 0.9;
  s.drag_scale = 1.1;
  s.rotor_speed_scale = 0.8;
  EXPECT_FALSE(s.PlantIsModel());
  const model::Airframe p = scenario::PlantAirframe(a, s);
  EXPECT_EQ(p.m, 1.5 * 1.2);
  EXPECT_EQ(p.J, Eigen::Vector3d(0.03 * 0.5, 0.04, 0.05 * 2.0));
  EXPECT_EQ(p.b, 6e-6 * 0.9);
  EXPECT_EQ(p.c, 3e-7 * 1.1);
  EXPECT_EQ(p.w_max, 1100 * 0.8);
  EXPECT_EQ(p.g, a.g);
  EXPECT_EQ(p.l, a.l);
}

}  // namespace
}  // namespace quadtune::assure
