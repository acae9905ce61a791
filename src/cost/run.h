// RunScenario(): one closed-loop run of one scenario, with its metrics and (optionally) its
// decimated trace. The single entry point that simulate, verify, tune and reproduce share.
#pragma once

#include <cstdint>
#include <vector>

#include "control/controller.h"
#include "cost/metrics.h"
#include "scenario/scenario.h"
#include "sim/simulate.h"

namespace quadtune::cost {

struct RunOutput {
  sim::SimulationResult sim;
  Metrics metrics;
  std::vector<sim::Sample> trace;  ///< Every `trace_decimation`-th sample; empty if 0.
};

/// Simulates `scenario` with `controller` on the nominal `airframe` (mass scaled by the
/// scenario). Never throws for numerical trouble: see RunOutput::sim.status.
[[nodiscard]] RunOutput RunScenario(const model::Airframe& airframe,
                                    const control::Controller& controller,
                                    const scenario::Scenario& scenario,
                                    const sim::SimulationOptions& options,
                                    const MetricsOptions& metrics_options,
                                    std::int64_t trace_decimation);

}  // namespace quadtune::cost
