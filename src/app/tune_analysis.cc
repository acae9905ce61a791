#include "app/tune_analysis.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cluster/cluster.h"
#include "common/bytes.h"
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
  // The runs: gain i at hi, then at lo, for each gain whose span is not empty.
  std::vector<std::pair<int, double>> points;
  std::vector<std::pair<double, double>> spans(static_cast<std::size_t>(space.size()));
  for (int i = 0; i < space.size(); ++i) {
    const auto& q = space.parameters()[static_cast<std::size_t>(i)];
    const double x = best_x[i];
    const double hi = std::min(q.max, x * (1.0 + step));
    const double lo = std::max(q.min, x * (1.0 - step));
    spans[static_cast<std::size_t>(i)] = {lo, hi};
    if (hi > lo) {
      points.emplace_back(i, hi);
      points.emplace_back(i, lo);
    }
  }
  // Independent runs: split over the ranks of an MPI job when every rank is here alike
  // (cluster::Splittable), each run's normalised goals gathered bit for bit.
  auto evaluate = [&](long long begin, long long end) {
    std::vector<std::string> out;
    for (long long k = begin; k < end; ++k) {
      const auto& [i, v] = points[static_cast<std::size_t>(k)];
      Eigen::VectorXd xv = best_x;
      xv[i] = v;
      control::ControllerSpec spec = base;
      space.Apply(xv, &spec);
      cost::ObjectiveResult full;
      (void)tune::EvaluateGains(objective, spec, true, &full);
      ByteWriter w;
      std::vector<double> normalized;
      for (const auto& g : full.goals) normalized.push_back(g.normalized);
      w.Put(normalized);
      out.push_back(w.bytes());
    }
    return out;
  };
  const auto n = static_cast<long long>(points.size());
  const std::vector<std::string> results = cluster::MapBlocks(n, "sensitivity", evaluate);
  auto normalized_at = [&](std::size_t k) {
    std::vector<double> v;
    ByteReader r(results[k]);
    r.Get(&v);
    r.ExpectEnd();
    return v;
  };
  std::size_t next = 0;
  for (int i = 0; i < space.size(); ++i) {
    const auto& q = space.parameters()[static_cast<std::size_t>(i)];
    const double x = best_x[i];
    const auto [lo, hi] = spans[static_cast<std::size_t>(i)];
    ParameterSensitivity row{q.name, x, step, {}, false};
    if (!(hi > lo)) {
      rows.push_back(row);
      continue;
    }
    const std::vector<double> up = normalized_at(next), down = normalized_at(next + 1);
    next += 2;
    const auto& goals = objective.objective.goals;
    for (std::size_t k = 0; k < up.size() && k < down.size() && k < goals.size(); ++k) {
      // Per +step of the gain: the difference scaled from the actual (possibly one-sided) span.
      const double per_step = (up[k] - down[k]) * (step * x) / (hi - lo);
      row.goals.push_back({goals[k].metric, goals[k].hard,
                           std::isfinite(per_step) ? per_step : std::numeric_limits<double>::quiet_NaN()});
    }
    row.evaluated = true;
    rows.push_back(row);
  }
  return rows;
}

}  // namespace quadtune::app
