// quadtune stress and quadtune guarantee as use cases (src/app) on short hover problems:
// planted classes whose violating members are known in closed form (or bracketed by
// physics), the same results for 1 and 2 threads, bit-identical replay of the worst member
// from its problem file, and the falsifier against random sampling on a narrow failure region.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/guarantee.h"
#include "app/member.h"
#include "app/stress.h"
#include "assure/uncertainty.h"
#include "common/errors.h"
#include "cost/objective.h"
#include "problem/problem.h"

namespace quadtune::app {
namespace {

using nlohmann::json;

// A 1.5 kg quad (the PX4 iris numbers of problems/quad_450.yaml) holding a setpoint for 1.5 s,
// RK4 at 2 ms: a run takes a few milliseconds. `extra_scenarios` and `uncertainty` are
// appended verbatim.
std::string HoverText(const std::string& force_constant, const std::string& extra_scenarios,
                      const std::string& uncertainty) {
  return R"(schema_version: 1
name: hover_app
description: "short hover for the assurance tests"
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
  duration: 1.5
  integrator: rk4
  step: 0.002
  sample_period: 0.01
  position_error_limit: 20
metrics:
  steady_state_from: 1
output:
  trace_period: 0.05
scenarios:
  - name: hover
    reference: {type: setpoint, position: [0, 0, 1], yaw: 0}
    initial_state: {p: [0, 0, 1], p_dot: [0, 0, 0], q: [0, 0, 0], q_dot: [0, 0, 0]}
    force_disturbance: {constant: )" +
         force_constant + R"(}
    torque_disturbance: {}
)" + extra_scenarios + uncertainty;
}

/// A second scenario with every kind of signal the class can act on: a circle, sinusoids and
/// a gust in both families, measurement noise, an initial offset.
const char* kCircleScenario = R"(  - name: circle
    reference: {type: circle, center: [0, 0, 1], radius: 0.3, omega: 2, yaw: 0}
    initial_state: {p: [0.25, 0, 1], p_dot: [0, 0.5, 0], q_deg: [1, -2, 0], q_dot: [0, 0, 0]}
    force_disturbance:
      constant: [0.2, 0, 0]
      sinusoids:
        - {axis: x, amplitude: 0.3, omega: 3}
        - {axis: y, amplitude: 0.2, omega: 5, phase: 0.4}
      steps:
        - {time: 0.7, rise_time: 0.1, value: [0.5, -0.3, 0]}
    torque_disturbance:
      constant_rad_s2: [0.3, -0.2, 0]
      sinusoids:
        - {axis: x, amplitude_rad_s2: 0.5, omega: 7}
    noise: {q_variance_rad2: 1.0e-6, q_dot_variance_rad2_s2: 1.0e-5, seed: 11}
)";

problem::Problem Load(const std::string& text) {
  return problem::LoadProblemString(text, "assurance_test.yaml");
}

double MetricOver(const assure::MemberOutcome& m, const std::string& metric) {
  double v = 0.0;
  for (const auto& s : m.scenarios) v = std::max(v, cost::GoalMetricValue(s.metrics, metric));
  return v;
}

/// The JSON of a run without the fields that measure time or the machine.
json Untimed(const std::string& text) {
  json j = json::parse(text);
  j.erase("wall_seconds");
  j.erase("threads");
  return j;
}

// ---------------------------------------------------------------------------------------------
// 6. Planted classes.

// The rotor speed limit enters neither the plant's dynamics nor the controller (the plant
// applies the commanded thrust and torques; w_max is used only by the metrics): every member of
// a rotor_speed_scale class flies the same trajectory, and its rotor_usage_max =
// w_i^2 / (s w_max)^2 is the nominal usage u0 divided by s^2. With the bound at u0, a member
// violates exactly when s < 1.

/// Members this close to the threshold s = 1 are not classified (u0 / s^2 against u0 is then
/// a matter of rounding, ~1e-16); with 21 uniform draws on a width of 0.4 the chance that one
/// lands there is ~1e-7.
constexpr double kThresholdBand = 1e-9;
/// Relative headroom of the bound of the class that must pass: far above the rounding of
/// w^2 / (s w_max)^2 (~1e-15 relative), far below the spread u0/0.64 .. u0/1.44 of the class.
constexpr double kPassSlack = 1e-6;
/// 1 - u0 / (s^2 u0) against the margin computed from w^2 / (s w_max)^2: a few roundings of
/// numbers of size ~1 (~1e-16 each); 1e-12 is far above them and far below any wrong power of s.
constexpr double kUsageMarginTol = 1e-12;

