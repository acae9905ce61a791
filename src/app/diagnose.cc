#include "app/diagnose.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "cost/objective.h"
#include "model/rotors.h"
#include "tune/problem_objective.h"
#include "tune/search_space.h"
#include "scenario/reference.h"

namespace quadtune::app {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

std::string Num(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : (v < 0 ? "-inf" : "nan");
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

std::string Vec(const Eigen::Vector3d& v) { return "[" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) + "]"; }

/// Torque authority about hover: the largest |tau_k| (k = x, y, z) the minimum-norm allocation
/// (A2) can give with the thrust held at m g and the other torques zero, before any rotor leaves
/// [w_min^2, w_max^2]; the smaller of the two signs.
struct Authority {
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();  // [N m]
  double hover_speed_share = 0.0;                    // max_i w_h,i / w_max,i
  bool hover_inside = true;
};

Authority TorqueAuthority(const model::Airframe& a) {
  Authority out;
  const model::Allocator alloc(a.Rotors());
  const model::RotorVector w2h = alloc.Unconstrained(Eigen::Vector4d(a.HoverThrust(), 0, 0, 0));
  const model::RotorVector& lo = alloc.lower();
  const model::RotorVector& hi = alloc.upper();
  for (Eigen::Index i = 0; i < w2h.size(); ++i) {
    out.hover_speed_share = std::max(out.hover_speed_share, std::sqrt(std::max(0.0, w2h[i]) / hi[i]));
    if (w2h[i] < lo[i] || w2h[i] > hi[i]) out.hover_inside = false;
  }
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector4d e = Eigen::Vector4d::Zero();
    e[k + 1] = 1.0;
    const model::RotorVector d = alloc.Unconstrained(e);  // w^2 per unit torque
    double up = std::numeric_limits<double>::infinity(), down = up;
    for (Eigen::Index i = 0; i < d.size(); ++i) {
      if (d[i] > 0.0) {
        up = std::min(up, (hi[i] - w2h[i]) / d[i]);
        down = std::min(down, (w2h[i] - lo[i]) / d[i]);
      } else if (d[i] < 0.0) {
        up = std::min(up, (lo[i] - w2h[i]) / d[i]);
        down = std::min(down, (w2h[i] - hi[i]) / d[i]);
      }
    }
    out.torque[k] = out.hover_inside ? std::max(0.0, std::min(up, down)) : 0.0;
  }
  return out;
}

double TiltOf(const Eigen::Vector3d& q) { return std::acos(std::clamp(std::cos(q[0]) * std::cos(q[1]), -1.0, 1.0)); }

/// The attitude a vehicle flying the reference needs at one time: roll and pitch of the thrust
/// direction a_r + g e3 - d (the model of (1)) for the reference yaw, Z-Y-X Euler angles as
/// R(q) of the plant.
Eigen::Vector3d AttitudeFor(const Eigen::Vector3d& f, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  const double fx = c * f[0] + s * f[1], fy = -s * f[0] + c * f[1];  // Rz(-psi) f
  const double theta = std::atan2(fx, f[2]);
  const double phi = std::atan2(-fy, std::hypot(fx, f[2]));
  return {phi, theta, psi};
}

}  // namespace

