// Strict loader of problem and gains files (schema_version 1). See README "Problem files".
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "problem/problem.h"
#include "problem/tuning_section.h"
#include "problem/uncertainty_section.h"
#include "problem/yaml_reader.h"

namespace quadtune::problem {

using internal::YamlReader;

namespace {

/// Names become file names (trace_<scenario>.csv) and labels: letters, digits, '_', '-' and '.',
/// at most 100, not starting with '.' or '-' (no path separators, no "..", nothing a shell or a
/// file system treats specially). Free text belongs in `description`.
void CheckName(YamlReader& r, const YAML::Node& map, const std::string& path, const std::string& name) {
  constexpr std::size_t kMaxName = 100;
  const bool charset = std::all_of(name.begin(), name.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-' || c == '.';
  });
  if (name.empty() || name.size() > kMaxName || !charset || name[0] == '.' || name[0] == '-') {
    r.Error(map["name"], path.empty() ? "name" : path + ".name",
            "expected a name of 1 to 100 letters, digits, '_', '-' or '.' (not starting with '.' "
            "or '-': names become file names), got '" + [&] {
              std::string shown;  // control characters shown as '?'
              for (char c : name.substr(0, kMaxName)) shown += (c >= 0x20 && c != 0x7F) ? c : '?';
              return shown + (name.size() > kMaxName ? "..." : "");
            }() + "'");
  }
}

constexpr double kPi = std::numbers::pi;

std::string Index(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

/// A number in a message: %g, so that 1e-7 reads 1e-07 and 60 reads 60 (not std::to_string's
/// fixed six decimals, which print 1e-7 as 0.000000).
std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

/// What of the simulation section loaded, so that later checks of other sections against its
/// values (steady_state_from < duration, trace_period a multiple of sample_period, the control
/// rate against the signals' frequencies) are made only against values that are known good:
/// a value the user wrote that loaded and passed its own checks, or the documented default of
/// a key the user left out of a section that loaded. A section that is missing or is not a
/// mapping leaves every value unknown.
struct SimulationKnown {
  bool section = false;        ///< The section is a mapping.
  bool duration = false;       ///< duration loaded and is > 0.
  bool sample_period = false;  ///< sample_period loaded (or is the default) and is > 0.
  bool loop = false;           ///< loop loaded (or is the default).
  bool control_rate = false;   ///< control_rate_hz loaded (or is the default) and is > 0.
};

void ReadGains(YamlReader& r, const YAML::Node& n, const std::string& path,
               control::DobDscGains* g) {
  if (!r.ExpectMap(n, path,
                   {"K1", "K2", "K3", "L1", "L2", "Gamma_p", "Gamma1", "Gamma2", "eps2"},
                   {"K1", "K2", "K3", "L1", "L2", "Gamma_p", "Gamma1", "Gamma2", "eps2"})) {
    return;
  }
  r.ReadVector<3>(n, path, "K1", &g->K1);
  r.ReadVector<3>(n, path, "K2", &g->K2);
  r.ReadVector<3>(n, path, "K3", &g->K3);
  r.ReadVector<3>(n, path, "L1", &g->L1);
  r.ReadVector<3>(n, path, "L2", &g->L2);
  r.ReadVector<3>(n, path, "Gamma_p", &g->Gamma_p);
  r.ReadVector<2>(n, path, "Gamma1", &g->Gamma1);
  r.ReadVector<3>(n, path, "Gamma2", &g->Gamma2);
  r.ReadDouble(n, path, "eps2", &g->eps2);
  r.AddLocated(g->Validate(path + "."));
}

void ReadRbSmcGains(YamlReader& r, const YAML::Node& n, const std::string& path,
                    control::RbSmcGains* g) {
  static constexpr std::initializer_list<const char*> kKeys = {
      "l1", "l2", "eta", "delta_p", "c", "eps", "k", "delta_a", "omega_n", "zeta"};
  if (!r.ExpectMap(n, path, kKeys, kKeys)) return;
  r.ReadVector<3>(n, path, "l1", &g->l1);
  r.ReadVector<3>(n, path, "l2", &g->l2);
  r.ReadVector<3>(n, path, "eta", &g->eta);
  r.ReadDouble(n, path, "delta_p", &g->delta_p);
  r.ReadVector<3>(n, path, "c", &g->c);
  r.ReadVector<3>(n, path, "eps", &g->eps);
  r.ReadVector<3>(n, path, "k", &g->k);
  r.ReadDouble(n, path, "delta_a", &g->delta_a);
  r.ReadDouble(n, path, "omega_n", &g->omega_n);
  r.ReadDouble(n, path, "zeta", &g->zeta);
  r.AddLocated(g->Validate(path + "."));
}

/// One RB-SMC option: a string that control::ParseRbSmcOption accepts.
template <typename Enum>
void ReadRbSmcOption(YamlReader& r, const YAML::Node& n, const std::string& path,
                     const char* key, const char* choices, Enum* out) {
  std::string s;
  if (r.ReadString(n, path, key, &s) && !control::ParseRbSmcOption(s, out)) {
    r.Error(n[key], YamlReader::Join(path, key),
            "unknown value '" + s + "'; valid choices are: " + choices);
  }
}

void ReadRbSmcOptions(YamlReader& r, const YAML::Node& n, const std::string& path,
                      control::RbSmcOptions* o) {
  static constexpr std::initializer_list<const char*> kKeys = {
      "switching", "thrust_inversion", "attitude_derivatives"};
  if (!r.ExpectMap(n, path, kKeys, kKeys)) return;
  ReadRbSmcOption(r, n, path, "switching", "tanh, sgn", &o->switching);
  ReadRbSmcOption(r, n, path, "thrust_inversion", "attitude_coupled, exact",
                  &o->thrust_inversion);
  ReadRbSmcOption(r, n, path, "attitude_derivatives", "filter, zero", &o->attitude_derivatives);
}

void ReadController(YamlReader& r, const YAML::Node& n, const std::string& path,
                    ControllerSpec* c) {
  // The keys allowed beside `type` depend on it: rb_smc also has `options`.
  if (n.IsMap() && r.Has(n, "type") && n["type"].IsScalar() && n["type"].Scalar() == "rb_smc") {
    if (!r.ExpectMap(n, path, {"type", "gains", "options"}, {"type", "gains", "options"})) return;
    c->type = "rb_smc";
    if (r.Has(n, "gains")) ReadRbSmcGains(r, n["gains"], path + ".gains", &c->rb_smc);
    if (r.Has(n, "options")) {
      ReadRbSmcOptions(r, n["options"], path + ".options", &c->rb_smc.options);
    }
    return;
  }
  if (!r.ExpectMap(n, path, {"type", "gains"}, {"type", "gains"})) return;
  if (r.ReadString(n, path, "type", &c->type) && c->type != "dob_dsc") {
    r.Error(n["type"], path + ".type",
            "unknown controller '" + c->type + "'; valid choices are: dob_dsc, rb_smc");
    return;
  }
  if (r.Has(n, "gains")) ReadGains(r, n["gains"], path + ".gains", &c->dob_dsc);
}

void ReadRotor(YamlReader& r, const YAML::Node& n, const std::string& path, model::Rotor* rotor) {
  if (!r.ExpectMap(n, path,
                   {"position", "spin", "lift_coefficient", "drag_coefficient", "rotor_speed_min",
                    "rotor_speed_max", "motor_time_constant"},
                   {"position", "spin", "lift_coefficient", "drag_coefficient",
                    "rotor_speed_max"})) {
    return;
  }
  r.ReadVector<2>(n, path, "position", &rotor->position);
  std::string spin;
  if (r.ReadString(n, path, "spin", &spin)) {
    if (spin == "cw") {
      rotor->spin = 1;
    } else if (spin == "ccw") {
      rotor->spin = -1;
    } else {
      r.Error(n["spin"], path + ".spin",
              "expected 'cw' or 'ccw' (seen from above), got '" + spin + "'");
    }
  }
  r.ReadDouble(n, path, "lift_coefficient", &rotor->b);
  r.ReadDouble(n, path, "drag_coefficient", &rotor->c);
  r.ReadDouble(n, path, "rotor_speed_min", &rotor->w_min);
  r.ReadDouble(n, path, "rotor_speed_max", &rotor->w_max);
  r.ReadDouble(n, path, "motor_time_constant", &rotor->time_constant);
}

void ReadAirframe(YamlReader& r, const YAML::Node& n, const std::string& path,
                  model::Airframe* a) {
  // `layout: custom` takes a list of rotors instead of the preset's scalars.
  bool custom = false;
  if (n.IsMap() && r.Has(n, "layout")) {
    std::string name;
    if (r.ReadString(n, path, "layout", &name)) {
      if (!model::ParseRotorLayout(name, &a->layout)) {
        r.Error(n["layout"], path + ".layout",
                "unknown layout '" + name +
                    "'; valid choices are: quad_plus, quad_x, hexa_x, octa_x, custom");
        return;
      }
      custom = a->layout == model::RotorLayout::kCustom;
    } else {
      return;
    }
  }
  if (custom) {
    bool preset_key = false;
    for (const char* key : {"arm_length", "lift_coefficient", "drag_coefficient", "rotor_speed_max",
                            "rotor_speed_min", "motor_time_constant"}) {
      if (r.Has(n, key)) {
        r.Error(n[key], path + "." + key,
                std::string("layout: custom takes this value per rotor, in airframe.rotors[i].") +
                    (std::string(key) == "arm_length" ? "position" : key));
        preset_key = true;
      }
    }
    if (preset_key) return;
    if (!r.ExpectMap(n, path, {"mass", "inertia", "gravity", "layout", "rotors"},
                     {"mass", "inertia", "gravity", "layout", "rotors"})) {
      return;
    }
  } else {
    static constexpr std::initializer_list<const char*> kRequired = {
        "mass", "inertia", "gravity", "arm_length", "lift_coefficient", "drag_coefficient",
        "rotor_speed_max"};
    if (!r.ExpectMap(n, path,
                     {"mass", "inertia", "gravity", "arm_length", "lift_coefficient",
                      "drag_coefficient", "rotor_speed_max", "layout", "rotor_speed_min",
                      "motor_time_constant"},
                     kRequired)) {
      return;
    }
  }
  bool ok = r.ReadDouble(n, path, "mass", &a->m);
  ok = r.ReadVector<3>(n, path, "inertia", &a->J) && ok;
  ok = r.ReadDouble(n, path, "gravity", &a->g) && ok;
  if (custom) {
    if (!r.Has(n, "rotors")) return;  // ExpectMap named the missing key
    const YAML::Node list = n["rotors"];
    if (!list.IsSequence() || list.size() == 0) {
      r.Error(list, path + ".rotors", "expected a list of rotors");
      return;
    }
    if (list.size() > static_cast<std::size_t>(model::kMaxRotors)) {
      r.Error(list, path + ".rotors",
              "expected at most " + std::to_string(model::kMaxRotors) + " rotors, got " +
                  std::to_string(list.size()));
      return;
    }
    const std::size_t before = r.errors().size();
    a->custom_rotors.assign(list.size(), model::Rotor{});
    for (std::size_t i = 0; i < list.size(); ++i) {
      ReadRotor(r, list[i], Index(path + ".rotors", i), &a->custom_rotors[i]);
    }
    ok = ok && r.errors().size() == before;
  } else {
    ok = r.ReadDouble(n, path, "arm_length", &a->l) && ok;
    ok = r.ReadDouble(n, path, "lift_coefficient", &a->b) && ok;
    ok = r.ReadDouble(n, path, "drag_coefficient", &a->c) && ok;
    ok = r.ReadDouble(n, path, "rotor_speed_max", &a->w_max) && ok;
    ok = (!r.Has(n, "rotor_speed_min") || r.ReadDouble(n, path, "rotor_speed_min", &a->w_min)) && ok;
    ok = (!r.Has(n, "motor_time_constant") ||
          r.ReadDouble(n, path, "motor_time_constant", &a->motor_time_constant)) &&
         ok;
  }
  if (ok) r.AddLocated(a->Validate(path + "."));
}

/// `actuation: ideal`, `actuation: rotors`, or `actuation: {model: rotors, delay: D}`.
/// Returns false when it did not load.
bool ReadActuation(YamlReader& r, const YAML::Node& n, model::Actuation* a) {
  const std::string path = "actuation";
  auto model_of = [&](const YAML::Node& node, const std::string& at) {
    const std::string v = node.Scalar();
    if (v == "ideal") {
      a->model = model::ActuationModel::kIdeal;
    } else if (v == "rotors") {
      a->model = model::ActuationModel::kRotors;
    } else {
      r.Error(node, at, "expected 'ideal' or 'rotors', got '" + v + "'");
      return false;
    }
    return true;
  };
  if (n.IsScalar()) return model_of(n, path);
  if (!r.ExpectMap(n, path, {"model", "delay"}, {"model"})) return false;
  if (!r.Has(n, "model")) return false;  // ExpectMap named the missing key
  if (!n["model"].IsScalar()) {
    r.Error(n["model"], path + ".model", "expected 'ideal' or 'rotors'");
    return false;
  }
  if (!model_of(n["model"], path + ".model")) return false;
  if (r.Has(n, "delay")) {
    if (!r.ReadDouble(n, path, "delay", &a->delay)) return false;
    if (!(a->delay >= 0.0 && a->delay <= 1.0)) {
      r.ErrorAt(path + ".delay", "expected a delay in [0, 1] s, got " + Num(a->delay));
      return false;
    }
    if (a->delay > 0.0 && a->ideal()) {
      r.ErrorAt(path + ".delay", "a command delay is part of the rotor chain: it needs "
                                 "model: rotors (the ideal plant takes the command exactly)");
      return false;
    }
  }
  return true;
}

SimulationKnown ReadSimulation(YamlReader& r, const YAML::Node& n, const std::string& path,
                               sim::SimulationOptions* o) {
  SimulationKnown known;
  if (!r.ExpectMap(n, path,
                   {"duration", "loop", "integrator", "step", "rtol", "atol", "max_step",
                    "control_rate_hz", "sample_period", "noise_period", "tilt_limit_deg",
                    "position_error_limit", "max_steps"},
                   {"duration"})) {
    return known;
  }
  known.section = true;
  known.duration = r.ReadDouble(n, path, "duration", &o->duration) && o->duration > 0.0;
  std::string s;
  known.loop = !r.Has(n, "loop");
  if (r.ReadString(n, path, "loop", &s)) {
    if (s == "continuous") {
      o->loop = sim::LoopType::kContinuous;
      known.loop = true;
    } else if (s == "sampled") {
      o->loop = sim::LoopType::kSampled;
      known.loop = true;
    } else {
      r.Error(n["loop"], path + ".loop", "expected 'continuous' or 'sampled', got '" + s + "'");
    }
  }
  if (r.ReadString(n, path, "integrator", &s)) {
    if (s == "rk4") {
      o->integrator = sim::IntegratorType::kRk4;
    } else if (s == "dopri5") {
      o->integrator = sim::IntegratorType::kDopri5;
    } else {
      r.Error(n["integrator"], path + ".integrator",
              "expected 'rk4' or 'dopri5', got '" + s + "'");
    }
  }
  r.ReadDouble(n, path, "step", &o->step);
  r.ReadDouble(n, path, "rtol", &o->rtol);
  r.ReadDouble(n, path, "atol", &o->atol);
  r.ReadDouble(n, path, "max_step", &o->max_step);
  double rate = 0.0;
  known.control_rate = !r.Has(n, "control_rate_hz");
  if (r.ReadDouble(n, path, "control_rate_hz", &rate)) {
    if (rate > 0.0 && std::isfinite(1.0 / rate)) {
      o->control_period = 1.0 / rate;
      known.control_rate = true;
    } else {
      r.Error(n["control_rate_hz"], path + ".control_rate_hz",
              "expected a rate > 0 Hz, got " + Num(rate));
    }
  }
  known.sample_period = !r.Has(n, "sample_period") ||
                        r.ReadDouble(n, path, "sample_period", &o->sample_period);
  known.sample_period = known.sample_period && o->sample_period > 0.0;
  r.ReadDouble(n, path, "noise_period", &o->noise_period);
  double tilt_deg = 0.0;
  if (r.ReadDouble(n, path, "tilt_limit_deg", &tilt_deg)) o->tilt_limit = tilt_deg * kPi / 180.0;
  r.ReadDouble(n, path, "position_error_limit", &o->position_error_limit);
  long long max_steps = 0;
  if (r.ReadInt(n, path, "max_steps", &max_steps)) o->max_steps = max_steps;
  r.AddLocated(o->Validate(path + "."));
  // The metrics grid is stored sample by sample: bound it (max_steps bounds integrator steps,
  // not samples; sample_period 1e-9 over 20 s ran for most of an hour).
  constexpr double kMaxSamples = 1e7;
  if (known.duration && known.sample_period && o->duration / o->sample_period > kMaxSamples) {
    const bool given = r.Has(n, "sample_period");
    r.Error(given ? n["sample_period"] : n["duration"], path + (given ? ".sample_period" : ".duration"),
            "duration / sample_period = " + Num(o->duration / o->sample_period) +
                " metric samples per run; at most 1e7 are allowed (a longer sample_period, or a "
                "shorter duration)");
  }
  return known;
}

/// Where a sinusoid term (or a disturbance's constant part) is read: it decides the keys and
/// the unit of its amplitude. A reference's amplitude is in the unit of its channel (m or rad),
/// a force disturbance's in m/s^2 (`amplitude`); a torque disturbance states its unit in the
/// key: `amplitude_rad_s2` [rad/s^2], the paper's tau_d, or `amplitude_Nm` [N m], divided by
/// the airframe's J of the axis at load.
enum class Block { kReference, kForce, kTorque };

/// A value as the user wrote it, for a message that tells them what to write instead: the
/// scalar's text, or a list of scalars as a flow list.
std::string WrittenText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  std::string s = "[";
  for (std::size_t i = 0; n.IsSequence() && i < n.size(); ++i) {
    s += (i ? ", " : "") + (n[i].IsScalar() ? n[i].Scalar() : std::string("..."));
  }
  return s + "]";
}

/// The part of `path` from its torque_disturbance on (scenarios[0].torque_disturbance.constant
/// gives torque_disturbance.constant), for messages that say which key family was renamed.
std::string FromTorqueDisturbance(const std::string& path) {
  const std::size_t at = path.rfind("torque_disturbance");
  return at == std::string::npos ? path : path.substr(at);
}

/// An old spelling inside torque_disturbance (`constant` and `amplitude` [rad/s^2] next to
/// `torque_amplitude` [N m]: two units under look-alike names), refused with the new spelling
/// and the value rewritten under `rewrite_key`, the new key of the old one's unit (so the same
/// number means the same thing).
void RefuseOldTorqueKey(YamlReader& r, const YAML::Node& n, const std::string& path,
                        const char* old_key, const char* new_keys, const char* rewrite_key,
                        bool vector) {
  double v = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  const bool readable = vector ? r.ReadVector<3>(n, path, old_key, &c) : r.ReadDouble(n, path, old_key, &v);
  std::string message = FromTorqueDisturbance(path) + "." + old_key + " is now " + new_keys;
  if (readable) message += std::string(": write ") + rewrite_key + ": " + WrittenText(n[old_key]);
  r.Error(n[old_key], path + "." + old_key, message);
}

/// One sinusoid term: its amplitude (see Block), omega [rad/s] or omega_over_pi or
/// frequency_hz, phase [rad] or phase_deg; `axis` for a disturbance's term. `J` is the
/// airframe's inertia (torque terms only: amplitude_Nm / J[axis]).
bool ReadTerm(YamlReader& r, const YAML::Node& n, const std::string& path, Block block,
              const double* J, scenario::SinusoidTerm* t, int* axis) {
  const bool with_axis = block != Block::kReference;
  bool mapped = false;
  switch (block) {
    case Block::kReference:
      mapped = r.ExpectMap(n, path, {"amplitude", "omega", "omega_over_pi", "frequency_hz", "phase", "phase_deg"},
                           {});
      break;
    case Block::kForce:
      mapped = r.ExpectMap(n, path,
                           {"axis", "amplitude", "omega", "omega_over_pi", "frequency_hz", "phase", "phase_deg"},
                           {}, {"torque_amplitude", "amplitude_Nm", "amplitude_rad_s2"});
      break;
    case Block::kTorque:
      mapped = r.ExpectMap(n, path,
                           {"axis", "amplitude_rad_s2", "amplitude_Nm", "omega", "omega_over_pi", "frequency_hz",
                            "phase", "phase_deg"},
                           {}, {"amplitude", "torque_amplitude"});
      break;
  }
  if (!mapped) return false;
  bool ok = true;
  if (with_axis) {
    std::string a;
    if (!r.ReadString(n, path, "axis", &a)) {
      r.Error(n, path + ".axis", "missing required key (x, y or z)");
      ok = false;
    } else if (a == "x" || a == "y" || a == "z") {
      *axis = a[0] - 'x';
    } else {
      r.Error(n["axis"], path + ".axis", "expected x, y or z, got '" + a + "'");
      ok = false;
    }
  }
  if (block == Block::kForce) {
    bool torque_key = false;
    for (const char* key : {"torque_amplitude", "amplitude_Nm", "amplitude_rad_s2"}) {
      if (!r.Has(n, key)) continue;
      r.Error(n[key], path + "." + key,
              std::string(key) + " is only valid in torque_disturbance; a force_disturbance amplitude is an "
                                 "acceleration in m/s^2: amplitude");
      torque_key = true;
    }
    if (torque_key) {
      ok = false;
    } else if (!r.Has(n, "amplitude")) {
      r.Error(n, path, "expected amplitude [m/s^2]");
      ok = false;
    } else {
      ok = r.ReadDouble(n, path, "amplitude", &t->amplitude) && ok;
    }
  } else if (block == Block::kTorque) {
    const bool old_rad = r.Has(n, "amplitude"), old_nm = r.Has(n, "torque_amplitude");
    if (old_rad) {
      RefuseOldTorqueKey(r, n, path, "amplitude",
                         "amplitude_rad_s2 (rad/s^2) or amplitude_Nm (N m, divided by the axis inertia)",
                         "amplitude_rad_s2", false);
    }
    if (old_nm) {
      RefuseOldTorqueKey(r, n, path, "torque_amplitude", "amplitude_Nm (N m, divided by the axis inertia)",
                         "amplitude_Nm", false);
    }
    const bool has_rad = r.Has(n, "amplitude_rad_s2"), has_nm = r.Has(n, "amplitude_Nm");
    if (old_rad || old_nm) {
      ok = false;
    } else if (has_rad && has_nm) {
      r.Error(n["amplitude_Nm"], path + ".amplitude_Nm",
              "give amplitude_rad_s2 (rad/s^2) or amplitude_Nm (N m), not both");
      ok = false;
    } else if (has_nm) {
      double tau = 0.0;
      if (r.ReadDouble(n, path, "amplitude_Nm", &tau) && ok) {
        t->amplitude = tau / J[*axis];
      } else {
        ok = false;
      }
    } else if (has_rad) {
      ok = r.ReadDouble(n, path, "amplitude_rad_s2", &t->amplitude) && ok;
    } else {
      r.Error(n, path, "expected exactly one of amplitude_rad_s2 [rad/s^2], amplitude_Nm [N m]");
      ok = false;
    }
  } else if (!r.Has(n, "amplitude")) {
    r.Error(n, path, "expected amplitude");
    ok = false;
  } else {
    ok = r.ReadDouble(n, path, "amplitude", &t->amplitude) && ok;
  }
  const int n_w = r.Has(n, "omega") + r.Has(n, "omega_over_pi") + r.Has(n, "frequency_hz");
  if (n_w != 1) {
    r.Error(n, path, "expected exactly one of omega [rad/s], omega_over_pi, frequency_hz");
    ok = false;
  } else {
    double v = 0.0;
    if (r.ReadDouble(n, path, "omega", &v)) t->omega = v;
    if (r.ReadDouble(n, path, "omega_over_pi", &v)) t->omega = v * kPi;
    if (r.ReadDouble(n, path, "frequency_hz", &v)) t->omega = 2.0 * kPi * v;
    if (t->omega < 0.0) {
      r.ErrorAt(path, "expected a frequency >= 0");
      ok = false;
    }
  }
  if (r.Has(n, "phase") && r.Has(n, "phase_deg")) {
    r.Error(n, path, "expected at most one of phase [rad], phase_deg");
    ok = false;
  } else {
    double v = 0.0;
    if (r.ReadDouble(n, path, "phase", &v)) t->phase = v;
    if (r.ReadDouble(n, path, "phase_deg", &v)) t->phase = v * kPi / 180.0;
  }
  return ok;
}

void ReadSignal(YamlReader& r, const YAML::Node& n, const std::string& path,
                scenario::SinusoidSignal* s) {
  if (!r.ExpectMap(n, path, {"offset", "terms"}, {})) return;
  r.ReadDouble(n, path, "offset", &s->offset);
  if (!r.Has(n, "terms")) return;
  const YAML::Node terms = n["terms"];
  if (!terms.IsSequence()) {
    r.Error(terms, path + ".terms", "expected a list of {amplitude, omega, phase}");
    return;
  }
  for (std::size_t i = 0; i < terms.size(); ++i) {
    scenario::SinusoidTerm t;
    if (ReadTerm(r, terms[i], Index(path + ".terms", i), Block::kReference, nullptr, &t, nullptr)) {
      s->terms.push_back(t);
    }
  }
}

void ReadReference(YamlReader& r, const YAML::Node& n, const std::string& path,
                   scenario::Reference* ref) {
  if (!n.IsMap()) {
    r.Error(n, path, "expected a mapping with a 'type'");
    return;
  }
  std::string type;
  if (!r.ReadString(n, path, "type", &type)) {
    r.Error(n, path + ".type",
            "missing required key; valid choices are: setpoint, circle, lissajous, sinusoids, "
            "ha_park_2022");
    return;
  }
  Eigen::Vector3d center = Eigen::Vector3d::Zero(), amplitude = center, omega = center,
                  phase = center;
  double yaw = 0.0, radius = 0.0, w = 0.0;
  if (type == "setpoint") {
    if (!r.ExpectMap(n, path, {"type", "position", "yaw"}, {"position", "yaw"})) return;
    bool ok = r.ReadVector<3>(n, path, "position", &center);
    ok = r.ReadDouble(n, path, "yaw", &yaw) && ok;
    if (ok) *ref = scenario::Reference::Setpoint(center, yaw);
  } else if (type == "circle") {
    if (!r.ExpectMap(n, path, {"type", "center", "radius", "omega", "yaw"},
                     {"center", "radius", "omega", "yaw"})) {
      return;
    }
    bool ok = r.ReadVector<3>(n, path, "center", &center);
    ok = r.ReadDouble(n, path, "radius", &radius) && ok;
    ok = r.ReadDouble(n, path, "omega", &w) && ok;
    ok = r.ReadDouble(n, path, "yaw", &yaw) && ok;
    if (ok && radius <= 0.0) r.ErrorAt(path + ".radius", "expected a radius > 0");
    if (ok) *ref = scenario::Reference::Circle(center, radius, w, yaw);
  } else if (type == "lissajous") {
    if (!r.ExpectMap(n, path, {"type", "center", "amplitude", "omega", "phase_deg", "yaw"},
                     {"center", "amplitude", "omega", "yaw"})) {
      return;
    }
    bool ok = r.ReadVector<3>(n, path, "center", &center);
    ok = r.ReadVector<3>(n, path, "amplitude", &amplitude) && ok;
    ok = r.ReadVector<3>(n, path, "omega", &omega) && ok;
    if (r.Has(n, "phase_deg")) ok = r.ReadVector<3>(n, path, "phase_deg", &phase) && ok;
    ok = r.ReadDouble(n, path, "yaw", &yaw) && ok;
    if (ok && (omega.array() < 0.0).any()) r.ErrorAt(path + ".omega", "expected omega >= 0");
    if (ok) *ref = scenario::Reference::Lissajous(center, amplitude, omega, phase * kPi / 180.0, yaw);
  } else if (type == "sinusoids") {
    if (!r.ExpectMap(n, path, {"type", "x", "y", "z", "psi"}, {"x", "y", "z", "psi"})) return;
    std::array<scenario::SinusoidSignal, 3> p;
    scenario::SinusoidSignal psi;
    // Every channel is required (README: `sinusoids {x, y, z, psi}`; `{}` is a zero signal);
    // ExpectMap has reported a missing one. Only present channels are read: operator[] of a
    // const node gives a zombie node for a missing key, which throws on any use.
    bool ok = true;
    const char* names[4] = {"x", "y", "z", "psi"};
    for (int i = 0; i < 4; ++i) {
      if (!r.Has(n, names[i])) {
        ok = false;
        continue;
      }
      ReadSignal(r, n[names[i]], path + "." + names[i], i < 3 ? &p[i] : &psi);
    }
    if (ok) *ref = scenario::Reference(p, psi, "sinusoids");
  } else if (type == "ha_park_2022") {
    if (!r.ExpectMap(n, path, {"type"}, {})) return;
    *ref = scenario::Reference::HaPark2022();
  } else {
    r.Error(n["type"], path + ".type",
            "unknown reference '" + type +
                "'; valid choices are: setpoint, circle, lissajous, sinusoids, ha_park_2022");
  }
}

/// A disturbance: `force_disturbance` (J == nullptr), d of (1) in m/s^2 (`constant`,
/// `amplitude`), or `torque_disturbance`, tau_d of (2) in rad/s^2 with the unit in each key:
/// `constant_rad_s2` or `constant_Nm` [N m, divided by J of each axis], and a term's
/// `amplitude_rad_s2` or `amplitude_Nm`. Steps' `value` is in the block's acceleration unit.
void ReadDisturbance(YamlReader& r, const YAML::Node& n, const std::string& path, const double* J,
                     scenario::Disturbance* d) {
  if (n.IsNull()) {
    r.Error(n, path, "expected a mapping ({} for none)");
    return;
  }
  const bool torque = J != nullptr;
  const Block block = torque ? Block::kTorque : Block::kForce;
  if (torque) {
    if (!r.ExpectMap(n, path, {"constant_rad_s2", "constant_Nm", "sinusoids", "steps"}, {}, {"constant"})) return;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    if (r.Has(n, "constant")) {
      RefuseOldTorqueKey(r, n, path, "constant",
                         "constant_rad_s2 (rad/s^2) or constant_Nm (N m, divided by the axis inertia)",
                         "constant_rad_s2", true);
    } else if (r.Has(n, "constant_rad_s2") && r.Has(n, "constant_Nm")) {
      r.Error(n["constant_Nm"], path + ".constant_Nm",
              "give constant_rad_s2 (rad/s^2) or constant_Nm (N m), not both");
    } else if (r.Has(n, "constant_Nm")) {
      if (r.ReadVector<3>(n, path, "constant_Nm", &c)) {
        for (int i = 0; i < 3; ++i) d->axes[i].offset = c[i] / J[i];
      }
    } else if (r.ReadVector<3>(n, path, "constant_rad_s2", &c)) {
      for (int i = 0; i < 3; ++i) d->axes[i].offset = c[i];
    }
  } else {
    if (!r.ExpectMap(n, path, {"constant", "sinusoids", "steps"}, {}, {"constant_rad_s2", "constant_Nm"})) return;
    for (const char* key : {"constant_rad_s2", "constant_Nm"}) {
      if (r.Has(n, key)) {
        r.Error(n[key], path + "." + key,
                std::string(key) + " is only valid in torque_disturbance; force_disturbance's constant is an "
                                   "acceleration in m/s^2: constant");
      }
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    if (r.ReadVector<3>(n, path, "constant", &c)) {
      for (int i = 0; i < 3; ++i) d->axes[i].offset = c[i];
    }
  }
  if (r.Has(n, "sinusoids")) {
    const YAML::Node list = n["sinusoids"];
    if (!list.IsSequence()) {
      r.Error(list, path + ".sinusoids",
              torque ? "expected a list of {axis, amplitude_rad_s2 or amplitude_Nm, omega, phase}"
                     : "expected a list of {axis, amplitude, omega, phase}");
    } else {
      for (std::size_t i = 0; i < list.size(); ++i) {
        scenario::SinusoidTerm t;
        int axis = 0;
        if (ReadTerm(r, list[i], Index(path + ".sinusoids", i), block, J, &t, &axis)) {
          d->axes[axis].terms.push_back(t);
        }
      }
    }
  }
  if (r.Has(n, "steps")) {
    const YAML::Node list = n["steps"];
    if (!list.IsSequence()) {
      r.Error(list, path + ".steps", "expected a list of {time, rise_time, value}");
    } else {
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string p = Index(path + ".steps", i);
        if (!r.ExpectMap(list[i], p, {"time", "rise_time", "value"}, {"time", "value"})) continue;
        scenario::StepTerm s;
        bool ok = r.ReadDouble(list[i], p, "time", &s.time);
        r.ReadDouble(list[i], p, "rise_time", &s.rise_time);
        ok = r.ReadVector<3>(list[i], p, "value", &s.value) && ok;
        if (s.rise_time < 0.0) r.ErrorAt(p + ".rise_time", "expected a rise time >= 0");
        if (ok) d->steps.push_back(s);
      }
    }
  }
}

void ReadScenario(YamlReader& r, const YAML::Node& n, const std::string& path,
                  const model::Airframe& airframe, scenario::Scenario* s) {
  if (!r.ExpectMap(n, path,
                   {"name", "reference", "initial_state", "force_disturbance",
                    "torque_disturbance", "noise", "mass_scale", "inertia_scale", "lift_scale",
                    "drag_scale", "rotor_speed_scale"},
                   {"name", "reference", "initial_state", "force_disturbance",
                    "torque_disturbance"})) {
    return;
  }
  if (r.ReadString(n, path, "name", &s->name)) CheckName(r, n, path, s->name);
  if (r.Has(n, "reference")) ReadReference(r, n["reference"], path + ".reference", &s->reference);
  if (r.Has(n, "initial_state")) {
    const std::string p = path + ".initial_state";
    const YAML::Node is = n["initial_state"];
    if (r.ExpectMap(is, p, {"p", "p_dot", "q_deg", "q", "q_dot"}, {"p", "p_dot", "q_dot"})) {
      r.ReadVector<3>(is, p, "p", &s->initial.p);
      r.ReadVector<3>(is, p, "p_dot", &s->initial.p_dot);
      const int nq = r.Has(is, "q") + r.Has(is, "q_deg");
      if (nq != 1) {
        r.Error(is, p + ".q", "expected exactly one of q [rad], q_deg");
      } else if (r.Has(is, "q")) {
        r.ReadVector<3>(is, p, "q", &s->initial.q);
      } else if (Eigen::Vector3d q; r.ReadVector<3>(is, p, "q_deg", &q)) {
        s->initial.q = q * kPi / 180.0;
      }
      r.ReadVector<3>(is, p, "q_dot", &s->initial.q_dot);
      if (std::abs(s->initial.q[0]) >= kPi / 2 || std::abs(s->initial.q[1]) >= kPi / 2) {
        // Named as written: q [rad] or q_deg [deg], so that the line is that key's.
        const bool deg = r.Has(is, "q_deg");
        const double k = deg ? 180.0 / kPi : 1.0;
        r.ErrorAt(p + (deg ? ".q_deg" : ".q"),
                  "expected |phi|, |theta| < 90 degrees: (5) is singular there; got phi = " +
                      Num(s->initial.q[0] * k) + ", theta = " + Num(s->initial.q[1] * k) +
                      (deg ? " degrees" : " rad"));
      }
    }
  }
  if (r.Has(n, "force_disturbance")) {
    ReadDisturbance(r, n["force_disturbance"], path + ".force_disturbance", nullptr, &s->d);
  }
  if (r.Has(n, "torque_disturbance")) {
    ReadDisturbance(r, n["torque_disturbance"], path + ".torque_disturbance", airframe.J.data(),
                    &s->tau_d);
  }
  if (r.Has(n, "noise")) {
    const std::string p = path + ".noise";
    const YAML::Node no = n["noise"];
    // Each level is a standard deviation in the units users think in (q_std_deg [deg],
    // q_dot_std_deg_s [deg/s]) or, where a source states a variance (the paper: 0.001), the
    // variance with its unit in the key (q_variance_rad2 [rad^2], q_dot_variance_rad2_s2
    // [rad^2/s^2]). The old unit-less spellings are refused with the new ones.
    if (r.ExpectMap(no, p,
                    {"q_std_deg", "q_variance_rad2", "q_dot_std_deg_s", "q_dot_variance_rad2_s2", "seed",
                     "q_variance", "q_dot_variance"},
                    {"seed"})) {
      struct Level {
        const char* std_key;
        const char* var_key;
        const char* old_key;
        const char* unit;
        double* variance;
      };
      for (const Level& l : {Level{"q_std_deg", "q_variance_rad2", "q_variance", "deg", &s->noise.q_variance},
                             Level{"q_dot_std_deg_s", "q_dot_variance_rad2_s2", "q_dot_variance", "deg/s",
                                   &s->noise.q_dot_variance}}) {
        double v = 0.0;
        if (r.Has(no, l.old_key)) {
          std::string hint;
          if (r.ReadDouble(no, p, l.old_key, &v) && v >= 0.0) {
            hint = " (this value: " + std::string(l.std_key) + ": " +
                   internal::ShortestRoundTrip(std::sqrt(v) * 180.0 / 3.141592653589793) + ")";
          }
          r.Error(no[l.old_key], p + "." + l.old_key,
                  std::string("renamed, so that its unit is stated: give the standard deviation in ") + l.unit +
                      " as " + l.std_key + hint + ", or the variance as " + l.var_key);
          continue;
        }
        const bool has_std = r.Has(no, l.std_key), has_var = r.Has(no, l.var_key);
        if (has_std && has_var) {
          r.Error(no[l.var_key], p + "." + l.var_key, std::string("give ") + l.std_key + " or " + l.var_key + ", not both");
        } else if (has_std) {
          if (r.ReadDouble(no, p, l.std_key, &v)) {
            if (v < 0.0) r.ErrorAt(p + "." + l.std_key, "expected a standard deviation >= 0");
            else *l.variance = internal::VarianceFromStdDeg(v);
          }
        } else if (has_var) {
          if (r.ReadDouble(no, p, l.var_key, &v)) {
            if (v < 0.0) r.ErrorAt(p + "." + l.var_key, "expected a variance >= 0");
            else *l.variance = v;
          }
        } else {
          r.Error(no, p, std::string("expected ") + l.std_key + " (the standard deviation in " + l.unit + ") or " +
                             l.var_key);
        }
      }
      r.ReadUint64(no, p, "seed", &s->noise.seed);
    }
  }
  if (r.ReadDouble(n, path, "mass_scale", &s->mass_scale) && !(s->mass_scale > 0.0)) {
    r.ErrorAt(path + ".mass_scale", "expected a mass scale > 0");
  }
  // The plant's other departures from the controller's model (uncertainty classes write them).
  if (r.ReadVector<3>(n, path, "inertia_scale", &s->inertia_scale) &&
      !(s->inertia_scale.minCoeff() > 0.0)) {
    r.ErrorAt(path + ".inertia_scale", "expected three inertia scales > 0");
  }
  for (auto [key, value] : {std::pair{"lift_scale", &s->lift_scale},
                            std::pair{"drag_scale", &s->drag_scale},
                            std::pair{"rotor_speed_scale", &s->rotor_speed_scale}}) {
    if (r.ReadDouble(n, path, key, value) && !(*value > 0.0)) {
      r.ErrorAt(path + "." + key, "expected a scale > 0");
    }
  }
}

/// The optional `certify:` section (see certify/options.h; every key optional).
void ReadCertify(YamlReader& r, const YAML::Node& n, const std::string& path,
                 certify::CertifyOptions* c) {
  if (!r.ExpectMap(n, path,
                   {"mode", "evidence", "mu2_range", "mu2_grid", "mu2_refine", "samples",
                    "local_starts", "local_evaluations", "seed", "declared", "interval_boxes",
                    "interval_gap"},
                   {})) {
    return;
  }
  std::string s;
  if (r.ReadString(n, path, "mode", &s)) {
    if (const auto m = certify::ParseMode(s)) {
      c->mode = *m;
    } else {
      r.Error(n["mode"], path + ".mode", "expected 'strict' or 'paper', got '" + s + "'");
    }
  }
  if (r.ReadString(n, path, "evidence", &s)) {
    if (const auto e = certify::ParseEvidence(s)) {
      c->evidence = *e;
    } else {
      r.Error(n["evidence"], path + ".evidence",
              "expected 'trajectory', 'set-sampled' or 'interval', got '" + s + "'");
    }
  }
  if (Eigen::Vector2d range; r.ReadVector<2>(n, path, "mu2_range", &range)) {
    c->mu2_min = range[0];
    c->mu2_max = range[1];
  }
  // Counts are read at full width and refused outside int (no truncation: 4294967297 is not 1).
  auto read_count = [&](const char* key, int* out) {
    long long v = 0;
    if (!r.ReadInt(n, path, key, &v)) return;
    if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max()) {
      r.Error(n[key], path + "." + key,
              "expected an integer that fits in 32 bits, got " + std::to_string(v));
      return;
    }
    *out = static_cast<int>(v);
  };
  read_count("mu2_grid", &c->mu2_grid);
  read_count("mu2_refine", &c->mu2_refine);
  read_count("samples", &c->samples);
  read_count("local_starts", &c->local_starts);
  read_count("local_evaluations", &c->local_evaluations);
  r.ReadUint64(n, path, "seed", &c->seed);
  read_count("interval_boxes", &c->interval_boxes);
  if (double g = 0.0; r.ReadDouble(n, path, "interval_gap", &g)) c->interval_gap = g;
  if (r.Has(n, "declared")) {
    const std::string p = path + ".declared";
    const YAML::Node d = n["declared"];
    if (r.ExpectMap(d, p, {"delta_d", "delta_tau", "mu_1"}, {})) {
      double x = 0.0;
      if (r.ReadDouble(d, p, "delta_d", &x)) c->delta_d = x;
      if (r.ReadDouble(d, p, "delta_tau", &x)) c->delta_tau = x;
      if (r.ReadDouble(d, p, "mu_1", &x)) c->mu_1 = x;
    }
  }
  r.AddLocated(c->Validate(path + "."));
}

