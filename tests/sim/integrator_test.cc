// Accuracy of the integrators on closed loops with closed-form solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <ostream>
#include <vector>

#include "sim/closed_loop.h"
#include "sim/simulate.h"
#include "sim/trace.h"
#include "test_controllers.h"
#include "test_utils/matrices_near.h"
#include "test_utils/tolerances.h"

namespace quadtune::sim {
namespace {

using quadtune::testing::kExactIntegrationTol;
using quadtune::testing::MatricesNear;
using testing::ConstantController;
using testing::OscillatorController;

model::Airframe UnitAirframe() {
  model::Airframe a;
  a.m = 1.0;  // F / m = g exactly
  a.g = 9.81;
  return a;
}

scenario::Scenario RestScenario() {
  scenario::Scenario s;
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  return s;
}

/// Largest error of the oscillator over all samples, and the plant's largest excursion.
struct OscillatorRun {
  SimulationResult result;
  double max_error = 0.0, end_error = 0.0, plant_motion = 0.0;
  std::size_t samples = 0;
};

OscillatorRun RunOscillator(const OscillatorController& c, const SimulationOptions& o) {
  const model::Airframe a = UnitAirframe();
  const scenario::Scenario s = RestScenario();
  const ClosedLoop loop(a, c, s);
  TraceRecorder trace(1);
  OscillatorRun run;
  run.result = Simulate(loop, o, &trace);
  for (const Sample& smp : trace.samples()) {
    const double e = (smp.s.d_hat.head<2>() - c.Exact(smp.t)).norm();
    run.max_error = std::max(run.max_error, e);
    run.end_error = e;
    run.plant_motion = std::max({run.plant_motion,
                                 smp.x.p.cwiseAbs().maxCoeff(),
                                 smp.x.p_dot.cwiseAbs().maxCoeff(),
                                 smp.x.q.cwiseAbs().maxCoeff(),
                                 smp.x.q_dot.cwiseAbs().maxCoeff()});
  }
  run.samples = trace.samples().size();
  return run;
}

TEST(Rk4Test, ConvergesWithOrderFour) {
  // Harmonic oscillator, w = 2 pi over one period: the leading error is T w^5 h^4 / 120
  // (1e-5 at h = 0.02, far above rounding), so halving h divides it by 2^4 = 16; the next
  // term is (w h)^2 ~ 2% smaller, hence ratios within [14, 18].
  const OscillatorController c(UnitAirframe(), 2 * std::numbers::pi, 1.0, 0.5);
  double errors[3];
  for (int i = 0; i < 3; ++i) {
    SimulationOptions o;
    o.duration = 1.0;
    o.step = 0.02 / (1 << i);
    o.sample_period = 0.02;
    const OscillatorRun run = RunOscillator(c, o);
    ASSERT_TRUE(run.result.ok()) << run.result.message;
    ASSERT_EQ(run.samples, 51u);
    EXPECT_EQ(run.plant_motion, 0.0);  // the plant is exactly at rest
    errors[i] = run.end_error;
  }
  EXPECT_GT(errors[2], 1e-10);  // still far above rounding
  for (int i = 0; i < 2; ++i) {
    const double ratio = errors[i] / errors[i + 1];
    EXPECT_GE(ratio, 14.0) << "h = " << 0.02 / (1 << i);
    EXPECT_LE(ratio, 18.0) << "h = " << 0.02 / (1 << i);
  }
}

TEST(Dopri5Test, ReachesItsToleranceOnTheOscillator) {
  // Each accepted step's local error is (asymptotically) below its estimate, whose scaled RMS
  // over the n = 14 states is <= 1; only the 2 oscillator states move, so their error vector has
  // norm <= sqrt(n) (atol + rtol max|z|). The oscillator neither amplifies nor damps errors, so
  // the global error is at most the sum of the local ones: steps * sqrt(n) (atol + rtol max|z|).
  // Dense output at the samples is of the same order inside a step; same bound.
  const double w = 2 * std::numbers::pi;
  const OscillatorController c(UnitAirframe(), w, 1.0, 0.5);
  double previous_error = 0.0;
  for (const double rtol : {1e-6, 1e-9}) {
    SimulationOptions o;
    o.duration = 1.0;
    o.integrator = IntegratorType::kDopri5;
    o.rtol = rtol;
    o.atol = 1e-3 * rtol;
    o.sample_period = 0.01;
    const OscillatorRun run = RunOscillator(c, o);
    ASSERT_TRUE(run.result.ok()) << run.result.message;
    ASSERT_EQ(run.samples, 101u);
    EXPECT_EQ(run.plant_motion, 0.0);
    const double zmax = std::hypot(1.0, 0.5 / w) * w;  // max |z_2|
    const double bound = run.result.steps * std::sqrt(14.0) * (o.atol + rtol * zmax);
    EXPECT_LE(run.max_error, bound) << "rtol = " << rtol << ", steps = " << run.result.steps;
    // And it is not trivially met: a tighter tolerance gives a much smaller error.
    if (previous_error > 0.0) {
      EXPECT_LT(run.max_error, 1e-2 * previous_error);
    }
    previous_error = run.max_error;
  }
}

struct FreeFallCase {
  const char* name;
  LoopType loop;
  IntegratorType integrator;
};

void PrintTo(const FreeFallCase& c, std::ostream* os) { *os << c.name; }

class FreeFallTest : public ::testing::TestWithParam<FreeFallCase> {};

TEST_P(FreeFallTest, IsExactForAQuadraticTrajectory) {
  // F = 0, q' = 0: p'' = d - G is constant, so p = p0 + v0 t + (d - G) t^2 / 2, a polynomial
  // that RK4 (exact to degree 4) and Dormand-Prince (degree 5, dense output degree 4) integrate
  // exactly: only rounding remains (kExactIntegrationTol).
  const model::Airframe a = UnitAirframe();
  const ConstantController c(0.0);
  scenario::Scenario s;
  const Eigen::Vector3d p0(1.0, 2.0, 30.0), v0(0.5, -0.3, 2.0), d(0.2, -0.1, 0.3);
  s.reference = scenario::Reference::Setpoint(p0, 0.0);
  s.initial.p = p0;
  s.initial.p_dot = v0;
  for (int i = 0; i < 3; ++i) s.d.axes[i].offset = d[i];
  const ClosedLoop loop(a, c, s);
  SimulationOptions o;
  o.duration = 2.0;
  o.loop = GetParam().loop;
  o.integrator = GetParam().integrator;
  o.sample_period = 0.01;
  TraceRecorder trace(1);
  const SimulationResult res = Simulate(loop, o, &trace);
  ASSERT_TRUE(res.ok()) << res.message;
  ASSERT_EQ(trace.samples().size(), 201u);
  const Eigen::Vector3d acc = d - Eigen::Vector3d(0.0, 0.0, a.g);
  for (const Sample& smp : trace.samples()) {
    const double t = smp.t;
    ASSERT_TRUE(MatricesNear(smp.x.p, p0 + v0 * t + 0.5 * acc * t * t, kExactIntegrationTol))
        << "t = " << t;
    ASSERT_TRUE(MatricesNear(smp.x.p_dot, v0 + acc * t, kExactIntegrationTol)) << "t = " << t;
    ASSERT_TRUE(smp.x.q.isZero(0.0));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Integrators,
    FreeFallTest,
    ::testing::Values(FreeFallCase{"ContinuousRk4", LoopType::kContinuous, IntegratorType::kRk4},
                      FreeFallCase{
                          "ContinuousDopri5", LoopType::kContinuous, IntegratorType::kDopri5},
                      FreeFallCase{"SampledRk4", LoopType::kSampled, IntegratorType::kRk4},
                      FreeFallCase{"SampledDopri5", LoopType::kSampled, IntegratorType::kDopri5}),
    [](const auto& p) { return std::string(p.param.name); });

}  // namespace
}  // namespace quadtune::sim
