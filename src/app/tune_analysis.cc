#include "app/tune_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tune/problem_objective.h"

namespace quadtune::app {

std::vector<const tune::EvaluationRecord*> ParetoFront(const std::vector<tune::EvaluationRecord>& h) {
  std::vector<const tune::EvaluationRecord*> front;
  for (const auto& a : h) {
    const std::size_t n = a.evaluation.pareto.size();
    if (!a.evaluation.feasible || n < 3) continue;
    bool dominated = false;
    for (const auto& b : h) {
      if (!b.evaluation.feasible || b.evaluation.pareto.size() != n || &a == &b) continue;
      bool all_le = true, any_lt = false;
      for (std::size_t k = 0; k < n; ++k) {
        all_le = all_le && b.evaluation.pareto[k] <= a.evaluation.pareto[k];
        any_lt = any_lt || b.evaluation.pareto[k] < a.evaluation.pareto[k];
      }
      if (all_le && any_lt) {
        dominated = true;
        break;
      }
    }
    bool duplicate = false;
    for (const auto* f : front) duplicate = duplicate || f->evaluation.pareto == a.evaluation.pareto;
    if (!dominated && !duplicate) front.push_back(&a);
  }
  std::stable_sort(front.begin(), front.end(), [](const auto* a, const auto* b) {
    return a->evaluation.pareto[0] < b->evaluation.pareto[0];
  });
  return front;
}

std::vector<ConvergencePoint> Convergence(const std::vector<tune::EvaluationRecord>& history) {
  std::vector<ConvergencePoint> out;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& r : history) {
    if (r.evaluation.feasible && r.evaluation.cost < best) {
      best = r.evaluation.cost;
      out.push_back({r.start, r.index, r.stage, best});
    }
  }
  return out;
}

std::vector<ParameterSensitivity> GoalSensitivities(const cost::ObjectiveProblem& objective,
                                                    const control::ControllerSpec& base,
                                                    const tune::SearchSpace& space,
                                                    const Eigen::VectorXd& best_x, double step) {
  std::vector<ParameterSensitivity> rows;
  for (int i = 0; i < space.size(); ++i) {
    const auto& q = space.parameters()[static_cast<std::size_t>(i)];
    const double x = best_x[i];
    const double hi = std::min(q.max, x * (1.0 + step));
    const double lo = std::max(q.min, x * (1.0 - step));
    ParameterSensitivity row{q.name, x, step, {}, false};
    if (!(hi > lo)) {
      rows.push_back(row);
      continue;
    }
    auto goals_at = [&](double v) {
      Eigen::VectorXd xv = best_x;
      xv[i] = v;
      control::ControllerSpec spec = base;
      space.Apply(xv, &spec);
      cost::ObjectiveResult full;
      (void)tune::EvaluateGains(objective, spec, true, &full);
      return full.goals;
    };
    const auto up = goals_at(hi), down = goals_at(lo);
    for (std::size_t k = 0; k < up.size() && k < down.size(); ++k) {
      // Per +step of the gain: the difference scaled from the actual (possibly one-sided) span.
      const double per_step = (up[k].normalized - down[k].normalized) * (step * x) / (hi - lo);
      row.goals.push_back({up[k].metric, up[k].hard,
                           std::isfinite(per_step) ? per_step : std::numeric_limits<double>::quiet_NaN()});
    }
    row.evaluated = true;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace quadtune::app
