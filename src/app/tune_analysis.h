// What `quadtune tune` derives from a finished search, as typed results (tune.json writes them):
// the Pareto front of the evaluated points, the running best (convergence), and the local
// sensitivity of each goal to each tuned gain around the optimum.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/controller_spec.h"
#include "cost/objective.h"
#include "tune/search_space.h"
#include "tune/tuner.h"

namespace quadtune::app {

/// Feasible, non-dominated evaluations of `history` on their Pareto objectives (rmse, peak
/// torque, peak thrust[, mu_0 when a Theorem 1 goal adds it]); points with equal objectives
/// appear once; sorted by the first objective (stable). Pointers into `history`.
[[nodiscard]] std::vector<const tune::EvaluationRecord*> ParetoFront(
    const std::vector<tune::EvaluationRecord>& history);

struct ConvergencePoint {
  int start = 0, index = 0, stage = 0;
  double best_cost = 0.0;  ///< The best feasible cost so far, after this evaluation.
};
/// The evaluations at which the best feasible cost improved, in history order.
[[nodiscard]] std::vector<ConvergencePoint> Convergence(const std::vector<tune::EvaluationRecord>& history);

/// One goal's sensitivity to one gain: the change of value/target for a +`step` relative
/// change of the gain.
struct GoalSensitivity {
  std::string metric;
  bool hard = false;
  double per_step = 0.0;  ///< NaN when the goal could not be evaluated at both ends.
};
struct ParameterSensitivity {
  std::string parameter;
  double value = 0.0;  ///< The tuned value.
  double step = 0.0;   ///< The relative step.
  /// Empty when the box leaves no room around the value (min = max): nothing was evaluated.
  std::vector<GoalSensitivity> goals;
  bool evaluated = false;
};

/// The relative step of GoalSensitivities: +-1% of the gain, inside the box for any sensible
/// box, and large against the integrators' relative tolerance (dopri5's 1e-5).
inline constexpr double kSensitivityStep = 0.01;

/// For each tuned parameter at `best_x`: the goals evaluated at x (1 +- step), central where
/// the box allows and one-sided at a bound, scaled to a +step change: (up - down) step x /
/// (hi - lo). The certificate goal is left out (a pass/fail constraint with its own margin).
/// Inside a cluster::ReplicatedScope of an MPI job (every rank calling it alike) the runs are
/// split over the ranks; the rows are the same bytes for any number of ranks.
[[nodiscard]] std::vector<ParameterSensitivity> GoalSensitivities(
    const cost::ObjectiveProblem& objective, const control::ControllerSpec& base,
    const tune::SearchSpace& space, const Eigen::VectorXd& best_x, double step = kSensitivityStep);

}  // namespace quadtune::app