problem::Problem RotorSpeedClass() {
  problem::Problem p = Load(HoverText("[0.5, 0, -1]", "",
                                      R"(uncertainty:
  plant:
    rotor_speed_scale: {min: 0.8, max: 1.2}
  hard_goals: false
  requirements:
    - {metric: rotor_usage_max, max: 1}
    - {metric: thrust_max, max: 1000}
  guarantee: {epsilon: 0.2, beta: 0.01, violations: 0, seed: 3}
)"));
  return p;
}

TEST(GuaranteePlanted, RotorSpeedClassViolatesExactlyBelowTheThreshold) {
  problem::Problem p = RotorSpeedClass();
  const auto reqs = RequirementsOf(p);
  ASSERT_EQ(reqs.size(), 3u);
  const assure::MemberOutcome nominal =
      EvaluateMember(p, reqs, p.uncertainty.NominalMember(), 0, false);
  ASSERT_EQ(nominal.margins[0], 1.0) << "the nominal hover must complete";
  const double u0 = MetricOver(nominal, "rotor_usage_max");
  // A hover needs w^2 = m (g + 1) / (4 b) = 0.57 w_max^2 per rotor against the 1 m/s^2 push.
  ASSERT_GT(u0, 0.3);
  ASSERT_LT(u0, 1.0);

  // Threshold at s = 1: a share (1 - 0.8) / 0.4 = 1/2 of the class violates.
  p.uncertainty.requirements[0].max = u0;
  GuaranteeInput in;
  in.problem = p;
  in.threads = 2;
  const GuaranteeResult r = RunGuarantee(in);
  const long long n = assure::ScenarioSampleSize(0.2, 0.01, 0);
  EXPECT_EQ(n, static_cast<long long>(std::ceil(std::log(0.01) / std::log(0.8))));
  ASSERT_EQ(r.n, n);
  ASSERT_EQ(r.members.size(), static_cast<std::size_t>(n));
  std::vector<long long> predicted;
  for (const GuaranteeMember& m : r.members) {
    SCOPED_TRACE("member " + std::to_string(m.index));
    // The member is draw (seed, index) of the class.
    ASSERT_EQ(m.x, p.uncertainty.DrawMember(3, static_cast<std::uint64_t>(m.index)));
    const double s = m.x[0];
    // The trajectory is the nominal one: the thrust margin is the nominal's, bit for bit.
    EXPECT_EQ(m.margins[2], nominal.margins[2]);
    EXPECT_EQ(m.margins[0], 1.0);
    ASSERT_GT(std::abs(s - 1.0), kThresholdBand);
    if (s < 1.0) predicted.push_back(m.index);
    EXPECT_EQ(m.margin <= 0.0, s < 1.0) << "s = " << s << ", margin " << m.margin;
    // The margin itself: 1 - u0 / (s^2 u0) = 1 - 1/s^2, up to the rounding of the usage.
    EXPECT_NEAR(m.margins[1], 1.0 - 1.0 / (s * s), kUsageMarginTol);
    if (m.margin <= 0.0) {
      EXPECT_EQ(m.binding, 1);
    }
  }
  ASSERT_FALSE(predicted.empty());  // 21 draws of a fair coin: all heads has p = 5e-7
  EXPECT_EQ(r.violating, predicted);
  EXPECT_FALSE(r.holds);
  EXPECT_NE(r.statement.find("NOT ESTABLISHED"), std::string::npos) << r.statement;
  const json j = json::parse(GuaranteeJson(r));
  EXPECT_EQ(j["holds"], false);
  EXPECT_EQ(j["n"], n);
  EXPECT_EQ(j["violating"].get<std::vector<long long>>(), predicted);
  // The smallest margin is the smallest s.
  long long smallest = 0;
  for (const auto& m : r.members) {
    if (m.x[0] < r.members[static_cast<std::size_t>(smallest)].x[0]) smallest = m.index;
  }
  EXPECT_EQ(r.worst, smallest);

  // Allowing as many violations as there are: the same members, N for that k, and it holds
  // only if the count fits.
  GuaranteeInput k = in;
  k.violations = 2;
  const GuaranteeResult rk = RunGuarantee(k);
  EXPECT_EQ(rk.n, assure::ScenarioSampleSize(0.2, 0.01, 2));
  long long below = 0;
  for (const auto& m : rk.members) below += m.x[0] < 1.0;
  EXPECT_EQ(static_cast<long long>(rk.violating.size()), below);
  EXPECT_EQ(rk.holds, below <= 2);
}

TEST(GuaranteePlanted, RotorSpeedClassWithTheBoundAboveItsWorstMemberHolds) {
  problem::Problem p = RotorSpeedClass();
  const auto reqs = RequirementsOf(p);
  const double u0 =
      MetricOver(EvaluateMember(p, reqs, p.uncertainty.NominalMember(), 0, false), "rotor_usage_max");
  // The worst member (s -> 0.8) uses u0 / 0.64.
  p.uncertainty.requirements[0].max = u0 / (0.8 * 0.8) * (1.0 + kPassSlack);
  GuaranteeInput in;
  in.problem = p;
  in.threads = 2;
  const GuaranteeResult r = RunGuarantee(in);
  EXPECT_EQ(r.n, assure::ScenarioSampleSize(0.2, 0.01, 0));
  EXPECT_TRUE(r.violating.empty());
  EXPECT_TRUE(r.holds) << r.statement;
  for (const auto& m : r.members) EXPECT_GT(m.margin, 0.0) << "member " << m.index;
  EXPECT_EQ(r.statement.rfind("with confidence 0.99", 0), 0u) << r.statement;
  EXPECT_EQ(json::parse(GuaranteeJson(r))["holds"], true);
}

// A heavier plant than the controller's model: at a hover the plant needs F = s m g (plus
// whatever accelerates it). Over the run, the mean of F / (s m) - g is v_z(T) / T, so a run
// that ends near rest (the loop holds the setpoint) has thrust_max >= s m g (1 - |v_z(T)| / (g T)),
// above 1.2 m g for every s >= 1.3 unless it ends falling at > 1 m/s. A lighter plant never needs
// more than the model's weight, which the controller commands at t = 0.
/// Share of s m g the v_z(T) term may take off that bound: a run ending at 0.15 m/s downward
/// (1% of g T) would still pass; the loop ends near rest, far inside it.
constexpr double kFinalVelocityAllowance = 0.01;

TEST(GuaranteePlanted, MassScaleClassesAboveAndBelowAThrustBound) {
  constexpr double kMass = 1.5, kG = 9.81;
  const std::string section = R"(uncertainty:
  plant:
    mass_scale: {min: MIN, max: MAX}
  hard_goals: false
  requirements:
    - {metric: thrust_max, max: BOUND}
  guarantee: {epsilon: 0.2, beta: 0.01, violations: 0, seed: 1}
)";
  auto with = [&](const std::string& min, const std::string& max) {
    std::string s = section;
    s.replace(s.find("MIN"), 3, min);
    s.replace(s.find("MAX"), 3, max);
    char bound[32];
    std::snprintf(bound, sizeof bound, "%.17g", 1.2 * kMass * kG);
    s.replace(s.find("BOUND"), 5, bound);
    return Load(HoverText("[0, 0, 0]", "", s));
  };
  GuaranteeInput heavy;
  heavy.problem = with("1.3", "1.5");
  heavy.threads = 2;
  const GuaranteeResult h = RunGuarantee(heavy);
  EXPECT_FALSE(h.holds);
  EXPECT_EQ(static_cast<long long>(h.violating.size()), h.n);  // every member
  for (const auto& m : h.members) {
    EXPECT_EQ(m.margins[0], 1.0) << "member " << m.index << " must complete";
    EXPECT_EQ(m.binding, 1);
    // thrust_max >= s m g (to within the v_z(T) term): margin <= 1 - s / 1.2 (the bound is
    // 1.2 m g).
    EXPECT_LE(m.margins[1], 1.0 - m.x[0] * (1.0 - kFinalVelocityAllowance) / 1.2)
        << "member " << m.index;
  }
  GuaranteeInput light;
  light.problem = with("0.6", "0.8");
  light.threads = 2;
  const GuaranteeResult l = RunGuarantee(light);
  EXPECT_TRUE(l.holds) << l.statement;
  EXPECT_TRUE(l.violating.empty());
}

