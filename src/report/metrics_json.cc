#include "report/metrics_json.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace quadtune::report {

namespace {
using nlohmann::ordered_json;

ordered_json Num(double v) { return std::isfinite(v) ? ordered_json(v) : ordered_json(nullptr); }
ordered_json Vec(const Eigen::Vector3d& v) { return {Num(v[0]), Num(v[1]), Num(v[2])}; }

ordered_json MetricsObject(const ScenarioMetrics& r) {
  const cost::Metrics& m = r.metrics;
  ordered_json j;
  j["scenario"] = r.scenario;
  j["status"] = m.status;
  j["message"] = m.message;
  j["sim_seconds"] = Num(m.sim_seconds);
  j["rmse_steady"] = Num(m.rmse_steady);
  j["rmse_steady_axis"] = Vec(m.rmse_steady_axis);
  j["err_max_steady"] = Num(m.err_max_steady);
  j["dtilde_max_steady"] = Vec(m.dtilde_max_steady);
  j["tautilde_max_steady"] = Vec(m.tautilde_max_steady);
  j["thrust_min"] = Num(m.thrust_min);
  j["thrust_max"] = Num(m.thrust_max);
  j["thrust_rms"] = Num(m.thrust_rms);
  j["torque_abs_max"] = Vec(m.torque_abs_max);
  j["torque_rms"] = Vec(m.torque_rms);
  j["tilt_max_deg"] = Num(m.tilt_max_deg);
  j["attitude_error_max"] = Num(m.attitude_error_max);
  j["settling_time_attitude"] = Num(m.settling_time_attitude);
  j["attitude_settled"] = m.attitude_settled;
  j["input_overshoot_thrust"] = Num(m.input_overshoot_thrust);
  j["input_overshoot_torque"] = Vec(m.input_overshoot_torque);
  j["saturation_fraction"] = Num(m.saturation_fraction);
  j["thrust_nonpositive_fraction"] = Num(m.thrust_nonpositive_fraction);
  j["rotor_usage_max"] = Num(m.rotor_usage_max);
  j["rotor_usage_min"] = Num(m.rotor_usage_min);
  if (m.actuation.present) {
    ordered_json a;
    a["unallocated_thrust_max"] = Num(m.actuation.unallocated_thrust_max);
    a["unallocated_thrust_rms"] = Num(m.actuation.unallocated_thrust_rms);
    a["unallocated_torque_max"] = Vec(m.actuation.unallocated_torque_max);
    a["unallocated_torque_rms"] = Vec(m.actuation.unallocated_torque_rms);
    a["limited_fraction"] = Num(m.actuation.limited_fraction);
    ordered_json peak = ordered_json::array();
    for (double v : m.actuation.rotor_peak_usage) peak.push_back(Num(v));
    a["rotor_peak_usage"] = peak;
    j["actuation"] = a;
  }
  j["samples"] = m.samples;
  j["steady_samples"] = m.steady_samples;
  j["integrator_steps"] = r.steps;
  j["rhs_evaluations"] = r.rhs_evaluations;
  return j;
}
}  // namespace

std::string MetricsJson(const std::string& problem_name, const std::string& controller,
                        const std::vector<ScenarioMetrics>& runs) {
  ordered_json j;
  if (!runs.empty()) j = MetricsObject(runs.front());
  j["problem"] = problem_name;
  j["controller"] = controller;
  j["version"] = QUADTUNE_VERSION;
  ordered_json list = ordered_json::array();
  for (const auto& r : runs) list.push_back(MetricsObject(r));
  j["scenarios"] = list;
  return j.dump(2) + "\n";
}

}  // namespace quadtune::report
