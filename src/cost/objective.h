// Goals and the tuning objective, normalised as in systune: each goal has a target, a goal's
// normalised value is value / target (<= 1 means met). Soft goals are minimised (their
// weighted max or sum); hard goals are constraints value / target - 1 <= 0. Over several
// scenarios a goal takes the worst or the mean scenario value.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "control/controller_spec.h"
#include "cost/metrics.h"
#include "cost/run.h"

namespace quadtune::cost {

/// Value given to every goal of a scenario whose run did not complete: large and finite, so
/// that optimisers keep working and see the failure as very bad.
inline constexpr double kFailurePenalty = 1e6;

/// Residual samples per scenario for least squares (decimated steady-state errors).
inline constexpr std::size_t kMaxResidualSamples = 500;

struct Goal {
  std::string metric;   ///< A key of GoalMetricNames().
  double target = 1.0;  ///< > 0, in the metric's unit.
  double weight = 1.0;  ///< > 0, soft goals only.
  bool hard = false;    ///< A constraint instead of a cost term.
  bool operator==(const Goal&) const = default;
};

enum class Aggregate { kMax, kSum };
enum class OverScenarios { kWorst, kMean };

struct ObjectiveOptions {
  std::vector<Goal> goals;
  Aggregate aggregate = Aggregate::kMax;
  OverScenarios over_scenarios = OverScenarios::kWorst;
  bool operator==(const ObjectiveOptions&) const = default;

  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix) const;
};

/// Metric names a goal can use: rmse_steady, err_max_steady, thrust_max, torque_abs_max,
/// torque_rms, input_overshoot_thrust, input_overshoot_torque, settling_time_attitude,
/// saturation_fraction, tilt_max_deg, thrust_nonpositive_fraction, rotor_usage_max (per-axis
/// metrics: max over axes).
[[nodiscard]] const std::vector<std::string>& GoalMetricNames();
/// Value of metric `name` of a run; kFailurePenalty if the run did not complete or it is NaN.
[[nodiscard]] double GoalMetricValue(const Metrics& m, const std::string& name);

/// One scenario's contribution.
struct ScenarioOutcome {
  std::string scenario;
  Metrics metrics;
  std::vector<double> residuals;  ///< Decimated steady e_p samples, |r|^2 ~ rmse^2.
};

/// A scenario's outcome as bytes and back, every field bit for bit (common/bytes.h): how an
/// outcome computed on another rank of an MPI job reaches the aggregation (tune/problem_objective.cc).
[[nodiscard]] std::string PackOutcome(const ScenarioOutcome& o);
[[nodiscard]] ScenarioOutcome UnpackOutcome(const std::string& bytes);

struct GoalValue {
  std::string metric;
  double value = 0.0;       ///< Worst or mean over scenarios, in the metric's unit.
  double target = 1.0;
  double normalized = 0.0;  ///< value / target.
  bool hard = false;
  bool met = false;         ///< normalized <= 1.
};

struct ObjectiveResult {
  double cost = std::numeric_limits<double>::infinity();  ///< Soft goals aggregated.
  std::vector<double> constraints;  ///< Hard goals: normalized - 1 (<= 0 holds).
  std::vector<GoalValue> goals;     ///< In the order of ObjectiveOptions::goals.
  int failed_runs = 0;              ///< Scenarios whose run did not complete.
  bool feasible = false;            ///< All runs completed and every hard goal holds.
  std::vector<double> residuals;    ///< All scenarios' residuals, stacked in order.
  std::vector<ScenarioOutcome> scenarios;
};

/// Runs one scenario for the objective (keeps the steady errors for residuals).
[[nodiscard]] ScenarioOutcome EvaluateScenario(const model::Airframe& airframe,
                                               const control::Controller& controller,
                                               const scenario::Scenario& scenario,
                                               const sim::SimulationOptions& simulation,
                                               const MetricsOptions& metrics);

/// Combines scenario outcomes (in their order) into the objective. Deterministic.
[[nodiscard]] ObjectiveResult Aggregate(std::vector<ScenarioOutcome> outcomes,
                                        const ObjectiveOptions& options);

/// Everything the objective needs besides the gains.
struct ObjectiveProblem {
  model::Airframe airframe;
  std::vector<scenario::Scenario> scenarios;
  sim::SimulationOptions simulation;
  MetricsOptions metrics;
  ObjectiveOptions objective;
};

/// Sequential evaluation of all scenarios (tune/ evaluates them in parallel).
[[nodiscard]] ObjectiveResult EvaluateObjective(const ObjectiveProblem& problem,
                                                const control::ControllerSpec& spec);

}  // namespace quadtune::cost