// ---------------------------------------------------------------------------------------------
// 7. Determinism over thread counts.

const char* kDeterminismClass = R"(uncertainty:
  plant:
    mass_scale: {min: 0.8, max: 1.3}
  force_disturbance:
    constant_scale: {min: 0, max: 2}
    phase_deg: {min: 0, max: 360}
  initial_state:
    q_deg: {min: [-3, -3, 0], max: [3, 3, 0]}
  reference:
    time_scale: {min: 0.8, max: 1.2}
  noise_seeds: vary
  hard_goals: false
  requirements:
    - {metric: rmse_steady, max: 0.02}
    - {metric: rotor_usage_max, max: 0.95}
  stress:
    starts: 2
    seed: 5
  guarantee: {epsilon: 0.2, beta: 0.01, violations: 0, seed: 4}
)";

TEST(AssuranceDeterminism, GuaranteeIsTheSameForOneAndTwoThreads) {
  const problem::Problem p = Load(HoverText("[0.5, 0, -1]", kCircleScenario, kDeterminismClass));
  GuaranteeInput in;
  in.problem = p;
  in.threads = 1;
  const GuaranteeResult a = RunGuarantee(in);
  in.threads = 2;
  const GuaranteeResult b = RunGuarantee(in);
  EXPECT_EQ(a.threads, 1);
  EXPECT_EQ(b.threads, 2);
  EXPECT_EQ(Untimed(GuaranteeJson(a)), Untimed(GuaranteeJson(b)));
  // The noise of each member is its own (noise_seeds: vary), and not zero.
  ASSERT_GE(a.members.size(), 2u);
  EXPECT_NE(a.members[0].noise_stream, 0u);
  EXPECT_NE(a.members[0].noise_stream, a.members[1].noise_stream);
  // A different seed draws other members.
  in.seed = 99;
  EXPECT_NE(RunGuarantee(in).members[0].x, a.members[0].x);
}

