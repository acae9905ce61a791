// Simulate(): options, stop statuses, the sample grid and reproducibility.
#include "sim/simulate.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "control/dob_dsc_controller.h"
#include "sim/closed_loop.h"
#include "sim/trace.h"
#include "test_controllers.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::sim {
namespace {

using quadtune::testing::kHeldNoiseTol;
using quadtune::testing::kRoundoffTol;
using testing::ConstantController;
using ::testing::HasSubstr;

std::vector<std::string> Keys(const std::vector<ValidationError>& errors) {
  std::vector<std::string> keys;
  for (const auto& e : errors) keys.push_back(e.key_path);
  return keys;
}

SimulationOptions Options(LoopType loop, IntegratorType integrator, double duration) {
  SimulationOptions o;
  o.loop = loop;
  o.integrator = integrator;
  o.duration = duration;
  // The sampled loop's samples fall on its control grid (default 2 ms).
  if (loop == LoopType::kSampled) o.sample_period = o.control_period;
  return o;
}

struct LoopCase {
  const char* name;
  LoopType loop;
  IntegratorType integrator;
};
const LoopCase kLoops[] = {{"ContinuousRk4", LoopType::kContinuous, IntegratorType::kRk4},
                           {"ContinuousDopri5", LoopType::kContinuous, IntegratorType::kDopri5},
                           {"SampledRk4", LoopType::kSampled, IntegratorType::kRk4},
                           {"SampledDopri5", LoopType::kSampled, IntegratorType::kDopri5}};
std::string LoopName(const ::testing::TestParamInfo<LoopCase>& info) { return info.param.name; }
void PrintTo(const LoopCase& c, std::ostream* os) { *os << c.name; }

// --- SimulationOptions::Validate ---------------------------------------------------------------

TEST(SimulationOptionsTest, DefaultsAreValid) {
  EXPECT_TRUE(SimulationOptions{}.Validate().empty());
  for (const LoopCase& c : kLoops)
    EXPECT_TRUE(Options(c.loop, c.integrator, 60.0).Validate().empty()) << c.name;
}

TEST(SimulationOptionsTest, RejectsAnRk4StepThatDoesNotDivideTheDuration) {
  SimulationOptions o;
  o.duration = 1.0;
  o.step = 0.3;
  o.sample_period = 0.3;
  const auto errors = o.Validate("sim.");
  ASSERT_EQ(Keys(errors), std::vector<std::string>{"sim.step"});
  EXPECT_THAT(errors[0].message, HasSubstr("divide"));
  // Dormand-Prince has no such constraint.
  o.integrator = IntegratorType::kDopri5;
  EXPECT_TRUE(o.Validate().empty());
}

TEST(SimulationOptionsTest, RejectsNonPositiveAndNonFiniteValues) {
  struct Case {
    std::string key;
    void (*spoil)(SimulationOptions*);
  };
  const Case cases[] = {
      {"duration", [](SimulationOptions* o) { o->duration = 0.0; }},
      {"duration", [](SimulationOptions* o) { o->duration = -1.0; }},
      {"step", [](SimulationOptions* o) { o->step = 0.0; }},
      {"rtol", [](SimulationOptions* o) { o->rtol = -1e-6; }},
      {"atol", [](SimulationOptions* o) { o->atol = 0.0; }},
      {"max_step", [](SimulationOptions* o) { o->max_step = std::nan(""); }},
      {"control_period", [](SimulationOptions* o) { o->control_period = 0.0; }},
      {"sample_period", [](SimulationOptions* o) { o->sample_period = -1e-3; }},
      {"noise_period", [](SimulationOptions* o) { o->noise_period = -1e-3; }},  // 0 means `step`
      {"position_error_limit", [](SimulationOptions* o) { o->position_error_limit = 0.0; }},
      {"max_steps", [](SimulationOptions* o) { o->max_steps = 0; }},
  };
  for (const Case& c : cases) {
    SimulationOptions o;
    c.spoil(&o);
    const auto keys = Keys(o.Validate());
    EXPECT_THAT(keys, ::testing::Contains(c.key)) << c.key;
    EXPECT_FALSE(keys.empty()) << c.key;
  }
  SimulationOptions o;
  o.tilt_limit = std::numbers::pi / 2;  // tan is singular there
  EXPECT_FALSE(o.Validate().empty());
  o.tilt_limit = 0.0;
  EXPECT_FALSE(o.Validate().empty());
}

TEST(SimulationOptionsTest, RejectsASamplePeriodThatIsNotAMultipleOfTheStep) {
  SimulationOptions o;
  o.duration = 1.0;
  o.step = 1e-3;
  o.sample_period = 1.5e-3;
  EXPECT_THAT(Keys(o.Validate()), ::testing::ElementsAre("sample_period"));
  o.sample_period = 5e-4;  // shorter than a step
  EXPECT_THAT(Keys(o.Validate()), ::testing::ElementsAre("sample_period"));
  o.sample_period = 3e-3;  // a multiple
  EXPECT_TRUE(o.Validate().empty());
}

TEST(SimulationOptionsTest, RejectsASampledLoopWhosePeriodDoesNotFit) {
  SimulationOptions o = Options(LoopType::kSampled, IntegratorType::kRk4, 1.0);
  o.control_period = 3e-3;  // does not divide 1 s
  o.sample_period = 3e-3;
  EXPECT_EQ(o.Validate().size(), 1u);
  o.control_period = 2e-3;
  o.sample_period = 1e-3;  // not a multiple of the control period
  EXPECT_THAT(Keys(o.Validate()), ::testing::ElementsAre("sample_period"));
  o.sample_period = 4e-3;
  EXPECT_TRUE(o.Validate().empty());
}

TEST(SimulationOptionsTest, RejectsASamplePeriodLongerThanTheDuration) {
  SimulationOptions o = Options(LoopType::kContinuous, IntegratorType::kDopri5, 1.0);
  o.sample_period = 2.0;
  EXPECT_THAT(Keys(o.Validate()), ::testing::Contains("sample_period"));
}

// --- The sample grid ---------------------------------------------------------------------------

class GridRecorder final : public SampleObserver {
 public:
  void OnSample(std::int64_t k, const Sample& s) override {
    k_.push_back(k);
    t_.push_back(s.t);
  }
  std::vector<std::int64_t> k_;
  std::vector<double> t_;
};

struct GridCase {
  LoopCase loop;
  double sample_period;
  bool noise;
};

void PrintTo(const GridCase& g, std::ostream* os) {
  *os << g.loop.name << ", sample period " << g.sample_period << (g.noise ? ", noisy" : "");
}

class SampleGridTest : public ::testing::TestWithParam<GridCase> {};

TEST_P(SampleGridTest, SamplesArriveOnTheGridInOrderWithConsecutiveIndices) {
  const GridCase g = GetParam();
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  scenario::Scenario s = quadtune::testing::PaperScenario();
  if (g.noise) s.noise = {.q_variance = 1e-3, .q_dot_variance = 1e-3, .seed = 3};
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(g.loop.loop, g.loop.integrator, 2.0);
  o.sample_period = g.sample_period;
  ASSERT_TRUE(o.Validate().empty());
  GridRecorder rec;
  const SimulationResult res = Simulate(loop, o, &rec);
  ASSERT_TRUE(res.ok()) << res.message;
  const auto n = static_cast<std::int64_t>(std::llround(o.duration / o.sample_period));
  ASSERT_EQ(rec.k_.size(), static_cast<std::size_t>(n + 1));
  for (std::int64_t k = 0; k <= n; ++k) {
    ASSERT_EQ(rec.k_[k], k);
    // k * sample_period up to the rounding of the integrator's own time grid.
    ASSERT_NEAR(rec.t_[k], static_cast<double>(k) * o.sample_period, 1e-9 * o.sample_period) << k;
  }
  EXPECT_DOUBLE_EQ(res.t_end, o.duration);
}

std::vector<GridCase> GridCases() {
  std::vector<GridCase> out;
  for (const LoopCase& l : kLoops) {
    const double base = l.loop == LoopType::kSampled ? 2e-3 : 1e-3;
    for (const double m : {1.0, 5.0})
      for (const bool noise : {false, true}) out.push_back({l, m * base, noise});
  }
  // Dormand-Prince with noise: samples not aligned with the 1 ms noise segments.
  out.push_back({kLoops[1], 2.5e-3, true});
  return out;
}

INSTANTIATE_TEST_SUITE_P(Loops,
                         SampleGridTest,
                         ::testing::ValuesIn(GridCases()),
                         [](const ::testing::TestParamInfo<GridCase>& p) {
                           return std::string(p.param.loop.name) + "_every_" +
                                  std::to_string(
                                      static_cast<int>(std::lround(p.param.sample_period * 1e4))) +
                                  "e4s" + (p.param.noise ? "_noisy" : "");
                         });

// --- Observers that need the plant state only ---------------------------------------------------

/// Records t, x and r of every sample; `states_only` says whether it needs the controller.
class StateRecorder final : public SampleObserver {
 public:
  explicit StateRecorder(bool states_only) : states_only_(states_only) {}
  void OnSample(std::int64_t /*k*/, const Sample& s) override { samples_.push_back(s); }
  [[nodiscard]] bool needs_controller() const override { return !states_only_; }
  bool states_only_;
  std::vector<Sample> samples_;
};

class StatesOnlyTest : public ::testing::TestWithParam<LoopCase> {};

TEST_P(StatesOnlyTest, SamplesCarryTheSameStatesAndReferenceAsCompleteOnes) {
  // Skipping the controller at a sample must not change the run: same t, x, r bit for bit, same
  // steps. Dormand-Prince on a 1 ms grid (steps of several ms) saves one controller evaluation
  // per sample between steps; the other loops evaluate it anyway and keep samples complete.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  const scenario::Scenario s = quadtune::testing::PaperScenario();
  const ClosedLoop loop(a, c, s);
  const SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 3.0);
  StateRecorder full(false), states(true);
  const SimulationResult r_full = Simulate(loop, o, &full);
  const SimulationResult r_states = Simulate(loop, o, &states);
  ASSERT_TRUE(r_full.ok()) << r_full.message;
  ASSERT_TRUE(r_states.ok()) << r_states.message;
  EXPECT_EQ(r_states.steps, r_full.steps);
  ASSERT_EQ(states.samples_.size(), full.samples_.size());
  int skipped = 0;
  for (std::size_t i = 0; i < full.samples_.size(); ++i) {
    const Sample &f = full.samples_[i], &st = states.samples_[i];
    ASSERT_EQ(st.t, f.t) << i;
    ASSERT_TRUE(st.x == f.x) << "sample " << i;
    ASSERT_TRUE(st.r.p == f.r.p && st.r.v == f.r.v && st.r.a == f.r.a) << "sample " << i;
    if (st.u.F == 0.0) ++skipped;  // the controller was not run (F > 0 throughout this run)
    else ASSERT_EQ(st.u.F, f.u.F) << i;
  }
  const bool dense = GetParam().loop == LoopType::kContinuous &&
                     GetParam().integrator == IntegratorType::kDopri5;
  if (dense) {
    EXPECT_GT(skipped, 0);
    EXPECT_EQ(r_full.rhs_evaluations - r_states.rhs_evaluations, skipped);
  } else {
    EXPECT_EQ(skipped, 0);
    EXPECT_EQ(r_states.rhs_evaluations, r_full.rhs_evaluations);
  }
}