Diagnosis Diagnose(const problem::Problem& problem) {
  Diagnosis out;
  const model::Airframe& a = problem.airframe;
  const double tw = a.MaxThrust() / a.HoverThrust();
  const Authority auth = TorqueAuthority(a);
  out.airframe.push_back({"thrust_to_weight", tw, "", "sum b w_max^2 / (m g)"});
  out.airframe.push_back({"max_thrust", a.MaxThrust(), "N", "sum b w_max^2"});
  out.airframe.push_back({"hover_speed_share", auth.hover_speed_share, "of w_max",
                          "largest rotor's hover speed over its limit (minimum-norm allocation)"});
  const Eigen::Vector3d accel = auth.torque.cwiseQuotient(a.J);
  for (int k = 0; k < 3; ++k) {
    static const char* const kAxis[] = {"roll", "pitch", "yaw"};
    out.airframe.push_back({std::string(kAxis[k]) + "_torque_authority", auth.torque[k], "N m",
                            "about hover with the thrust held, before a rotor saturates (" + Num(accel[k]) +
                                " rad/s^2 over J)"});
  }
  if (tw < kMinThrustToWeight) {
    out.warnings.push_back({"airframe", "thrust-to-weight " + Num(tw) + " is below " + Num(kMinThrustToWeight) +
                                            ": little thrust is left to climb and reject gusts; a larger "
                                            "rotor_speed_max or lift_coefficient, or less mass"});
  }
  if (auth.hover_speed_share > kMaxHoverSpeedShare) {
    out.warnings.push_back({"airframe", "the rotors hover at " + Num(100 * auth.hover_speed_share) +
                                            "% of their speed limit (more than " + Num(100 * kMaxHoverSpeedShare) +
                                            "%): attitude control will saturate them"});
  }

  // The tuning section against the problem's own gains: what `tune` refuses unless --gains
  // brings other gains.
  if (problem.tuning.present && !problem.tuning.parameters.empty()) {
    const tune::SearchSpace space(problem.tuning.parameters);
    if (space.Validate(problem.controller, "tuning.gains.").empty()) {
      const Eigen::VectorXd x0 = space.Extract(problem.controller);
      for (int i = 0; i < space.size(); ++i) {
        const tune::Parameter& q = space.parameters()[static_cast<std::size_t>(i)];
        if (x0[i] < q.min || x0[i] > q.max) {
          out.warnings.push_back({"tuning.gains." + q.block, "the problem's " + q.name + " = " + Num(x0[i]) +
                                                                 " lies outside the box [" + Num(q.min) + ", " +
                                                                 Num(q.max) + "]: tune refuses to start there "
                                                                 "(widen the box, change the gain, or tune with --gains)"});
        }
      }
      for (const ValidationError& e : tune::StructuralBoxErrors(problem.controller, space, "tuning.gains.")) {
        if (!e.key_path.ends_with(".min")) out.warnings.push_back({e.key_path, e.message + ": tune refuses it"});
      }
    }
  }

  const double dt_sample = problem.simulation.sample_period;
  const double T = problem.simulation.duration;
  const double tilt_limit_deg = problem.simulation.tilt_limit * kDeg;
  for (std::size_t si = 0; si < problem.scenarios.size(); ++si) {
    const scenario::Scenario& sc = problem.scenarios[si];
    const std::string key = "scenarios[" + std::to_string(si) + "]";
    ScenarioDiagnosis sd;
    sd.name = sc.name;
    const model::Airframe plant = scenario::PlantAirframe(a, sc);
    const double thrust_per_mass = plant.MaxThrust() / plant.m;  // [m/s^2]
    const Authority plant_auth = TorqueAuthority(plant);
    const Eigen::Vector3d e3(0, 0, 1);

    // The start: the reference at t = 0 against the initial state.
    const scenario::ReferenceSample r0 = sc.reference.Sample(0.0);
    const Eigen::Vector3d f0 = r0.a + plant.g * e3 - sc.d.Value(0.0);
    const Eigen::Vector3d q_needed = AttitudeFor(f0, r0.psi);
    const double dp = (sc.initial.p - r0.p).norm(), dv = (sc.initial.p_dot - r0.v).norm();
    sd.quantities.push_back({"start_position_offset", dp, "m",
                             "p_r(0) = " + Vec(r0.p) + ", initial p = " + Vec(sc.initial.p) + ": " + Num(dp) + " m apart"});
    sd.quantities.push_back({"start_velocity_offset", dv, "m/s",
                             "p_r'(0) = " + Vec(r0.v) + ", initial p' = " + Vec(sc.initial.p_dot) + ": " + Num(dv) +
                                 " m/s apart"});
    sd.quantities.push_back({"reference_start_tilt", TiltOf(q_needed) * kDeg, "deg",
                             "roll, pitch the start needs " + Num(q_needed[0] * kDeg) + ", " + Num(q_needed[1] * kDeg) +
                                 " deg; the initial tilt is " + Num(TiltOf(sc.initial.q) * kDeg) + " deg"});
    if (dv > kMaxStartSpeedOffset) {
      out.warnings.push_back(
          {key + ".initial_state.p_dot",
           "'" + sc.name + "': the reference starts at " + Vec(r0.v) + " m/s and the vehicle at " + Vec(sc.initial.p_dot) +
               " m/s (" + Num(dv) + " m/s apart): the first second is a catch-up that can saturate the rotors and "
               "fail every hard goal. Start in flight (a hand-over): p_dot: " + Vec(r0.v) + ", q_deg: " +
               Vec(Eigen::Vector3d(q_needed[0] * kDeg, q_needed[1] * kDeg, r0.psi * kDeg)) +
               ", or use a reference that starts at rest"});
    }
    if (dp > kMaxStartPositionOffset) {
      out.warnings.push_back({key + ".initial_state.p", "'" + sc.name + "': the vehicle starts " + Num(dp) +
                                                             " m from the reference's start " + Vec(r0.p) +
                                                             ": a large first step; intended?"});
    }

    // Peaks over the horizon, on the sample grid (a subsample if too fine).
    const double steps = std::ceil(T / dt_sample);
    const int n = static_cast<int>(std::min<double>(steps + 1.0, kMaxDiagnosisSamples));
    double f_peak = 0.0, tilt_peak = 0.0, t_f = 0.0, t_tilt = 0.0;
    Eigen::Vector3d tau_peak = Eigen::Vector3d::Zero();
    for (int k = 0; k < n; ++k) {
      const double t = n > 1 ? T * k / (n - 1) : 0.0;
      const scenario::ReferenceSample r = sc.reference.Sample(t);
      const Eigen::Vector3d f = r.a + plant.g * e3 - sc.d.Value(t);
      if (f.norm() > f_peak) {
        f_peak = f.norm();
        t_f = t;
      }
      const double tilt = std::atan2(f.head<2>().norm(), f[2]);
      if (tilt > tilt_peak) {
        tilt_peak = tilt;
        t_tilt = t;
      }
      tau_peak = tau_peak.cwiseMax(sc.tau_d.Value(t).cwiseAbs());
    }
    const std::string grid = n < steps + 1.0 ? " (on " + std::to_string(n) + " points, a subsample of the grid)" : "";
    sd.quantities.push_back({"peak_specific_thrust", f_peak, "m/s^2",
                             "max ||p_r'' + g e3 - d|| at t = " + Num(t_f) + " s; the rotors give " +
                                 Num(thrust_per_mass) + " m/s^2 (" + Num(100 * f_peak / thrust_per_mass) + "%)" + grid});
    sd.quantities.push_back({"peak_tilt_needed", tilt_peak * kDeg, "deg",
                             "at t = " + Num(t_tilt) + " s; tilt limit " + Num(tilt_limit_deg) + " deg"});
    const Eigen::Vector3d accel_auth = plant_auth.torque.cwiseQuotient(plant.J);
    sd.quantities.push_back({"peak_disturbance_torque", tau_peak.maxCoeff(), "rad/s^2",
                             "per axis " + Vec(tau_peak) + " rad/s^2 against an authority of " + Vec(accel_auth) +
                                 " rad/s^2"});
    if (f_peak > kMaxThrustShare * thrust_per_mass) {
      out.warnings.push_back({key + ".reference",
                              "'" + sc.name + "': the mission needs " + Num(f_peak) + " m/s^2 of specific thrust at t = " +
                                  Num(t_f) + " s, " + Num(100 * f_peak / thrust_per_mass) +
                                  "% of the rotors' " + Num(thrust_per_mass) + " m/s^2 (more than " +
                                  Num(100 * kMaxThrustShare) + "%): expect saturation; a slower or smaller path"});
    }
    if (tilt_peak * kDeg > tilt_limit_deg - kTiltLimitMarginDeg) {
      out.warnings.push_back({key + ".reference", "'" + sc.name + "': the mission needs a tilt of " +
                                                      Num(tilt_peak * kDeg) + " deg, within " +
                                                      Num(kTiltLimitMarginDeg) + " deg of the tilt limit " +
                                                      Num(tilt_limit_deg) + " deg"});
    }
    if (!plant_auth.hover_inside) {
      out.warnings.push_back({key, "'" + sc.name + "': the plant this scenario flies cannot hover inside its rotor "
                                                   "limits (its scaled rotors or mass): no torque authority is left"});
    }
    for (int k = 0; k < 3 && plant_auth.hover_inside; ++k) {
      if (tau_peak[k] > kMaxDisturbanceTorqueShare * accel_auth[k]) {
        out.warnings.push_back({key + ".torque_disturbance",
                                "'" + sc.name + "': the disturbance torque on axis " + std::string(1, "xyz"[k]) +
                                    " reaches " + Num(tau_peak[k]) + " rad/s^2, " +
                                    Num(100 * tau_peak[k] / accel_auth[k]) +
                                    "% of the rotors' authority about hover (" + Num(accel_auth[k]) +
                                    " rad/s^2; an _Nm key of torque_disturbance is divided by J)"});
      }
    }
    out.scenarios.push_back(std::move(sd));
  }
  return out;
}