TEST(AssuranceDeterminism, StressIsTheSameForOneAndTwoThreads) {
  const problem::Problem p = Load(HoverText("[0.5, 0, -1]", kCircleScenario, kDeterminismClass));
  StressInput in;
  in.problem = p;
  in.budget = 24;
  in.threads = 1;
  const StressResult a = RunStress(in, nullptr, nullptr, nullptr);
  in.threads = 2;
  const StressResult b = RunStress(in, nullptr, nullptr, nullptr);
  EXPECT_LE(a.summary.evaluations, 24);
  EXPECT_GT(a.summary.evaluations, 10);
  EXPECT_EQ(a.summary.starts.size(), 2u);
  EXPECT_EQ(Untimed(StressJson(a)), Untimed(StressJson(b)));
  EXPECT_EQ(a.worst_x, b.worst_x);
}

// ---------------------------------------------------------------------------------------------
// 8. Replay of the worst member from its problem file.

void ExpectSameMetrics(const cost::Metrics& a, const cost::Metrics& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.sim_seconds, b.sim_seconds);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.steady_samples, b.steady_samples);
  EXPECT_EQ(a.rmse_steady, b.rmse_steady);
  EXPECT_EQ(a.rmse_steady_axis, b.rmse_steady_axis);
  EXPECT_EQ(a.err_max_steady, b.err_max_steady);
  EXPECT_EQ(a.thrust_max, b.thrust_max);
  EXPECT_EQ(a.thrust_min, b.thrust_min);
  EXPECT_EQ(a.torque_abs_max, b.torque_abs_max);
  EXPECT_EQ(a.tilt_max_deg, b.tilt_max_deg);
  EXPECT_EQ(a.rotor_usage_max, b.rotor_usage_max);
  EXPECT_EQ(a.rotor_usage_min, b.rotor_usage_min);
  EXPECT_EQ(a.saturation_fraction, b.saturation_fraction);
  EXPECT_EQ(a.settling_time_attitude, b.settling_time_attitude);
}

const char* kReplayClass = R"(uncertainty:
  plant:
    mass_scale: {min: 0.8, max: 1.3}
    inertia_scale: {min: [0.7, 0.7, 0.7], max: [1.3, 1.3, 1.3]}
    lift_scale: {min: 0.9, max: 1.1}
    rotor_speed_scale: {min: 0.9, max: 1.1}
  force_disturbance:
    amplitude_scale: {min: 0, max: 2}
    frequency_scale: {min: 0.8, max: 1.2}
    phase_deg: {min: 0, max: 360}
    step_time_shift: {min: -0.3, max: 0.3}
  torque_disturbance:
    constant_scale: {min: 0, max: 2}
    phase_deg: {min: -45, max: 45}
  initial_state:
    p_dot: {min: -0.2, max: 0.2}
    q_deg: {min: [-3, -3, -3], max: [3, 3, 3]}
  reference:
    time_scale: {min: 0.8, max: 1.2}
  noise_seeds: vary
  hard_goals: false
  requirements:
    - {metric: rmse_steady, max: 0.02}
    - {metric: rotor_usage_max, max: 0.95}
  guarantee: {epsilon: 0.5, beta: 0.01, violations: 0, seed: 2}
)";