/// The highest frequency [Hz] of the sinusoids of a scenario's reference and disturbances, and
/// where it is (for the message). Steps are not counted: a ramp or a jump has no frequency, and
/// its effect on a sampled loop is the transient the metrics measure.
struct HighestFrequency {
  double hz = 0.0;
  std::string where;
};

void Highest(const scenario::SinusoidSignal& s, const std::string& where, HighestFrequency* h) {
  for (const auto& t : s.terms) {
    const double hz = std::abs(t.omega) / (2.0 * kPi);
    if (t.amplitude != 0.0 && hz > h->hz) {
      h->hz = hz;
      h->where = where;
    }
  }
}

HighestFrequency HighestFrequencyOf(const scenario::Scenario& s, const std::string& path) {
  HighestFrequency h;
  const char* axes[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    Highest(s.reference.position()[i], path + ".reference (" + axes[i] + ")", &h);
    Highest(s.d.axes[i], path + ".force_disturbance (axis " + axes[i] + ")", &h);
    Highest(s.tau_d.axes[i], path + ".torque_disturbance (axis " + axes[i] + ")", &h);
  }
  Highest(s.reference.yaw(), path + ".reference (psi)", &h);
  return h;
}

/// A sampled loop must update the control many times per period of the fastest signal it
/// tracks or rejects (the reference and the disturbances, whose frequencies the file states).
/// Its zero-order hold delays the command by half a control period on average, a phase lag of
/// 360 * f / (2 f_c) degrees at frequency f: 18 degrees at f_c = 10 f, already a large part of a
/// typical phase margin, and 90 degrees at f_c = 2 f, the Nyquist rate, below which the signal
/// is not even seen. Rules of thumb for digital control put the sample rate at 10 to 40 times
/// the bandwidth the loop must act on; 10 is the lower end, so the check refuses only runs that
/// cannot stand for the paper's continuous law (their metrics would be computed but mean
/// nothing), not ones that are merely coarse. It is a floor, not a recommendation.
constexpr double kControlRateOverSignalFrequency = 10.0;
/// Relative slack of that comparison, so that a rate of exactly 10 x (40 Hz against the paper's
/// 8 pi rad/s) is not refused for the rounding of 1 / (1 / rate) and omega / (2 pi).
constexpr double kControlRateRoundingRel = 1e-9;

