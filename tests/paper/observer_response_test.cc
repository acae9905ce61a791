// The analytic residual of the torque observer against the simulated one: the explanation the
// README gives for the paper's "tautilde converges to 0.05" must hold in the simulator.
#include "control/observer_response.h"

#include <gtest/gtest.h>

#include <numbers>

#include "control/dob_dsc_controller.h"
#include "cost/run.h"
#include "test_utils/paper_problem.h"

namespace quadtune {
namespace {

TEST(ObserverResponseTest, LimitsOfTheTransferFunction) {
  // DC: zero (a constant disturbance is rejected); high frequency: one (nothing is estimated).
  EXPECT_NEAR(control::TorqueObserverResidualGain(5, 10, 1e-9), 0.0, 1e-9);
  EXPECT_NEAR(control::TorqueObserverResidualGain(5, 10, 1e9), 1.0, 1e-6);
  // Hand-computed at w = 8 pi for K3 = 5, L2 = 10: |jw(jw + 5)| / |51 - w^2 + 15 jw| = 0.930.
  EXPECT_NEAR(control::TorqueObserverResidualGain(5, 10, 8 * std::numbers::pi), 0.9301, 5e-4);
}

// The simulated steady max |tautilde_d,i| equals the analytic gain times the amplitude
// 1/(sqrt3 J_i). Tolerance 2%: the analysis drops the coupling Y e2 and the steady window holds
// whole periods only approximately (the slowest, pi rad/s, has period 2 s in a 40 s window).
TEST(ObserverResponseTest, PredictsTheSimulatedTorqueResidualOfThePaperProblem) {
  const model::Airframe a = testing::PaperAirframe();
  const scenario::Scenario s = testing::PaperScenario();
  const control::DobDscGains g = control::DobDscGains::HaPark2022();
  const control::DobDscController c(g, a);
  sim::SimulationOptions o;
  o.duration = 60.0;
  cost::MetricsOptions m;
  m.t_ss = 20.0;
  const cost::RunOutput run = cost::RunScenario(a, c, s, o, m, 0);
  ASSERT_EQ(run.metrics.status, "ok");
  const double pi = std::numbers::pi;
  const double w[3] = {8 * pi, pi, 4 * pi};
  for (int i = 0; i < 3; ++i) {
    const double amplitude = 1.0 / (std::sqrt(3.0) * a.J[i]);
    const double predicted = control::TorqueObserverResidualGain(g.K3[i], g.L2[i], w[i]) * amplitude;
    EXPECT_NEAR(run.metrics.tautilde_max_steady[i], predicted, 0.02 * predicted) << "axis " << i;
  }
}

}  // namespace
}  // namespace quadtune