INSTANTIATE_TEST_SUITE_P(Loops, StatesOnlyTest, ::testing::ValuesIn(kLoops), LoopName);

// --- Stop statuses -----------------------------------------------------------------------------

class StatusTest : public ::testing::TestWithParam<LoopCase> {};

TEST_P(StatusTest, PositionErrorLimitStopsWhenTheVehicleHasFallenOneMetre) {
  // F = 0 from rest: |p - p_r| = g t^2 / 2 reaches 1 m at t* = sqrt(2 / g). The check runs on
  // the integrator's grid: RK4 every step, Dormand-Prince after every accepted step (<= max_step),
  // the sampled loop every control period.
  model::Airframe a;
  a.g = 9.8;
  const ConstantController c(0.0);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 5.0);
  o.position_error_limit = 1.0;
  GridRecorder rec;
  const SimulationResult res = Simulate(loop, o, &rec);
  EXPECT_EQ(res.status, SimulationStatus::kPositionErrorLimit);
  EXPECT_EQ(ToString(res.status), "position_error_limit");
  EXPECT_FALSE(res.ok());
  EXPECT_THAT(res.message, HasSubstr("position error"));
  const double t_star = std::sqrt(2.0 / a.g);
  const double grid = GetParam().loop == LoopType::kSampled
                          ? o.control_period
                          : (GetParam().integrator == IntegratorType::kRk4 ? o.step : o.max_step);
  EXPECT_GT(res.t_end, t_star);
  EXPECT_LE(res.t_end, t_star + grid + 1e-12);
  ASSERT_FALSE(rec.t_.empty());
  EXPECT_LE(rec.t_.back(), res.t_end);
}