Problem Load(const std::string& text, const std::string& file_name) {
  YamlReader r(file_name);
  YAML::Node root;
  Problem p;
  p.source_file = file_name;
  if (internal::ParseYaml(text, "a problem (see problems/)", &r, &root) &&
      r.ExpectMap(root, "",
                  {"schema_version", "name", "description", "airframe", "actuation",
                   "controller", "simulation", "metrics", "output", "scenarios", "certify",
                   "tuning", "uncertainty"},
                  {"schema_version", "name", "airframe", "controller", "simulation", "metrics",
                   "scenarios"})) {
    long long version = 0;
    if (r.ReadInt(root, "", "schema_version", &version) && version != kSchemaVersion) {
      r.Error(root["schema_version"], "schema_version",
              "unsupported schema version " + std::to_string(version) + "; this quadtune reads " +
                  std::to_string(kSchemaVersion));
    }
    if (r.ReadString(root, "", "name", &p.name)) CheckName(r, root, "", p.name);
    r.ReadString(root, "", "description", &p.description);
    if (r.Has(root, "airframe")) ReadAirframe(r, root["airframe"], "airframe", &p.airframe);
    if (r.Has(root, "controller")) {
      ReadController(r, root["controller"], "controller", &p.controller);
    }
    SimulationKnown sim_known;
    if (r.Has(root, "simulation")) {
      sim_known = ReadSimulation(r, root["simulation"], "simulation", &p.simulation);
    }
    if (r.Has(root, "actuation") && ReadActuation(r, root["actuation"], &p.airframe.actuation) &&
        p.airframe.actuation.delay > 0.0 && sim_known.loop &&
        p.simulation.loop != sim::LoopType::kSampled) {
      // In the continuous loop the command is a function of the state at every instant: a
      // delay would make the loop a delay differential equation, which these integrators do
      // not solve.
      r.ErrorAt("actuation.delay", "a command delay needs the sampled loop (simulation.loop: "
                                   "sampled), where a command is held over a period");
    }
    if (r.Has(root, "metrics")) {
      const YAML::Node m = root["metrics"];
      if (r.ExpectMap(m, "metrics", {"steady_state_from", "settling_band"},
                      {"steady_state_from"})) {
        if (r.ReadDouble(m, "metrics", "steady_state_from", &p.metrics.t_ss)) {
          // Against the duration only when it is known: a duration that failed to load (or a
          // simulation section that did) would leave the default 10 s the user never wrote.
          if (sim_known.duration) {
            if (!(p.metrics.t_ss >= 0.0 && p.metrics.t_ss < p.simulation.duration)) {
              r.ErrorAt("metrics.steady_state_from",
                        "expected a time in [0, simulation.duration = " +
                            Num(p.simulation.duration) + ") s, got " + Num(p.metrics.t_ss));
            }
          } else if (!(p.metrics.t_ss >= 0.0)) {
            r.ErrorAt("metrics.steady_state_from",
                      "expected a time >= 0 s (and below simulation.duration), got " +
                          Num(p.metrics.t_ss));
          }
        }
        if (r.ReadDouble(m, "metrics", "settling_band", &p.metrics.settling_band) &&
            !(p.metrics.settling_band > 0.0)) {
          r.ErrorAt("metrics.settling_band", "expected a band > 0 rad");
        }
      }
    }
    bool trace_known = true;  // given and loaded, or left to the default
    if (r.Has(root, "output")) {
      const YAML::Node o = root["output"];
      if (r.ExpectMap(o, "output", {"trace_period"}, {})) {
        trace_known = !r.Has(o, "trace_period") ||
                      r.ReadDouble(o, "output", "trace_period", &p.output.trace_period);
      } else {
        trace_known = false;
      }
    }
    if (trace_known && sim_known.sample_period) {
      const double ratio = p.output.trace_period / p.simulation.sample_period;
      if (!(ratio >= 1.0 - 1e-9 && std::abs(ratio - std::round(ratio)) <= 1e-9 * ratio)) {
        const bool trace_given = r.Located("output.trace_period");
        const bool sample_given = r.Located("simulation.sample_period");
        const std::string sample = "simulation.sample_period = " +
                                   Num(p.simulation.sample_period) + " s" +
                                   (sample_given ? "" : " (the default)");
        if (trace_given || !sample_given) {
          r.ErrorAt("output.trace_period", "expected a multiple of " + sample + ", got " +
                                               Num(p.output.trace_period) + " s");
        } else {
          // The user wrote only the sample period: point at it, and say the trace period is
          // the default.
          r.ErrorAtPositionOf("simulation.sample_period", "output.trace_period",
                              "expected a multiple of " + sample + ", but output.trace_period "
                              "is not given and its default " +
                                  Num(p.output.trace_period) +
                                  " s is not one: write output.trace_period, or choose a "
                                  "sample_period that divides it");
        }
      }
    }
    if (r.Has(root, "certify")) ReadCertify(r, root["certify"], "certify", &p.certify);
    if (r.Has(root, "tuning")) {
      internal::ReadTuning(r, root["tuning"], "tuning", p.controller, &p.tuning);
    }
    if (r.Has(root, "scenarios")) {
      const YAML::Node list = root["scenarios"];
      if (!list.IsSequence() || list.size() == 0) {
        r.Error(list, "scenarios", "expected a non-empty list of scenarios");
      } else {
        std::set<std::string> names;
        for (std::size_t i = 0; i < list.size(); ++i) {
          scenario::Scenario s;
          const std::string path = Index("scenarios", i);
          ReadScenario(r, list[i], path, p.airframe, &s);
          if (!names.insert(s.name).second) {
            r.ErrorAt(path + ".name", "duplicate scenario name '" + s.name + "'");
          }
          p.scenarios.push_back(std::move(s));
        }
      }
    }
    if (r.Has(root, "uncertainty")) {
      internal::ReadUncertainty(r, root["uncertainty"], "uncertainty", p.scenarios, &p.uncertainty);
    }
    if (p.tuning.robust && !r.Has(root, "uncertainty")) {
      r.ErrorAt("tuning.robust", "robust tuning draws members of the uncertainty class: the "
                                 "problem needs an uncertainty: section");
    }
    // Every member of the class must be a problem that loads (stress and guarantee write them
    // out): roll and pitch offsets must keep |phi|, |theta| below 90 degrees in every scenario.
    if (p.uncertainty.present) {
      for (const auto& q : p.uncertainty.parameters) {
        if (q.target != assure::Target::kInitialAttitude || q.index > 1) continue;
        const double reach = std::max(std::abs(q.min), std::abs(q.max)) * kPi / 180.0;
        for (std::size_t i = 0; i < p.scenarios.size(); ++i) {
          const double q0 = std::abs(p.scenarios[i].initial.q[q.index]);
          if (!(q0 + reach < kPi / 2)) {
            r.ErrorAt("uncertainty.initial_state.q_deg",
                      std::string("expected offsets that keep |") + (q.index == 0 ? "phi" : "theta") +
                          "| < 90 degrees: " + Num(q0 * 180.0 / kPi) + " degrees in " +
                          Index("scenarios", i) + " plus up to " + Num(reach * 180.0 / kPi) +
                          " reaches the singularity of (5)");
            break;
          }
        }
      }
    }
    // The sampled loop's control rate against the fastest signal of every scenario (and of the
    // class's fastest member: every frequency and time scale at its largest).
    if (sim_known.loop && sim_known.control_rate && p.simulation.loop == sim::LoopType::kSampled) {
      HighestFrequency worst;
      for (std::size_t i = 0; i < p.scenarios.size(); ++i) {
        const HighestFrequency h = HighestFrequencyOf(p.scenarios[i], Index("scenarios", i));
        if (h.hz > worst.hz) worst = h;
      }
      if (p.uncertainty.present && r.errors().empty()) {
        Eigen::VectorXd x = p.uncertainty.NominalMember();
        for (std::size_t k = 0; k < p.uncertainty.parameters.size(); ++k) {
          const auto& q = p.uncertainty.parameters[k];
          if (q.target == assure::Target::kFrequencyScale ||
              q.target == assure::Target::kReferenceTimeScale) {
            x[static_cast<Eigen::Index>(k)] = q.max;
          }
        }
        const auto fastest = assure::MemberScenarios(p.scenarios, p.uncertainty, x);
        for (std::size_t i = 0; i < fastest.size(); ++i) {
          const HighestFrequency h = HighestFrequencyOf(
              fastest[i], "the class's fastest member (uncertainty: frequency_scale and time_scale "
                          "at their max) of " + Index("scenarios", i));
          if (h.hz > worst.hz) worst = h;
        }
      }
      const double rate = 1.0 / p.simulation.control_period;
      const double need = kControlRateOverSignalFrequency * worst.hz;
      if (rate < need * (1.0 - kControlRateRoundingRel)) {
        r.ErrorAt("simulation.control_rate_hz",
                  "the sampled loop's control rate " + Num(rate) + " Hz" +
                      (r.Located("simulation.control_rate_hz") ? "" : " (the default)") +
                      " is too slow for the " + Num(worst.hz) + " Hz of " + worst.where +
                      "; expected a rate >= " + Num(kControlRateOverSignalFrequency) +
                      " x that = " + Num(need) + " Hz (or loop: continuous)");
      }
    }
  }
  ThrowIfAny(r.errors());
  return p;
}

