#include "cost/objective.h"

#include <algorithm>
#include <cmath>

#include "common/bytes.h"

namespace quadtune::cost {

const std::vector<std::string>& GoalMetricNames() {
  static const std::vector<std::string> names = {
      "rmse_steady",          "err_max_steady",         "thrust_max",
      "torque_abs_max",       "torque_rms",             "input_overshoot_thrust",
      "input_overshoot_torque", "settling_time_attitude", "saturation_fraction",
      "tilt_max_deg",         "thrust_nonpositive_fraction", "rotor_usage_max"};
  return names;
}

double GoalMetricValue(const Metrics& m, const std::string& name) {
  if (m.status != "ok") return kFailurePenalty;
  double v = kFailurePenalty;
  if (name == "rmse_steady") v = m.rmse_steady;
  else if (name == "err_max_steady") v = m.err_max_steady;
  else if (name == "thrust_max") v = m.thrust_max;
  else if (name == "torque_abs_max") v = m.torque_abs_max.maxCoeff();
  else if (name == "torque_rms") v = m.torque_rms.maxCoeff();
  else if (name == "input_overshoot_thrust") v = m.input_overshoot_thrust;
  else if (name == "input_overshoot_torque") v = m.input_overshoot_torque.maxCoeff();
  else if (name == "settling_time_attitude") v = m.settling_time_attitude;
  else if (name == "saturation_fraction") v = m.saturation_fraction;
  else if (name == "tilt_max_deg") v = m.tilt_max_deg;
  else if (name == "thrust_nonpositive_fraction") v = m.thrust_nonpositive_fraction;
  else if (name == "rotor_usage_max") v = m.rotor_usage_max;
  return std::isfinite(v) ? v : kFailurePenalty;
}

std::vector<ValidationError> ObjectiveOptions::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  const auto& names = GoalMetricNames();
  bool any_soft = false;
  for (std::size_t i = 0; i < goals.size(); ++i) {
    const std::string p = prefix + "goals[" + std::to_string(i) + "]";
    const Goal& g = goals[i];
    if (std::find(names.begin(), names.end(), g.metric) == names.end()) {
      std::string valid;
      for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
      errors.push_back({.key_path = p + ".metric",
                        .message = "unknown metric '" + g.metric + "'; valid choices are: " + valid});
    }
    if (!(std::isfinite(g.target) && g.target > 0.0)) {
      errors.push_back({.key_path = p + ".target", .message = "expected a target > 0"});
    }
    if (!(std::isfinite(g.weight) && g.weight > 0.0)) {
      errors.push_back({.key_path = p + ".weight", .message = "expected a weight > 0"});
    }
    any_soft = any_soft || !g.hard;
  }
  if (!any_soft) {
    errors.push_back({.key_path = prefix + "goals",
                      .message = "expected at least one soft goal (hard: false) to minimise"});
  }
  return errors;
}

ScenarioOutcome EvaluateScenario(const model::Airframe& airframe,
                                 const control::Controller& controller,
                                 const scenario::Scenario& scenario,
                                 const sim::SimulationOptions& simulation,
                                 const MetricsOptions& metrics) {
  MetricsOptions m = metrics;
  m.keep_steady_errors = true;
  RunOutput run = RunScenario(airframe, controller, scenario, simulation, m, 0);
  ScenarioOutcome out;
  out.scenario = scenario.name;
  const auto& errors = run.metrics.steady_errors;
  if (run.metrics.status == "ok" && !errors.empty()) {
    // Every stride-th sample, at most kMaxResidualSamples, scaled by 1/sqrt(count) so that
    // |r|^2 is the mean square error on that grid (~ rmse^2).
    const std::size_t stride = (errors.size() + kMaxResidualSamples - 1) / kMaxResidualSamples;
    const std::size_t count = (errors.size() + stride - 1) / stride;
    const double scale = 1.0 / std::sqrt(static_cast<double>(count));
    out.residuals.reserve(3 * count);
    for (std::size_t k = 0; k < errors.size(); k += stride) {
      for (int i = 0; i < 3; ++i) out.residuals.push_back(scale * errors[k][i]);
    }
  }
  run.metrics.steady_errors.clear();
  out.metrics = std::move(run.metrics);
  return out;
}

