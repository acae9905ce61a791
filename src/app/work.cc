#include "app/work.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "common/errors.h"

namespace quadtune::app {

namespace {
std::string Fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
}  // namespace

double StepsPerRunAtLeast(const sim::SimulationOptions& s) {
  // RK4 takes `step`; Dormand-Prince at most max_step. The sampled loop integrates each hold
  // period on its own, in at least one step (RK4: ceil(period / step) substeps).
  double longest = s.integrator == sim::IntegratorType::kDopri5 ? s.max_step : s.step;
  if (s.loop == sim::LoopType::kSampled) longest = std::min(longest, s.control_period);
  if (!(longest > 0.0) || !(s.duration > 0.0)) return 1.0;  // refused by validation anyway
  const double steps = std::ceil(s.duration / longest);
  return std::max(1.0, std::min(steps, static_cast<double>(s.max_steps)));
}

WorkEstimate EstimateWork(const problem::Problem& p, double repeats, const std::string& what,
                          int scenario_count) {
  WorkEstimate w;
  const double scenarios = std::max(
      1.0, scenario_count >= 0 ? scenario_count : static_cast<double>(p.scenarios.size()));
  w.runs = std::max(1.0, repeats) * scenarios;
  w.steps_per_run = StepsPerRunAtLeast(p.simulation);
  w.steps = w.runs * w.steps_per_run;
  w.how = what + " x " + Fmt("%.0f", scenarios) + " scenario" + (scenarios == 1.0 ? "" : "s");
  return w;
}

double TunerEvaluations(const tune::TunerOptions& options) {
  double total = 1.0;  // the initial point
  for (const tune::StageOptions& s : options.stages) total += s.evaluations;
  return total;
}

void RefuseAbsurdWork(const WorkEstimate& w, const std::string& command) {
  if (w.steps <= kMaxWorkSteps) return;
  // 0.8 us per RK4 step of the 23-state loop, one core (the README's speed table).
  constexpr double kSecondsPerStep = 0.8e-6;
  const double days = w.steps * kSecondsPerStep / 86400.0;
  throw InputError(command + ": this request is at least " + Fmt("%.3g", w.steps) +
                   " integrator steps (" + w.how + " x " + Fmt("%.3g", w.steps_per_run) +
                   " steps per run), about " + Fmt("%.3g", days) +
                   " days of one core; at most " + Fmt("%.0e", kMaxWorkSteps) +
                   " are accepted. Lower the budget or the number of members, shorten "
                   "simulation.duration, or lengthen simulation.step");
}

}  // namespace quadtune::app