/// Problem and gains files are a few KB; anything above this is not one (and a device such as
/// /dev/zero would be read until memory runs out).
constexpr std::uintmax_t kMaxInputBytes = 16u << 20;

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::exists(status) && !std::filesystem::is_regular_file(status)) {
    throw InputError(path + ": not a regular file (expected a YAML problem or gains file)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the file");
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxInputBytes) {
      throw InputError(path + ": larger than " + std::to_string(kMaxInputBytes >> 20) +
                       " MiB; a problem or gains file is a few KB");
    }
  }
  return text;
}

ControllerSpec LoadGains(const std::string& text, const std::string& file_name) {
  YamlReader r(file_name);
  YAML::Node root;
  ControllerSpec c;
  if (internal::ParseYaml(text, "a gains file ('controller: {type, gains}', as written by "
                                 "quadtune tune)", &r, &root) &&
      r.ExpectMap(root, "", {"controller", "source"}, {"controller"}) &&
      r.Has(root, "controller")) {
    ReadController(r, root["controller"], "controller", &c);
  }
  ThrowIfAny(r.errors());
  return c;
}

}  // namespace

Problem LoadProblemString(const std::string& text, const std::string& file_name) {
  return Load(text, file_name);
}

Problem LoadProblemFile(const std::string& path) { return Load(ReadFile(path), path); }

ControllerSpec LoadGainsString(const std::string& text, const std::string& file_name) {
  return LoadGains(text, file_name);
}

ControllerSpec LoadGainsFile(const std::string& path) { return LoadGains(ReadFile(path), path); }

}  // namespace quadtune::problem
