#include "cost/run.h"

#include "sim/trace.h"

namespace quadtune::cost {

RunOutput RunScenario(const model::Airframe& airframe, const control::Controller& controller,
                      const scenario::Scenario& scenario, const sim::SimulationOptions& options,
                      const MetricsOptions& metrics_options, std::int64_t trace_decimation) {
  const sim::ClosedLoop loop(airframe, controller, scenario);
  MetricsAccumulator metrics(loop.plant_airframe(), metrics_options);
  RunOutput out;
  if (trace_decimation > 0) {
    sim::TraceRecorder trace(trace_decimation);
    sim::ObserverList both({&metrics, &trace});
    out.sim = sim::Simulate(loop, options, &both);
    out.trace = trace.samples();
  } else {
    out.sim = sim::Simulate(loop, options, &metrics);
  }
  out.metrics = metrics.Finish(out.sim);
  return out;
}

}  // namespace quadtune::cost
