// Work estimates: how many integrator steps a command will take, computed before it starts, so
// that an absurd request (a budget, a horizon or a step a typo made a thousand times too big)
// is refused with its arithmetic instead of running for days.
#pragma once

#include <string>

#include "problem/problem.h"
#include "tune/tuner.h"

namespace quadtune::app {

/// Above this many integrator steps a request is refused: about 3 months of one core at the
/// 0.8 us of one RK4 step of the 23-state loop (README, Speed), or a day of 100 cores. Real
/// workloads are far below it: the largest shipped (a 20 700-member class guarantee) is about
/// 1e9 steps.
inline constexpr double kMaxWorkSteps = 1e13;

/// Integrator steps one run of `s` takes at least: the horizon over the longest step the
/// integrator may take (RK4's step; Dormand-Prince's max_step; the sampled loop's step within
/// a hold period), and never more than max_steps, where a run stops.
[[nodiscard]] double StepsPerRunAtLeast(const sim::SimulationOptions& s);

struct WorkEstimate {
  double runs = 0.0;           ///< Closed-loop runs of the problem's scenarios in all.
  double steps_per_run = 0.0;  ///< At least (StepsPerRunAtLeast).
  double steps = 0.0;          ///< runs * steps_per_run.
  std::string how;             ///< The product in words ("500 evaluations x 3 scenarios").
};

/// `repeats` runs of every scenario of `p` (evaluations, members), described as `what`; of
/// `scenarios` of them when given (simulate --scenario).
[[nodiscard]] WorkEstimate EstimateWork(const problem::Problem& p, double repeats,
                                        const std::string& what, int scenarios = -1);

/// Evaluations a tuner run with `options` may make: the initial point and every stage.
[[nodiscard]] double TunerEvaluations(const tune::TunerOptions& options);

/// InputError naming `command`, the estimate and what to change, when `w` is above
/// kMaxWorkSteps; nothing otherwise.
void RefuseAbsurdWork(const WorkEstimate& w, const std::string& command);

}  // namespace quadtune::app
