#include "tune/problem_objective.h"

#include <omp.h>

#include <cstdio>
#include <limits>
#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "certify/goal.h"
#include "cluster/cluster.h"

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

std::vector<ValidationError> StructuralBoxErrors(const control::ControllerSpec& spec,
                                                 const SearchSpace& space,
                                                 const std::string& prefix) {
  std::vector<ValidationError> errors;
  if (spec.type != "dob_dsc") return errors;
  // Each condition is gain > bound; its smallest value over the box is the parameter's min
  // (tuned) or the fixed value.
  struct Condition {
    const char* block;
    double bound;
    bool strict_zero;
  };
  for (const Condition c : {Condition{"K1", 0.5, false}, Condition{"K2", 0.5, false},
                            Condition{"K3", 0.0, true}, Condition{"L1", 0.5, false},
                            Condition{"L2", 0.5, false}}) {
    control::ControllerSpec low = spec;
    for (const auto& p : space.parameters()) {
      if (p.block != c.block) continue;
      Eigen::VectorXd x = space.Extract(low);
      for (int i = 0; i < space.size(); ++i) {
        if (&space.parameters()[static_cast<std::size_t>(i)] == &p) x[i] = p.min;
      }
      space.Apply(x, &low);
    }
    for (const auto& b : control::GainBlocks(&low)) {
      if (b.name != c.block) continue;
      // One error per block and kind (tuned or fixed), naming every entry that fails.
      for (const bool want_tuned : {true, false}) {
        std::string entries;
        double lowest = std::numeric_limits<double>::infinity();
        for (int i = 0; i < b.size; ++i) {
          if (b.data[i] > c.bound) continue;
          bool tuned = false;
          for (const auto& p : space.parameters())
            tuned = tuned || (p.block == c.block &&
                              std::find(p.components.begin(), p.components.end(), i) !=
                                  p.components.end());
          if (tuned != want_tuned) continue;
          entries += (entries.empty() ? "" : ", ") + std::to_string(i);
          lowest = std::min(lowest, b.data[i]);
        }
        if (entries.empty()) continue;
        char value[32];
        std::snprintf(value, sizeof value, "%.10g", lowest);
        errors.push_back(
            {.key_path = prefix + c.block + (want_tuned ? ".min" : ""),
             .message = std::string("Theorem 1 needs ") + c.block + " > " + (c.strict_zero ? "0" : "1/2") +
                        " (" + c.block + "* = " + c.block + (c.strict_zero ? "" : " - I/2") + " > 0 in (32)); " +
                        (want_tuned ? "the search box admits " : "the fixed gain is ") + value +
                        (entries.find(',') != std::string::npos ? " for entries " : " for entry ") + entries +
                        (want_tuned ? ": raise min above " + std::string(c.strict_zero ? "0" : "0.5") : "")});
      }
    }
  }
  return errors;
}

Evaluation EvaluateGains(const cost::ObjectiveProblem& p, const control::ControllerSpec& spec,
                         bool parallel, cost::ObjectiveResult* full,
                         const certify::CertificateGoal* certificate) {
  Evaluation e;
  const auto controller = control::MakeController(spec, p.airframe);
  const int n = static_cast<int>(p.scenarios.size());
  std::vector<cost::ScenarioOutcome> outcomes(static_cast<std::size_t>(n));
  // Scenario i writes outcomes[i]; the aggregation afterwards runs in scenario order, so the
  // result is the same for any thread count.
  const bool par = parallel && n > 1 && !omp_in_parallel();
  auto run = [&](int begin, int end, cost::ScenarioOutcome* out) {
#pragma omp parallel for schedule(dynamic, 1) if (par && end - begin > 1)
    for (int i = begin; i < end; ++i) {
      out[i - begin] = cost::EvaluateScenario(p.airframe, *controller,
                                              p.scenarios[static_cast<std::size_t>(i)],
                                              p.simulation, p.metrics);
    }
  };
  if (n > 1 && cluster::Splittable()) {
    // Every rank of the job evaluates these gains at this point (a ReplicatedScope: a search
    // step of tune or stress). The scenarios -- robust tuning's members among them -- are split
    // over the ranks and their outcomes gathered bit for bit, so the aggregation below sees
    // what one process would compute.
    const std::vector<std::string> all = cluster::MapBlocks(n, "scenarios", [&](long long first, long long last) {
      std::vector<cost::ScenarioOutcome> part(static_cast<std::size_t>(last - first));
      run(static_cast<int>(first), static_cast<int>(last), part.data());
      std::vector<std::string> bytes;
      for (const auto& o : part) bytes.push_back(cost::PackOutcome(o));
      return bytes;
    });
    for (int i = 0; i < n; ++i) outcomes[static_cast<std::size_t>(i)] = cost::UnpackOutcome(all[static_cast<std::size_t>(i)]);
  } else {
    run(0, n, outcomes.data());
  }
  cost::ObjectiveResult r = cost::Aggregate(std::move(outcomes), p.objective);
  e.cost = r.cost;
  e.constraints = r.constraints;
  e.feasible = r.feasible;
  e.residuals = r.residuals;
  if (p.objective.aggregate == cost::Aggregate::kMax) {
    // The cost is max(0, w_i n_i) over the soft goals (cost/objective.cc): the terms.
    for (std::size_t i = 0; i < r.goals.size(); ++i) {
      if (!r.goals[i].hard) e.terms.push_back(p.objective.goals[i].weight * r.goals[i].normalized);
    }
  }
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
  nlohmann::json detail{{"goals", goals}, {"failed_runs", r.failed_runs}};
  if (certificate != nullptr && spec.type == "dob_dsc") {
    certify::VerifyInput in;
    in.airframe = p.airframe;
    in.gains = spec.dob_dsc;
    in.simulation = p.simulation;
    in.metrics = p.metrics;
    in.scenarios = p.scenarios;
    in.threads = par ? omp_get_max_threads() : 1;
    const certify::GoalOutcome g = certify::EvaluateCertificateGoal(std::move(in), *certificate);
    auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
    nlohmann::json cj = {{"theorem", std::string(certify::ToString(g.theorem))},
                         {"verdict", g.verdict},
                         {"margin", g.margin},
                         {"position_bound", num(g.bound)}};
    if (g.theorem == certify::Theorem::kTheorem1) {
      cj["mu_0"] = num(g.mu_0);
      cj["first_failure"] = g.first_failure;
      // The fourth Pareto objective of a Theorem 1 goal: mu_0.
      e.pareto.push_back(std::isfinite(g.mu_0) ? g.mu_0 : cost::kFailurePenalty);
    }
    if (!g.error.empty()) cj["error"] = g.error;
    e.feasible = e.feasible && g.verdict == "certified";
    e.constraints.push_back(-g.margin);
    detail["certificate"] = cj;
  }
  e.detail = detail.dump();
  if (full != nullptr) *full = std::move(r);
  return e;
}

ObjectiveFn MakeProblemObjective(const cost::ObjectiveProblem& problem,
                                 const control::ControllerSpec& base, const SearchSpace& space,
                                 const certify::CertificateGoal* certificate) {
  return [&problem, base, space, certificate](const Eigen::VectorXd& x, bool parallel_ok) {
    control::ControllerSpec spec = base;
    space.Apply(x, &spec);
    return EvaluateGains(problem, spec, parallel_ok, nullptr, certificate);
  };
}

}  // namespace quadtune::tune