TEST_P(StatusTest, TiltLimitStopsARunThatFlipsOver) {
  // 84 deg of roll and 20 rad/s towards the 85 deg limit: even the largest restoring
  // acceleration of the law here (Y e2 ~ sec^2(84 deg) tan(84 deg) ~ 870 rad/s^2) needs
  // 20^2 / (2 * 870) = 0.23 rad > 1 deg to stop the roll.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  scenario::Scenario s = quadtune::testing::PaperScenario();
  s.initial.q = {84.0 * std::numbers::pi / 180, 0.0, 0.0};
  s.initial.q_dot = {20.0, 0.0, 0.0};
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 10.0);
  o.tilt_limit = 85.0 * std::numbers::pi / 180;
  const SimulationResult res = Simulate(loop, o, nullptr);
  EXPECT_EQ(res.status, SimulationStatus::kTiltLimit) << res.message;
  EXPECT_EQ(ToString(res.status), "tilt_limit");
  EXPECT_THAT(res.message, HasSubstr("tilt"));
  EXPECT_TRUE(std::isfinite(res.t_end));
  EXPECT_GT(res.t_end, 0.0);
  EXPECT_LT(res.t_end, 0.1);
}

TEST_P(StatusTest, NonFiniteCommandFromTheStartStopsWithNonFinite) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const ConstantController c(1.0, /*nan_from=*/0.0);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 1.0);
  const SimulationResult res = Simulate(loop, o, nullptr);
  EXPECT_EQ(res.status, SimulationStatus::kNonFinite) << res.message;
  EXPECT_EQ(ToString(res.status), "non_finite");
  EXPECT_THAT(res.message, HasSubstr("non-finite"));
  EXPECT_TRUE(std::isfinite(res.t_end));
  EXPECT_LT(res.t_end, 0.01);
}