TEST(AssuranceReplay, WorstMemberOfStressReplaysBitForBitFromItsProblemFile) {
  const problem::Problem p = Load(HoverText("[0.5, 0, -1]", kCircleScenario, kReplayClass));
  StressInput in;
  in.problem = p;
  in.budget = 20;
  in.threads = 2;
  const StressResult r = RunStress(in, nullptr, nullptr, nullptr);
  // The re-run of the worst member is the search's evaluation of it.
  EXPECT_EQ(r.worst.margin, r.summary.best_cost);
  ASSERT_EQ(r.worst.scenarios.size(), 2u);
  // Away from the nominal member in every direction that matters to the replay.
  EXPECT_NE(r.worst_x, r.nominal_x);

  const std::string saved = problem::SaveProblemString(r.worst_problem);
  const problem::Problem back = problem::LoadProblemString(saved, "worst.yaml");
  EXPECT_TRUE(back == r.worst_problem);
  EXPECT_FALSE(back.uncertainty.present);
  const std::vector<TracedRun> runs = RunWithTraces(back);
  ASSERT_EQ(runs.size(), 2u);
  const assure::MemberOutcome again = EvaluateMember(p, RequirementsOf(p), r.worst_x, 0, false);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].scenario, r.worst.scenarios[i].scenario);
    ExpectSameMetrics(runs[i].metrics.metrics, r.worst.scenarios[i].metrics,
                      "replayed " + runs[i].scenario);
    ExpectSameMetrics(again.scenarios[i].metrics, r.worst.scenarios[i].metrics,
                      "re-evaluated " + runs[i].scenario);
    EXPECT_FALSE(runs[i].trace_csv.empty());
  }
}

TEST(AssuranceReplay, GuaranteeMemberReplaysItsMarginsFromItsProblemFile) {
  const problem::Problem p = Load(HoverText("[0.5, 0, -1]", kCircleScenario, kReplayClass));
  GuaranteeInput in;
  in.problem = p;
  in.threads = 2;
  const GuaranteeResult r = RunGuarantee(in);
  ASSERT_GE(r.members.size(), 2u);
  for (const GuaranteeMember& m : {r.members.front(), r.members.back()}) {
    SCOPED_TRACE("member " + std::to_string(m.index));
    const problem::Problem back = problem::LoadProblemString(
        problem::SaveProblemString(GuaranteeMemberProblem(p, m)), "member.yaml");
    std::vector<cost::ScenarioOutcome> outcomes;
    for (const TracedRun& t : RunWithTraces(back)) {
      outcomes.push_back({.scenario = t.scenario, .metrics = t.metrics.metrics, .residuals = {}});
    }
    const assure::MemberOutcome o =
        assure::Margins(r.requirements, outcomes, back.simulation.duration);
    EXPECT_EQ(o.margins, m.margins);
    EXPECT_EQ(o.margin, m.margin);
  }
}

// ---------------------------------------------------------------------------------------------
// 9. The falsifier against random sampling on a narrow failure region.

// Three parameters; the thrust a hover needs is s m (g + c D) with s the mass scale and c the
// scale of a downward push D, so thrust_max grows with both and is largest in the corner
// (s, c) = (max, max); the inertia scale does not matter to a level hover. The bound is set
// just below the corner's thrust_max, so that only a small corner of the box violates it
// (about 1% of the box at 0.95: a random search of 40 members misses it most of the time).
constexpr double kCornerFraction = 0.95;   ///< Bound = this x the corner's thrust_max.
constexpr int kBudget = 40;                ///< Evaluations per search (stress and random).
constexpr int kSeeds = 5;

