#include "tune/problem_objective.h"

#include <omp.h>

#include <nlohmann/json.hpp>

namespace quadtune::tune {

std::vector<double> StructuralConstraints(const control::ControllerSpec& spec) {
  std::vector<double> g;
  if (spec.type != "dob_dsc") return g;
  const control::DobDscGains& k = spec.dob_dsc;
  for (int i = 0; i < 3; ++i) g.push_back(0.5 - k.K1[i]);
  for (int i = 0; i < 3; ++i) g.push_back(0.5 - k.K2[i]);
  for (int i = 0; i < 3; ++i) g.push_back(-k.K3[i]);
  for (int i = 0; i < 3; ++i) g.push_back(0.5 - k.L1[i]);
  for (int i = 0; i < 3; ++i) g.push_back(0.5 - k.L2[i]);
  return g;
}

std::vector<std::string> StructuralConstraintNames(const control::ControllerSpec& spec) {
  std::vector<std::string> n;
  if (spec.type != "dob_dsc") return n;
  for (const char* b : {"K1 > 1/2", "K2 > 1/2", "K3 > 0", "L1 > 1/2", "L2 > 1/2"}) {
    for (int i = 0; i < 3; ++i) n.push_back(std::string(b) + " [" + std::to_string(i) + "]");
  }
  return n;
}

Evaluation EvaluateGains(const cost::ObjectiveProblem& p, const control::ControllerSpec& spec,
                         bool parallel, cost::ObjectiveResult* full) {
  Evaluation e;
  const auto controller = control::MakeController(spec, p.airframe);
  const int n = static_cast<int>(p.scenarios.size());
  std::vector<cost::ScenarioOutcome> outcomes(static_cast<std::size_t>(n));
  // Scenario i writes outcomes[i]; the aggregation afterwards runs in scenario order, so the
  // result is the same for any thread count.
  const bool par = parallel && n > 1 && !omp_in_parallel();
#pragma omp parallel for schedule(dynamic, 1) if (par)
  for (int i = 0; i < n; ++i) {
    outcomes[static_cast<std::size_t>(i)] = cost::EvaluateScenario(
        p.airframe, *controller, p.scenarios[static_cast<std::size_t>(i)], p.simulation, p.metrics);
  }
  cost::ObjectiveResult r = cost::Aggregate(std::move(outcomes), p.objective);
  e.cost = r.cost;
  e.constraints = r.constraints;
  const std::vector<double> structural = StructuralConstraints(spec);
  e.constraints.insert(e.constraints.end(), structural.begin(), structural.end());
  e.feasible = r.feasible && std::all_of(structural.begin(), structural.end(),
                                         [](double g) { return g < 0.0; });
  e.residuals = r.residuals;
  // Pareto objectives: worst steady RMSE, worst peak |tau| over axes, worst peak thrust.
  double rmse = 0.0, tau = 0.0, thrust = 0.0;
  for (const auto& s : r.scenarios) {
    rmse = std::max(rmse, cost::GoalMetricValue(s.metrics, "rmse_steady"));
    tau = std::max(tau, cost::GoalMetricValue(s.metrics, "torque_abs_max"));
    thrust = std::max(thrust, cost::GoalMetricValue(s.metrics, "thrust_max"));
  }
  e.pareto = {rmse, tau, thrust};
  nlohmann::json goals = nlohmann::json::array();
  for (const auto& g : r.goals) {
    goals.push_back({{"metric", g.metric}, {"value", g.value}, {"target", g.target},
                     {"normalized", g.normalized}, {"hard", g.hard}, {"met", g.met}});
  }
  e.detail = nlohmann::json{{"goals", goals}, {"failed_runs", r.failed_runs}}.dump();
  if (full != nullptr) *full = std::move(r);
  return e;
}

ObjectiveFn MakeProblemObjective(const cost::ObjectiveProblem& problem,
                                 const control::ControllerSpec& base, const SearchSpace& space) {
  return [&problem, base, space](const Eigen::VectorXd& x, bool parallel_ok) {
    control::ControllerSpec spec = base;
    space.Apply(x, &spec);
    return EvaluateGains(problem, spec, parallel_ok);
  };
}

}  // namespace quadtune::tune