TEST_P(StatusTest, NonFiniteCommandMidRunStopsWithNonFinite) {
  // The controller's F turns NaN at t = 0.5 s: the run must stop right there with kNonFinite.
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const ConstantController c(a.m * a.g, /*nan_from=*/0.5);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 1.0);
  const SimulationResult res = Simulate(loop, o, nullptr);
  EXPECT_EQ(res.status, SimulationStatus::kNonFinite) << res.message;
  EXPECT_THAT(res.message, HasSubstr("non-finite"));
  EXPECT_GE(res.t_end, 0.5 - 0.05);
  EXPECT_LE(res.t_end, 0.5 + 0.05);
}

TEST_P(StatusTest, StepBudgetStopsWithMaxSteps) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  const scenario::Scenario s = quadtune::testing::PaperScenario();
  const ClosedLoop loop(a, c, s);
  SimulationOptions o = Options(GetParam().loop, GetParam().integrator, 10.0);
  o.max_steps = 100;
  const SimulationResult res = Simulate(loop, o, nullptr);
  EXPECT_EQ(res.status, SimulationStatus::kMaxSteps) << res.message;
  EXPECT_THAT(res.message, HasSubstr("step budget"));
  EXPECT_LE(res.steps, 100);
  EXPECT_LT(res.t_end, o.duration);
}