namespace {

// Every field of Metrics, in declaration order. Both directions go through this one list, so
// a field cannot be written and not read; a field added to Metrics must be added here (the size
// check below fails the build until it is -- a field small enough to fit in padding would not
// change the size: look -- and tests/cost/outcome_bytes_test.cc round-trips a run).
template <class Io, class M>
void Fields(Io& io, M& m) {
  io(m.status), io(m.message), io(m.sim_seconds), io(m.samples), io(m.steady_samples);
  io(m.rmse_steady), io(m.rmse_steady_axis), io(m.err_max_steady), io(m.dtilde_max_steady);
  io(m.tautilde_max_steady), io(m.thrust_min), io(m.thrust_max), io(m.thrust_rms);
  io(m.torque_abs_max), io(m.torque_rms), io(m.tilt_max_deg), io(m.attitude_error_max);
  io(m.settling_time_attitude), io(m.attitude_settled), io(m.input_overshoot_thrust);
  io(m.input_overshoot_torque), io(m.saturation_fraction), io(m.saturation_first_time);
  io(m.saturation_last_time), io(m.thrust_nonpositive_fraction), io(m.rotor_usage_max);
  io(m.rotor_usage_min), io(m.steady_errors), io(m.actuation.present);
  io(m.actuation.unallocated_thrust_max), io(m.actuation.unallocated_thrust_rms);
  io(m.actuation.unallocated_torque_max), io(m.actuation.unallocated_torque_rms);
  io(m.actuation.limited_fraction), io(m.actuation.rotor_peak_usage);
}
// The layout Fields() was written for: 2 strings, 2 vectors, 2 int64, 19 doubles, 8 Vector3d
// and 2 bools (each padded to 8 bytes). A new field changes the size.
static_assert(sizeof(Metrics) == 2 * sizeof(std::string) + 2 * sizeof(std::vector<double>) + 2 * 8 +
                                     8 * (19 + 3 * 8) + 8 + 8,
              "Metrics changed: add the new field to Fields() in cost/objective.cc");

struct Writer {
  ByteWriter* w;
  void operator()(const std::vector<Eigen::Vector3d>& v) const {
    w->Put(static_cast<std::uint64_t>(v.size()));
    for (const auto& e : v) w->Put(e);
  }
  template <class T>
  void operator()(const T& v) const { w->Put(v); }
};
struct Reader {
  ByteReader* r;
  void operator()(std::vector<Eigen::Vector3d>& v) const {
    std::uint64_t n = 0;
    r->Get(&n);
    if (n > r->left() / (3 * sizeof(double))) throw std::logic_error("bytes: a length beyond the end");
    v.resize(static_cast<std::size_t>(n));
    for (auto& e : v) r->Get(&e);
  }
  template <class T>
  void operator()(T& v) const { r->Get(&v); }
};

}  // namespace

std::string PackOutcome(const ScenarioOutcome& o) {
  ByteWriter w;
  w.Put(o.scenario);
  Writer io{&w};
  Fields(io, o.metrics);
  w.Put(o.residuals);
  return w.bytes();
}

ScenarioOutcome UnpackOutcome(const std::string& bytes) {
  ScenarioOutcome o;
  ByteReader r(bytes);
  r.Get(&o.scenario);
  Reader io{&r};
  Fields(io, o.metrics);
  r.Get(&o.residuals);
  r.ExpectEnd();
  return o;
}

ObjectiveResult Aggregate(std::vector<ScenarioOutcome> outcomes, const ObjectiveOptions& o) {
  ObjectiveResult r;
  for (const auto& s : outcomes) {
    if (s.metrics.status != "ok") ++r.failed_runs;
  }
  double soft = 0.0;
  for (const Goal& g : o.goals) {
    GoalValue v{.metric = g.metric, .target = g.target, .hard = g.hard};
    double acc = 0.0;
    for (const auto& s : outcomes) {
      const double x = GoalMetricValue(s.metrics, g.metric);
      acc = (o.over_scenarios == OverScenarios::kWorst) ? std::max(acc, x) : acc + x;
    }
    if (o.over_scenarios == OverScenarios::kMean && !outcomes.empty()) {
      acc /= static_cast<double>(outcomes.size());
    }
    v.value = acc;
    v.normalized = acc / g.target;
    v.met = v.normalized <= 1.0;
    if (g.hard) {
      r.constraints.push_back(v.normalized - 1.0);
    } else {
      const double term = g.weight * v.normalized;
      soft = (o.aggregate == Aggregate::kMax) ? std::max(soft, term) : soft + term;
    }
    r.goals.push_back(v);
  }
  r.cost = soft;
  r.feasible = r.failed_runs == 0 &&
               std::all_of(r.constraints.begin(), r.constraints.end(),
                           [](double c) { return c <= 0.0; });
  for (auto& s : outcomes) {
    r.residuals.insert(r.residuals.end(), s.residuals.begin(), s.residuals.end());
  }
  r.scenarios = std::move(outcomes);
  return r;
}

ObjectiveResult EvaluateObjective(const ObjectiveProblem& p, const control::ControllerSpec& spec) {
  const auto controller = control::MakeController(spec, p.airframe);
  std::vector<ScenarioOutcome> outcomes;
  for (const auto& s : p.scenarios) {
    outcomes.push_back(EvaluateScenario(p.airframe, *controller, s, p.simulation, p.metrics));
  }
  return Aggregate(std::move(outcomes), p.objective);
}

}  // namespace quadtune::cost