TEST(StressVersusRandom, FindsANarrowCornerAtLeastAsOftenAsRandomSampling) {
  problem::Problem p = Load(HoverText("[0, 0, -3]", "", R"(uncertainty:
  plant:
    mass_scale: {min: 0.8, max: 1.2}
    inertia_scale: {min: 0.7, max: 1.3}
  force_disturbance:
    constant_scale: {min: 0, max: 2}
  hard_goals: false
  requirements:
    - {metric: thrust_max, max: 1000}
)"));
  const auto probe = RequirementsOf(p);
  const Eigen::Vector3d corner(1.2, 1.0, 2.0);
  const double t_corner = MetricOver(EvaluateMember(p, probe, corner, 0, false), "thrust_max");
  const double t_nominal =
      MetricOver(EvaluateMember(p, probe, p.uncertainty.NominalMember(), 0, false), "thrust_max");
  // The premise: the corner needs more thrust than the nominal member.
  ASSERT_GT(t_corner, 1.2 * t_nominal);
  p.uncertainty.requirements[0].max = kCornerFraction * t_corner;
  const auto reqs = RequirementsOf(p);

  int stress_found = 0, random_found = 0, random_members = 0, random_violating = 0;
  std::string log;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    StressInput in;
    in.problem = p;
    in.budget = kBudget;
    in.seed = static_cast<std::uint64_t>(seed);
    in.threads = 2;
    const StressResult s = RunStress(in, nullptr, nullptr, nullptr);
    const bool stress_hit = s.violated();
    double random_worst = 1.0;
    for (int i = 0; i < kBudget; ++i) {
      const Eigen::VectorXd x = p.uncertainty.DrawMember(static_cast<std::uint64_t>(seed),
                                                         static_cast<std::uint64_t>(i));
      const double margin = EvaluateMember(p, reqs, x, 0, false).margin;
      random_worst = std::min(random_worst, margin);
      ++random_members;
      random_violating += margin <= 0.0;
    }
    const bool random_hit = random_worst <= 0.0;
    stress_found += stress_hit;
    random_found += random_hit;
    log += "seed " + std::to_string(seed) + ": stress worst margin " +
           std::to_string(s.worst.margin) + " (" + std::to_string(s.summary.evaluations) +
           " evaluations), random worst margin " + std::to_string(random_worst) + "\n";
  }
  const std::string summary = "stress found a violation for " + std::to_string(stress_found) +
                              " of " + std::to_string(kSeeds) + " seeds, random sampling for " +
                              std::to_string(random_found) + "; violating share of the random "
                              "members " + std::to_string(random_violating) + "/" +
                              std::to_string(random_members) + "\n" + log;
  std::printf("%s", summary.c_str());
  EXPECT_GE(stress_found, random_found) << summary;
  EXPECT_GT(2 * stress_found, kSeeds) << summary;
}

// ---------------------------------------------------------------------------------------------
// Requests refused before anything runs.

TEST(AssuranceInput, BadRequestsAreInputErrorsNamingTheOption) {
  const problem::Problem p = Load(HoverText("[0, 0, 0]", "", R"(uncertainty:
  plant:
    mass_scale: {min: 0.8, max: 1.2}
  hard_goals: false
)"));
  GuaranteeInput g;
  g.problem = p;
  g.epsilon = 1.5;
  try {
    (void)RunGuarantee(g);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    ASSERT_EQ(e.errors().size(), 1u) << e.what();
    EXPECT_EQ(e.errors()[0].key_path, "--epsilon") << e.what();
  }
  // N above the cap: epsilon = 1e-6 at beta = 1e-9 needs ceil(ln 1e-9 / ln(1 - 1e-6)) members.
  g.epsilon = 1e-6;
  g.beta = 1e-9;
  const long long n = static_cast<long long>(std::ceil(std::log(1e-9) / std::log1p(-1e-6)));
  ASSERT_GT(n, kMaxGuaranteeMembers);
  try {
    (void)RunGuarantee(g);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("N = " + std::to_string(n)), std::string::npos) << e.what();
  }
  // A budget that cannot hold the initial point and one evaluation per stage (2 stages).
  StressInput s;
  s.problem = p;
  s.budget = 3;
  EXPECT_THROW((void)RunStress(s, nullptr, nullptr, nullptr), InputError);
  // A problem without a class.
  problem::Problem none = p;
  none.uncertainty = assure::UncertaintyClass{};
  s.budget = 10;
  s.problem = none;
  try {
    (void)RunStress(s, nullptr, nullptr, nullptr);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uncertainty"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace quadtune::app