INSTANTIATE_TEST_SUITE_P(Loops, StatusTest, ::testing::ValuesIn(kLoops), LoopName);

// --- Reproducibility ---------------------------------------------------------------------------

std::vector<double> Flatten(const std::vector<Sample>& samples) {
  std::vector<double> out;
  for (const Sample& s : samples) {
    out.push_back(s.t);
    for (const Eigen::Vector3d* v :
         {&s.x.p, &s.x.p_dot, &s.x.q, &s.x.q_dot, &s.u.tau, &s.s.d_hat, &s.s.tau_hat, &s.s.q_d})
      out.insert(out.end(), v->data(), v->data() + 3);
    out.push_back(s.u.F);
  }
  return out;
}

class NoiseReproducibilityTest : public ::testing::TestWithParam<LoopCase> {};

TEST_P(NoiseReproducibilityTest, SameSeedGivesIdenticalRunsAndAnotherSeedDiffers) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  auto run = [&](std::uint64_t seed) {
    scenario::Scenario s = quadtune::testing::PaperScenario();
    s.noise = {.q_variance = 1e-3, .q_dot_variance = 1e-3, .seed = seed};
    const ClosedLoop loop(a, c, s);
    TraceRecorder trace(1);
    const SimulationResult res =
        Simulate(loop, Options(GetParam().loop, GetParam().integrator, 2.0), &trace);
    EXPECT_TRUE(res.ok()) << res.message;
    return Flatten(trace.samples());
  };
  const std::vector<double> a1 = run(1), a2 = run(1), b = run(2);
  ASSERT_EQ(a1.size(), a2.size());
  ASSERT_FALSE(a1.empty());
  EXPECT_EQ(std::memcmp(a1.data(), a2.data(), a1.size() * sizeof(double)), 0) << "not bit for bit";
  ASSERT_EQ(a1.size(), b.size());
  EXPECT_NE(a1, b);
}

TEST_P(NoiseReproducibilityTest, NoiseChangesTheRunAndZeroVarianceDoesNot) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  auto run = [&](double variance) {
    scenario::Scenario s = quadtune::testing::PaperScenario();
    s.noise = {.q_variance = variance, .q_dot_variance = variance, .seed = 9};
    const ClosedLoop loop(a, c, s);
    TraceRecorder trace(1);
    EXPECT_TRUE(Simulate(loop, Options(GetParam().loop, GetParam().integrator, 1.0), &trace).ok());
    return Flatten(trace.samples());
  };
  const std::vector<double> clean = run(0.0), noisy = run(1e-3);
  scenario::Scenario s = quadtune::testing::PaperScenario();
  const ClosedLoop loop(a, c, s);
  TraceRecorder trace(1);
  ASSERT_TRUE(Simulate(loop, Options(GetParam().loop, GetParam().integrator, 1.0), &trace).ok());
  EXPECT_EQ(clean, Flatten(trace.samples()));  // a zero-variance seed changes nothing
  EXPECT_NE(clean, noisy);
}

INSTANTIATE_TEST_SUITE_P(Loops, NoiseReproducibilityTest, ::testing::ValuesIn(kLoops), LoopName);

struct HoldCase {
  LoopCase loop;
  double hold_period;  ///< noise_period (continuous) or control_period (sampled)
  double sample_period;
};
void PrintTo(const HoldCase& c, std::ostream* os) {
  *os << c.loop.name << ", hold " << c.hold_period << " s, samples every " << c.sample_period
      << " s";
}

class NoiseHoldTest : public ::testing::TestWithParam<HoldCase> {};

