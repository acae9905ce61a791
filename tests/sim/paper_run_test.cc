// The paper problem (Section 4) through the integrators: they must agree with each other.
#include <gtest/gtest.h>

#include <cmath>

#include "control/dob_dsc_controller.h"
#include "cost/metrics.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::sim {
namespace {

using quadtune::testing::kIntegratorAgreementRel;
using quadtune::testing::kSampledVsContinuousRel;

cost::Metrics RunPaper(const SimulationOptions& o) {
  const model::Airframe a = quadtune::testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  const scenario::Scenario s = quadtune::testing::PaperScenario();
  const ClosedLoop loop(a, c, s);
  cost::MetricsAccumulator acc(a, cost::MetricsOptions{.t_ss = 20.0});
  const SimulationResult res = Simulate(loop, o, &acc);
  EXPECT_TRUE(res.ok()) << res.message;
  return acc.Finish(res);
}

SimulationOptions Paper(LoopType loop, IntegratorType integrator) {
  SimulationOptions o;
  o.duration = 60.0;
  o.loop = loop;
  o.integrator = integrator;
  o.step = 1e-3;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  return o;
}

class PaperRunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    rk4_ = new cost::Metrics(RunPaper(Paper(LoopType::kContinuous, IntegratorType::kRk4)));
  }
  static void TearDownTestSuite() { delete rk4_; }
  static cost::Metrics* rk4_;
};
cost::Metrics* PaperRunTest::rk4_ = nullptr;

TEST_F(PaperRunTest, Rk4AndDormandPrinceAgreeOnTheSteadyRmse) {
  const cost::Metrics dp = RunPaper(Paper(LoopType::kContinuous, IntegratorType::kDopri5));
  ASSERT_EQ(rk4_->status, "ok");
  ASSERT_EQ(dp.status, "ok");
  EXPECT_EQ(rk4_->samples, 60001);
  EXPECT_EQ(dp.samples, 60001);
  EXPECT_EQ(rk4_->steady_samples, 40001);
  ASSERT_GT(rk4_->rmse_steady, 0.0);
  EXPECT_NEAR(dp.rmse_steady, rk4_->rmse_steady, kIntegratorAgreementRel * rk4_->rmse_steady);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(dp.rmse_steady_axis[i],
                rk4_->rmse_steady_axis[i],
                kIntegratorAgreementRel * rk4_->rmse_steady)
        << i;
  }
  EXPECT_NEAR(dp.thrust_max, rk4_->thrust_max, kIntegratorAgreementRel * rk4_->thrust_max);
}

TEST_F(PaperRunTest, SampledLoopAt1kHzIsCloseToTheContinuousLoop) {
  SimulationOptions o = Paper(LoopType::kSampled, IntegratorType::kRk4);
  o.control_period = 1e-3;
  const cost::Metrics sampled = RunPaper(o);
  ASSERT_EQ(sampled.status, "ok");
  EXPECT_EQ(sampled.samples, 60001);
  EXPECT_NEAR(sampled.rmse_steady, rk4_->rmse_steady, kSampledVsContinuousRel * rk4_->rmse_steady);
  // The sampled loop is a different system, not the same one integrated again: it differs.
  EXPECT_NE(sampled.rmse_steady, rk4_->rmse_steady);
}

TEST_F(PaperRunTest, SampledLoopConvergesToTheContinuousLoopAsThePeriodShrinks) {
  // Zero-order hold and forward Euler on the filters are first-order in the control period:
  // halving it should roughly halve the difference to the continuous loop.
  double diff[2];
  for (int i = 0; i < 2; ++i) {
    SimulationOptions o = Paper(LoopType::kSampled, IntegratorType::kRk4);
    o.duration = 30.0;
    o.control_period = i == 0 ? 2e-3 : 1e-3;
    o.sample_period = 2e-3;
    SimulationOptions oc = Paper(LoopType::kContinuous, IntegratorType::kRk4);
    oc.duration = 30.0;
    oc.sample_period = 2e-3;
    diff[i] = std::abs(RunPaper(o).rmse_steady - RunPaper(oc).rmse_steady);
  }
  EXPECT_LT(diff[1], 0.75 * diff[0]);
  EXPECT_GT(diff[1], 0.25 * diff[0]);
}

}  // namespace
}  // namespace quadtune::sim
