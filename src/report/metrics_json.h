// JSON form of run metrics (metrics.json). Keys are stable; see README "Outputs".
#pragma once

#include <string>
#include <vector>

#include "cost/metrics.h"

namespace quadtune::report {

struct ScenarioMetrics {
  std::string scenario;
  cost::Metrics metrics;
  std::int64_t rhs_evaluations = 0;
  std::int64_t steps = 0;
};

/// metrics.json: top-level keys are the first scenario's metrics (the stable keys of the
/// simulate command), `scenarios` lists every scenario's, `problem` and `version` say what
/// produced them. Undefined values (a run that stopped before the window) are null.
[[nodiscard]] std::string MetricsJson(const std::string& problem_name,
                                      const std::string& controller,
                                      const std::vector<ScenarioMetrics>& runs);

}  // namespace quadtune::report