TEST_P(NoiseHoldTest, ControllerSeesNoiseNumberKHeldOverHoldPeriodK) {
  // The controller echoes its measurement; measured - true at sample time t must be the noise
  // MeasurementNoise::Sample(k) of the hold period k = floor(t / hold) that contains t.
  const HoldCase c = GetParam();
  model::Airframe a;
  a.m = 1.0;  // hover exactly: the plant stays at rest
  const testing::MeasurementEcho echo(a);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  s.noise = {.q_variance = 1e-3, .q_dot_variance = 4e-3, .seed = 77};
  const ClosedLoop loop(a, echo, s);
  SimulationOptions o = Options(c.loop.loop, c.loop.integrator, 0.1);
  if (c.loop.loop == LoopType::kSampled) {
    o.control_period = c.hold_period;
  } else {
    o.noise_period = c.hold_period;
  }
  o.sample_period = c.sample_period;
  ASSERT_TRUE(o.Validate().empty());
  TraceRecorder trace(1);
  ASSERT_TRUE(Simulate(loop, o, &trace).ok());
  ASSERT_EQ(trace.samples().size(),
            static_cast<std::size_t>(std::llround(0.1 / c.sample_period)) + 1);
  // The sample at the horizon is checked by FinalSampleSeesTheHoldPeriodStartingAtTheHorizon.
  for (std::size_t i = 0; i + 1 < trace.samples().size(); ++i) {
    const Sample& smp = trace.samples()[i];
    const auto k = static_cast<std::uint64_t>(std::floor(smp.t / c.hold_period + 1e-9));
    Eigen::Vector3d n_q, n_q_dot;
    s.noise.Sample(k, &n_q, &n_q_dot);
    ASSERT_LE((smp.s.q_d - smp.x.q - n_q).cwiseAbs().maxCoeff(), kHeldNoiseTol) << "t = " << smp.t;
    ASSERT_LE((smp.s.d_hat - smp.x.q_dot - n_q_dot).cwiseAbs().maxCoeff(), kHeldNoiseTol)
        << "t = " << smp.t;
  }
}

TEST_P(NoiseHoldTest, FinalSampleSeesTheHoldPeriodStartingAtTheHorizon) {
  // t = T lies in hold period floor(T / hold) (the periods are [k hold, (k+1) hold)), as for every
  // other sample: T / hold when the hold period divides T, else the last period's (3 ms cases).
  const HoldCase c = GetParam();
  model::Airframe a;
  a.m = 1.0;
  const testing::MeasurementEcho echo(a);
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  s.noise = {.q_variance = 1e-3, .q_dot_variance = 4e-3, .seed = 77};
  const ClosedLoop loop(a, echo, s);
  SimulationOptions o = Options(c.loop.loop, c.loop.integrator, 0.1);
  if (c.loop.loop == LoopType::kSampled) {
    o.control_period = c.hold_period;
  } else {
    o.noise_period = c.hold_period;
  }
  o.sample_period = c.sample_period;
  TraceRecorder trace(1);
  ASSERT_TRUE(Simulate(loop, o, &trace).ok());
  const Sample& last = trace.samples().back();
  ASSERT_NEAR(last.t, 0.1, kRoundoffTol);
  Eigen::Vector3d n_q, n_q_dot;
  s.noise.Sample(static_cast<std::uint64_t>(std::floor(0.1 / c.hold_period + 1e-9)), &n_q, &n_q_dot);
  EXPECT_LE((last.s.q_d - last.x.q - n_q).cwiseAbs().maxCoeff(), kHeldNoiseTol);
  EXPECT_LE((last.s.d_hat - last.x.q_dot - n_q_dot).cwiseAbs().maxCoeff(), kHeldNoiseTol);
}

INSTANTIATE_TEST_SUITE_P(Loops,
                         NoiseHoldTest,
                         ::testing::Values(HoldCase{kLoops[0], 1e-3, 1e-3},
                                           HoldCase{kLoops[0], 5e-3, 1e-3},
                                           HoldCase{kLoops[0], 3e-3, 1e-3},
                                           HoldCase{kLoops[1], 1e-3, 1e-3},
                                           HoldCase{kLoops[1], 5e-3, 1e-3},
                                           HoldCase{kLoops[1], 3e-3, 1e-3},
                                           HoldCase{kLoops[1], 2e-3, 5e-3},
                                           HoldCase{kLoops[2], 2e-3, 2e-3},
                                           HoldCase{kLoops[2], 1e-3, 5e-3},
                                           HoldCase{kLoops[3], 2e-3, 4e-3}));

}  // namespace
}  // namespace quadtune::sim
