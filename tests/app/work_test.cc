// app/work.h: the step counts of one run (known answers for each integrator and loop), the
// product over runs, and the refusal above kMaxWorkSteps with its arithmetic in the message.
#include "app/work.h"

#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune::app {
namespace {

TEST(Work, StepsPerRunAreTheHorizonOverTheLongestStepAndStopAtMaxSteps) {
  sim::SimulationOptions s;
  s.duration = 60.0;
  s.step = 1e-3;
  EXPECT_DOUBLE_EQ(StepsPerRunAtLeast(s), 60000.0);  // RK4: its step
  s.integrator = sim::IntegratorType::kDopri5;
  s.max_step = 0.05;
  EXPECT_DOUBLE_EQ(StepsPerRunAtLeast(s), 1200.0);  // Dormand-Prince: at most max_step
  s.loop = sim::LoopType::kSampled;
  s.control_period = 2e-3;
  EXPECT_DOUBLE_EQ(StepsPerRunAtLeast(s), 30000.0);  // at least one step per hold period
  s.integrator = sim::IntegratorType::kRk4;
  s.step = 5e-4;
  EXPECT_DOUBLE_EQ(StepsPerRunAtLeast(s), 120000.0);  // RK4 substeps of at most `step`
  s.loop = sim::LoopType::kContinuous;
  s.step = 1e-9;
  s.max_steps = 1000;
  EXPECT_DOUBLE_EQ(StepsPerRunAtLeast(s), 1000.0);  // a run stops at max_steps
}

TEST(Work, AnAbsurdRequestIsRefusedWithItsArithmeticAndAReasonableOneIsNot) {
  problem::Problem p;
  p.simulation.duration = 60.0;
  p.simulation.step = 1e-3;
  p.scenarios.resize(3);
  const WorkEstimate w = EstimateWork(p, 500.0, "500 evaluations");
  EXPECT_DOUBLE_EQ(w.runs, 1500.0);
  EXPECT_DOUBLE_EQ(w.steps, 1500.0 * 60000.0);
  EXPECT_EQ(w.how, "500 evaluations x 3 scenarios");
  EXPECT_NO_THROW(RefuseAbsurdWork(w, "quadtune tune"));
  // 1e9 evaluations of the same problem: 1.8e14 steps, above the cap.
  const WorkEstimate big = EstimateWork(p, 1e9, "1000000000 evaluations");
  try {
    RefuseAbsurdWork(big, "quadtune tune");
    FAIL() << "1.8e14 steps were accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("quadtune tune: ", 0), 0u) << m;
    EXPECT_NE(m.find("1.8e+14 integrator steps"), std::string::npos) << m;
    EXPECT_NE(m.find("1000000000 evaluations x 3 scenarios x 6e+04 steps per run"),
              std::string::npos) << m;
  }
  // Exactly at the cap is accepted; just above it is not.
  WorkEstimate edge = w;
  edge.steps = kMaxWorkSteps;
  EXPECT_NO_THROW(RefuseAbsurdWork(edge, "x"));
  edge.steps = kMaxWorkSteps * (1.0 + 1e-12);
  EXPECT_THROW(RefuseAbsurdWork(edge, "x"), InputError);
}

TEST(Work, TunerEvaluationsCountTheInitialPointAndEveryStage) {
  tune::TunerOptions o;
  o.stages = {{"cmaes", 300}, {"LN_COBYLA", 199}};
  EXPECT_DOUBLE_EQ(TunerEvaluations(o), 500.0);
}

}  // namespace
}  // namespace quadtune::app