std::vector<std::string> ExplainInfeasible(const problem::Problem& problem, const cost::ObjectiveResult& tuned,
                                           const std::string& certificate_failure) {
  std::vector<std::string> out;
  if (tuned.feasible && certificate_failure.empty()) return out;
  for (const cost::ScenarioOutcome& s : tuned.scenarios) {
    if (s.metrics.status != "ok") {
      out.push_back("scenario '" + s.scenario + "': the run stopped at t = " + Num(s.metrics.sim_seconds) + " s of " +
                    Num(problem.simulation.duration) + " (" + s.metrics.status + (s.metrics.message.empty() ? "" : ": " + s.metrics.message) +
                    "): its goals are not evaluated and count as failed");
    }
  }
  for (const cost::GoalValue& g : tuned.goals) {
    if (!g.hard || g.met) continue;
    for (const cost::ScenarioOutcome& s : tuned.scenarios) {
      if (s.metrics.status != "ok") continue;  // said above: its goals are not evaluated
      const double v = cost::GoalMetricValue(s.metrics, g.metric);
      if (std::isfinite(v) && v <= g.target) continue;
      std::string line = "hard goal " + g.metric + " fails in scenario '" + s.scenario + "': " + Num(v) +
                         " against the target " + Num(g.target) +
                         (std::isfinite(v) && g.target > 0 ? " (" + Num(v / g.target) + " times)" : "");
      if (g.metric == "saturation_fraction" && std::isfinite(s.metrics.saturation_first_time)) {
        line += "; saturated from t = " + Num(s.metrics.saturation_first_time) + " s to t = " +
                Num(s.metrics.saturation_last_time) + " s (" +
                Num(s.metrics.saturation_fraction * static_cast<double>(s.metrics.samples)) + " samples)";
        if (s.metrics.saturation_last_time <= 0.1 * problem.simulation.duration) {
          line += ", all in the first tenth of the run: a start transient";
        }
      }
      out.push_back(line);
    }
  }
  if (!certificate_failure.empty()) out.push_back("hard goal certificate: " + certificate_failure);
  if (out.empty()) {
    out.push_back("every hard goal holds at the least-violating point, yet no evaluated point was feasible: a "
                  "closed-loop run failed at the points the search tried; see tune.json's stages");
  }
  const Diagnosis d = Diagnose(problem);
  if (!d.warnings.empty()) {
    out.push_back("what quadtune check sees that would change it:");
    for (const Warning& w : d.warnings) out.push_back("  " + w.key_path + ": " + w.message);
  } else {
    out.push_back("quadtune check sees no pitfall in the set-up; what else would change it: a wider box for "
                  "the gains that sit at a bound (tune.json parameters), a larger --budget, a milder mission "
                  "or disturbance, or a hard goal's target if it is stricter than needed");
  }
  return out;
}

std::string FormatDiagnosis(const Diagnosis& d) {
  std::string s = "# Derived quantities (quadtune check; algebra on the problem, nothing flown):\n";
  auto line = [&s](const Quantity& q, const std::string& indent) {
    s += "#" + indent + q.name + ": " + Num(q.value) + (q.unit.empty() ? "" : " " + q.unit) +
         (q.note.empty() ? "" : "  -- " + q.note) + "\n";
  };
  s += "#   airframe:\n";
  for (const Quantity& q : d.airframe) line(q, "     ");
  for (const ScenarioDiagnosis& sd : d.scenarios) {
    s += "#   scenario " + sd.name + ":\n";
    for (const Quantity& q : sd.quantities) line(q, "     ");
  }
  if (d.warnings.empty()) {
    s += "# No pitfall found.\n";
  } else {
    s += "# Warnings (" + std::to_string(d.warnings.size()) + "):\n";
    for (const Warning& w : d.warnings) s += "#   warning: " + w.key_path + ": " + w.message + "\n";
  }
  return s;
}

}  // namespace quadtune::app
