// Writes the resolved problem: every field, defaults included, with round-trip precision.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <sstream>

#include "problem/problem.h"
#include "problem/yaml_reader.h"
#include "problem/tuning_section.h"
#include "problem/uncertainty_section.h"

namespace quadtune::problem {

namespace {

constexpr double kPi = std::numbers::pi;

std::string Num(double v) { return internal::ShortestRoundTrip(v); }

/// The decimal text of a value that the loader stores as `load(x)` of the number x written (a
/// unit conversion: degrees to radians, a rate to a period), chosen so that the loader gets
/// back exactly `stored`: writing Num(inverse(stored)) is not enough, since the two roundings
/// (inverse here, load there) can leave the result an ulp away. The candidates are the doubles
/// next to inverse(stored), each in its shortest of 1 to 17 significant digits; Num of the
/// plain inverse when none loads back exactly (a value the loader cannot produce).
template <typename Load, typename Inverse>
std::string NumThrough(double stored, Load load, Inverse inverse) {
  const double x0 = inverse(stored);
  if (!std::isfinite(x0)) return Num(x0);
  // As ShortestRoundTrip: enough digits for the integer part, so that 500 is not 5e+02.
  const int e10 = x0 == 0.0 ? 0 : static_cast<int>(std::floor(std::log10(std::fabs(x0))));
  for (int digits = e10 >= 0 && e10 < 16 ? e10 + 1 : 1; digits <= 17; ++digits) {
    double x = x0;
    for (int k = 0; k <= 8; ++k) {  // x0, then alternately above and below it
      if (k > 0) {
        x = x0;
        const double toward = (k % 2) ? HUGE_VAL : -HUGE_VAL;
        for (int i = 0; i < (k + 1) / 2; ++i) x = std::nextafter(x, toward);
      }
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.*g", digits, x);
      if (load(std::strtod(buf, nullptr)) == stored) return buf;
    }
  }
  return Num(x0);
}

/// A noise level as its standard deviation in degrees when a short decimal of it (at most 8
/// significant digits: what a user writes) loads back to exactly `variance`, else as the
/// variance itself (exact by construction, and what a file that states variances said).
std::string NoiseLevel(double variance, const char* std_key, const char* var_key) {
  const std::string deg = NumThrough(variance, internal::VarianceFromStdDeg,
                                     [](double v) { return std::sqrt(v) * 180.0 / kPi; });
  const bool short_form = deg.find_first_of("eE") == std::string::npos && deg.size() <= 10;
  if (short_form && internal::VarianceFromStdDeg(std::strtod(deg.c_str(), nullptr)) == variance) {
    return std::string(std_key) + ": " + deg;
  }
  return std::string(var_key) + ": " + Num(variance);
}

template <typename V>
std::string Vec(const V& v) {
  std::string s = "[";
  for (int i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

/// A YAML double-quoted scalar. Line breaks and other control characters are escaped: a raw
/// '\r' or '\n' inside the quotes would be folded into a space when the file is read back.
std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", u);
      out += buf;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

void WriteGains(std::ostream& o, const control::DobDscGains& g, const std::string& indent) {
  o << indent << "K1: " << Vec(g.K1) << "\n";
  o << indent << "K2: " << Vec(g.K2) << "\n";
  o << indent << "K3: " << Vec(g.K3) << "\n";
  o << indent << "L1: " << Vec(g.L1) << "\n";
  o << indent << "L2: " << Vec(g.L2) << "\n";
  o << indent << "Gamma_p: " << Vec(g.Gamma_p) << "\n";
  o << indent << "Gamma1: " << Vec(g.Gamma1) << "\n";
  o << indent << "Gamma2: " << Vec(g.Gamma2) << "\n";
  o << indent << "eps2: " << Num(g.eps2) << "\n";
}

void WriteGains(std::ostream& o, const control::RbSmcGains& g, const std::string& indent) {
  o << indent << "l1: " << Vec(g.l1) << "\n";
  o << indent << "l2: " << Vec(g.l2) << "\n";
  o << indent << "eta: " << Vec(g.eta) << "\n";
  o << indent << "delta_p: " << Num(g.delta_p) << "\n";
  o << indent << "c: " << Vec(g.c) << "\n";
  o << indent << "eps: " << Vec(g.eps) << "\n";
  o << indent << "k: " << Vec(g.k) << "\n";
  o << indent << "delta_a: " << Num(g.delta_a) << "\n";
  o << indent << "omega_n: " << Num(g.omega_n) << "\n";
  o << indent << "zeta: " << Num(g.zeta) << "\n";
}

void WriteController(std::ostream& o, const ControllerSpec& c) {
  o << "controller:\n  type: " << c.type << "\n  gains:\n";
  if (c.type == "rb_smc") {
    const control::RbSmcOptions& opt = c.rb_smc.options;
    WriteGains(o, c.rb_smc, "    ");
    o << "  options:\n    switching: " << control::ToString(opt.switching)
      << "\n    thrust_inversion: " << control::ToString(opt.thrust_inversion)
      << "\n    attitude_derivatives: " << control::ToString(opt.attitude_derivatives) << "\n";
    return;
  }
  WriteGains(o, c.dob_dsc, "    ");
}

std::string Term(const scenario::SinusoidTerm& t) {
  return "{amplitude: " + Num(t.amplitude) + ", omega: " + Num(t.omega) +
         ", phase: " + Num(t.phase) + "}";
}

void WriteSignal(std::ostream& o, const char* name, const scenario::SinusoidSignal& s) {
  o << "      " << name << ":\n        offset: " << Num(s.offset) << "\n        terms: [";
  for (std::size_t i = 0; i < s.terms.size(); ++i) o << (i ? ", " : "") << Term(s.terms[i]);
  o << "]\n";
}

/// A disturbance as the loader stores it: force_disturbance in m/s^2 (`constant`, `amplitude`),
/// torque_disturbance in rad/s^2 with the unit in the key (`constant_rad_s2`,
/// `amplitude_rad_s2`): what the loader keeps of an `_Nm` value is already divided by J, so
/// rad/s^2 is the spelling that reads back bit for bit.
void WriteDisturbance(std::ostream& o, const char* name, const scenario::Disturbance& d, bool torque) {
  const char* constant = torque ? "constant_rad_s2" : "constant";
  const char* amplitude = torque ? "amplitude_rad_s2" : "amplitude";
  o << "    " << name << ":\n";
  o << "      " << constant << ": "
    << Vec(Eigen::Vector3d(d.axes[0].offset, d.axes[1].offset, d.axes[2].offset))
    << "\n      sinusoids: [";
  bool first = true;
  for (int i = 0; i < 3; ++i) {
    for (const auto& t : d.axes[i].terms) {
      o << (first ? "" : ", ") << "{axis: " << static_cast<char>('x' + i)
        << ", " << amplitude << ": " << Num(t.amplitude) << ", omega: " << Num(t.omega)
        << ", phase: " << Num(t.phase) << "}";
      first = false;
    }
  }
  o << "]\n      steps: [";
  for (std::size_t i = 0; i < d.steps.size(); ++i) {
    const auto& s = d.steps[i];
    o << (i ? ", " : "") << "{time: " << Num(s.time) << ", rise_time: " << Num(s.rise_time)
      << ", value: " << Vec(s.value) << "}";
  }
  o << "]\n";
}

void WriteCertify(std::ostream& o, const certify::CertifyOptions& c) {
  o << "certify:\n  mode: " << certify::ToString(c.mode)
    << "\n  evidence: " << certify::ToString(c.evidence) << "\n  mu2_range: ["
    << Num(c.mu2_min) << ", " << Num(c.mu2_max) << "]\n  mu2_grid: " << c.mu2_grid
    << "\n  mu2_refine: " << c.mu2_refine << "\n  samples: " << c.samples
    << "\n  local_starts: " << c.local_starts
    << "\n  local_evaluations: " << c.local_evaluations << "\n  seed: " << c.seed
    << "\n  interval_boxes: " << c.interval_boxes << "\n  interval_gap: " << Num(c.interval_gap)
    << "\n";
  if (c.delta_d || c.delta_tau || c.mu_1) {
    o << "  declared:\n";
    if (c.delta_d) o << "    delta_d: " << Num(*c.delta_d) << "\n";
    if (c.delta_tau) o << "    delta_tau: " << Num(*c.delta_tau) << "\n";
    if (c.mu_1) o << "    mu_1: " << Num(*c.mu_1) << "\n";
  }
}

}  // namespace

std::string ShortestNumber(double v) { return internal::ShortestRoundTrip(v); }

std::string SaveProblemString(const Problem& p) {
  std::ostringstream o;
  const auto& a = p.airframe;
  const auto& s = p.simulation;
  o << "# Resolved problem written by quadtune: every value, defaults included.\n";
  o << "schema_version: " << kSchemaVersion << "\n";
  o << "name: " << Quote(p.name) << "\n";
  o << "description: " << Quote(p.description) << "\n";
  o << "airframe:\n  mass: " << Num(a.m) << "\n  inertia: " << Vec(a.J)
    << "\n  gravity: " << Num(a.g) << "\n";
  // The rotor keys beyond the paper's are written only when they differ from their defaults,
  // so that a problem of the paper's plant saves to the same bytes as before they existed.
  if (a.layout == model::RotorLayout::kCustom) {
    o << "  layout: custom\n  rotors:\n";
    for (const model::Rotor& r : a.custom_rotors) {
      o << "    - position: [" << Num(r.position.x()) << ", " << Num(r.position.y())
        << "]\n      spin: " << (r.spin > 0 ? "cw" : "ccw")
        << "\n      lift_coefficient: " << Num(r.b) << "\n      drag_coefficient: " << Num(r.c)
        << "\n      rotor_speed_min: " << Num(r.w_min) << "\n      rotor_speed_max: "
        << Num(r.w_max) << "\n      motor_time_constant: " << Num(r.time_constant) << "\n";
    }
  } else {
    o << "  arm_length: " << Num(a.l) << "\n  lift_coefficient: " << Num(a.b)
      << "\n  drag_coefficient: " << Num(a.c) << "\n  rotor_speed_max: " << Num(a.w_max) << "\n";
    if (a.layout != model::RotorLayout::kQuadPlus) o << "  layout: " << model::ToString(a.layout) << "\n";
    if (a.w_min != 0.0) o << "  rotor_speed_min: " << Num(a.w_min) << "\n";
    if (a.motor_time_constant != 0.0) {
      o << "  motor_time_constant: " << Num(a.motor_time_constant) << "\n";
    }
  }
  if (!a.actuation.ideal()) {
    o << "actuation:\n  model: " << model::ToString(a.actuation.model)
      << "\n  delay: " << Num(a.actuation.delay) << "\n";
  }
  WriteController(o, p.controller);
  o << "simulation:\n  duration: " << Num(s.duration) << "\n  loop: " << sim::ToString(s.loop)
    << "\n  integrator: " << sim::ToString(s.integrator) << "\n  step: " << Num(s.step)
    << "\n  rtol: " << Num(s.rtol) << "\n  atol: " << Num(s.atol)
    << "\n  max_step: " << Num(s.max_step) << "\n  control_rate_hz: "
    << NumThrough(
           s.control_period, [](double rate) { return 1.0 / rate; },  // as load.cc reads it
           [](double period) { return 1.0 / period; })
    << "\n  sample_period: " << Num(s.sample_period) << "\n  noise_period: " << Num(s.noise_period)
    << "\n  tilt_limit_deg: "
    << NumThrough(
           s.tilt_limit, [](double deg) { return deg * kPi / 180.0; },  // as load.cc reads it
           [](double rad) { return rad * 180.0 / kPi; })
    << "\n  position_error_limit: " << Num(s.position_error_limit)
    << "\n  max_steps: " << s.max_steps << "\n";
  o << "metrics:\n  steady_state_from: " << Num(p.metrics.t_ss)
    << "\n  settling_band: " << Num(p.metrics.settling_band) << "\n";
  o << "output:\n  trace_period: " << Num(p.output.trace_period) << "\n";
  o << "scenarios:\n";
  for (const auto& sc : p.scenarios) {
    o << "  - name: " << Quote(sc.name) << "\n";
    o << "    reference:\n      type: sinusoids\n";
    WriteSignal(o, "x", sc.reference.position()[0]);
    WriteSignal(o, "y", sc.reference.position()[1]);
    WriteSignal(o, "z", sc.reference.position()[2]);
    WriteSignal(o, "psi", sc.reference.yaw());
    o << "    initial_state:\n      p: " << Vec(sc.initial.p) << "\n      p_dot: "
      << Vec(sc.initial.p_dot) << "\n      q: " << Vec(sc.initial.q) << "\n      q_dot: "
      << Vec(sc.initial.q_dot) << "\n";
    WriteDisturbance(o, "force_disturbance", sc.d, false);
    WriteDisturbance(o, "torque_disturbance", sc.tau_d, true);
    o << "    noise: {" << NoiseLevel(sc.noise.q_variance, "q_std_deg", "q_variance_rad2") << ", "
      << NoiseLevel(sc.noise.q_dot_variance, "q_dot_std_deg_s", "q_dot_variance_rad2_s2") << ", seed: " << sc.noise.seed
      << "}\n";
    o << "    mass_scale: " << Num(sc.mass_scale) << "\n";
    if (sc.HasRotorOrInertiaScales()) {  // written only when used: older files stay the same
      o << "    inertia_scale: " << Vec(sc.inertia_scale) << "\n    lift_scale: "
        << Num(sc.lift_scale) << "\n    drag_scale: " << Num(sc.drag_scale)
        << "\n    rotor_speed_scale: " << Num(sc.rotor_speed_scale) << "\n";
    }
  }
  WriteCertify(o, p.certify);
  internal::WriteTuning(o, p.tuning);
  internal::WriteUncertainty(o, p.uncertainty);
  return o.str();
}

std::string SaveGainsString(const ControllerSpec& c) {
  std::ostringstream o;
  o << "# Gains for quadtune simulate/verify --gains FILE.\n";
  WriteController(o, c);
  return o.str();
}

}  // namespace quadtune::problem
