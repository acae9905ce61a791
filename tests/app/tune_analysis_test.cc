// What tune derives from a finished search (app/tune_analysis.h): the Pareto front of a planted
// history (dominated, infeasible and duplicate points left out, sorted), the running best, and
// the goal sensitivities, central inside the box and one-sided at a bound, against the goals
// evaluated directly at the same two points.
#include "app/tune_analysis.h"

#include <gtest/gtest.h>

#include <cmath>

#include "app/tuning_setup.h"
#include "problem/problem.h"
#include "tune/problem_objective.h"

namespace quadtune::app {
namespace {

tune::EvaluationRecord Rec(int index, bool feasible, double cost, std::vector<double> pareto) {
  tune::EvaluationRecord r;
  r.start = 0;
  r.index = index;
  r.stage = index < 3 ? 0 : 1;
  r.evaluation.feasible = feasible;
  r.evaluation.cost = cost;
  r.evaluation.pareto = std::move(pareto);
  return r;
}

TEST(TuneAnalysis, ParetoFrontKeepsFeasibleNonDominatedPointsOnceSortedByTheFirstObjective) {
  const std::vector<tune::EvaluationRecord> h = {
      Rec(0, true, 1.0, {1, 1, 1}),     // on the front
      Rec(1, true, 2.0, {2, 2, 2}),     // dominated by 0
      Rec(2, true, 1.5, {0.5, 3, 1}),   // on the front (best first objective)
      Rec(3, false, 0.1, {0, 0, 0}),    // infeasible: ignored, dominates nothing
      Rec(4, true, 1.0, {1, 1, 1}),     // a duplicate of 0: once
      Rec(5, true, 1.2, {1, 1, 1.5}),   // dominated by 0 (two equal, one worse)
      Rec(6, true, 1.2, {1, 2})};       // too few objectives: ignored
  const auto front = ParetoFront(h);
  ASSERT_EQ(front.size(), 2u);
  EXPECT_EQ(front[0], &h[2]);
  EXPECT_EQ(front[1], &h[0]);
}

TEST(TuneAnalysis, ConvergenceListsTheFeasibleImprovementsInOrder) {
  const std::vector<tune::EvaluationRecord> h = {
      Rec(0, false, 0.5, {}), Rec(1, true, 3.0, {}), Rec(2, true, 5.0, {}),
      Rec(3, true, 2.0, {}),  Rec(4, true, 2.0, {}), Rec(5, true, 1.0, {})};
  const auto c = Convergence(h);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].index, 1);
  EXPECT_EQ(c[0].best_cost, 3.0);
  EXPECT_EQ(c[1].index, 3);
  EXPECT_EQ(c[1].stage, 1);
  EXPECT_EQ(c[2].index, 5);
  EXPECT_EQ(c[2].best_cost, 1.0);
}

TEST(TuneAnalysis, SensitivityIsTheScaledGoalDifferenceCentralInsideOneSidedAtABound) {
  const problem::Problem p = problem::LoadProblemFile("problems/smoke.yaml");
  const auto setup = TuningSetup::Make(p, "");
  const tune::SearchSpace& space = setup->space();
  Eigen::VectorXd x = setup->x0();
  x[0] = space.parameters()[0].max;  // the first gain at its upper bound: one-sided
  const auto rows = GoalSensitivities(setup->objective(), p.controller, space, x);
  ASSERT_EQ(static_cast<int>(rows.size()), space.size());
  auto goals_at = [&](int i, double v) {
    Eigen::VectorXd xv = x;
    xv[i] = v;
    control::ControllerSpec spec = p.controller;
    space.Apply(xv, &spec);
    cost::ObjectiveResult full;
    (void)tune::EvaluateGains(setup->objective(), spec, true, &full);
    return full.goals;
  };
  for (int i : {0, 1}) {
    const auto& r = rows[static_cast<std::size_t>(i)];
    ASSERT_TRUE(r.evaluated);
    EXPECT_EQ(r.parameter, space.parameters()[static_cast<std::size_t>(i)].name);
    const double v = x[i], step = kSensitivityStep;
    const double hi = i == 0 ? v : v * (1.0 + step), lo = v * (1.0 - step);
    const auto up = goals_at(i, hi), down = goals_at(i, lo);
    ASSERT_EQ(r.goals.size(), up.size());
    for (std::size_t k = 0; k < up.size(); ++k) {
      // The same simulations in the same order: equal to the last bit.
      EXPECT_EQ(r.goals[k].per_step, (up[k].normalized - down[k].normalized) * (step * v) / (hi - lo))
          << r.parameter << " " << r.goals[k].metric;
      EXPECT_EQ(r.goals[k].metric, up[k].metric);
    }
  }
}

}  // namespace
}  // namespace quadtune::app
