#include "app/init.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "app/diagnose.h"
#include "common/errors.h"
#include "problem/problem.h"
#include "scenario/reference.h"

namespace quadtune::app {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;

/// Computed numbers with eight digits: the start state written matches the reference to about
/// 1e-8 (a start "on the path" stays on it), and derived values stay readable.
std::string Num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.8g", v);
  return buf;
}
/// What the user gave, exactly as given.
std::string Given(double v) { return problem::ShortestNumber(v); }
/// Rounding residue of the trigonometry (cos(pi/2) = 6e-17) written as 0, in a state vector.
Eigen::Vector3d Clean(Eigen::Vector3d v) {
  for (double& x : v) x = std::abs(x) < 1e-12 ? 0.0 : x;
  return v;
}
std::string Vec(const Eigen::Vector3d& v) { return "[" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) + "]"; }

int RotorCount(model::RotorLayout layout) {
  switch (layout) {
    case model::RotorLayout::kHexaX:
      return 6;
    case model::RotorLayout::kOctaX:
      return 8;
    default:
      return 4;
  }
}

/// Attitude whose thrust direction is f (Z-Y-X Euler angles as R(q) of the plant, yaw psi).
Eigen::Vector3d AttitudeFor(const Eigen::Vector3d& f, double psi) {
  const double c = std::cos(psi), s = std::sin(psi);
  const double fx = c * f[0] + s * f[1], fy = -s * f[0] + c * f[1];
  return {std::atan2(-fy, std::hypot(fx, f[2])), std::atan2(fx, f[2]), psi};
}

void Require(bool ok, const std::string& option, const std::string& expected, double value) {
  if (!ok) throw InputError(option + " = " + Num(value) + ": expected " + expected);
}

/// Rounds a time up to a multiple of 0.5 s (so that sample and trace grids divide it).
double RoundTime(double t) { return std::ceil(t * 2.0) / 2.0; }

}  // namespace

bool ParseInitMission(const std::string& name, InitMission* mission) {
  if (name == "circle") *mission = InitMission::kCircle;
  else if (name == "figure8") *mission = InitMission::kFigure8;
  else if (name == "hover") *mission = InitMission::kHover;
  else return false;
  return true;
}

InitResult InitProblem(const InitSpec& spec) {
  // The range of multirotors that exist: a 5 g micro to a 1 t cargo drone.
  Require(std::isfinite(spec.mass) && spec.mass >= 0.005 && spec.mass <= 1000.0, "--mass",
          "a mass in [0.005, 1000] kg", spec.mass);
  Require(std::isfinite(spec.arm_length) && spec.arm_length >= 0.01 && spec.arm_length <= 10.0, "--arm-length",
          "a centre-to-rotor distance in [0.01, 10] m", spec.arm_length);
  Require(std::isfinite(spec.rotor_speed_max) && spec.rotor_speed_max > 0.0, "--rotor-speed-max", "> 0 rad/s",
          spec.rotor_speed_max);
  Require(std::isfinite(spec.gravity) && spec.gravity > 0.0, "--gravity", "> 0 m/s^2", spec.gravity);
  if (spec.layout == model::RotorLayout::kCustom) {
    throw InputError("--layout custom: init writes preset layouts only (quad_plus, quad_x, hexa_x, octa_x); edit "
                     "the file's airframe.rotors list afterwards");
  }
  InitResult out;
  const double m = spec.mass, l = spec.arm_length, g = spec.gravity, w_max = spec.rotor_speed_max;
  const int n = RotorCount(spec.layout);

  // Rotors: b from T/W when b is not given; c from the typical drag ratio.
  double b = 0.0, tw = 0.0;
  if (spec.lift_coefficient) {
    b = *spec.lift_coefficient;
    Require(std::isfinite(b) && b > 0.0, "--lift-coefficient", "> 0 N s^2/rad^2", b);
    tw = n * b * w_max * w_max / (m * g);
    if (spec.thrust_to_weight) {
      throw InputError("--thrust-to-weight and --lift-coefficient: give one (with --rotor-speed-max, either "
                       "fixes the other)");
    }
  } else {
    tw = spec.thrust_to_weight.value_or(kDefaultThrustToWeight);
    Require(std::isfinite(tw) && tw > 1.05 && tw <= 20.0, "--thrust-to-weight", "a ratio in (1.05, 20]", tw);
    b = tw * m * g / (n * w_max * w_max);
    out.assumptions.push_back(
        "lift_coefficient b = " + Num(b) + " N s^2/rad^2: from thrust-to-weight " + Num(tw) +
        (spec.thrust_to_weight ? "" : " (ASSUMED, a usual design point)") + " at rotor_speed_max " + Num(w_max) +
        " rad/s. Measure the static thrust at full throttle: b = T_max / w_max^2 per rotor");
  }
  if (!(tw <= 20.0)) {
    throw InputError("--lift-coefficient = " + Given(b) + ": thrust-to-weight " + Num(tw) + " at " + Given(w_max) +
                     " rad/s; expected at most 20 (no multirotor has more)");
  }
  if (!(tw > 1.05)) {
    throw InputError("--lift-coefficient = " + Num(b) + ": " + std::to_string(n) + " rotors give " +
                     Num(n * b * w_max * w_max) + " N at " + Num(w_max) + " rad/s, thrust-to-weight " + Num(tw) +
                     "; expected more than 1.05 (the vehicle must lift itself and have some margin)");
  }
  double c = 0.0;
  if (spec.drag_coefficient) {
    c = *spec.drag_coefficient;
    Require(std::isfinite(c) && c > 0.0, "--drag-coefficient", "> 0 N m s^2/rad^2", c);
  } else {
    c = kDefaultDragRatio * b;
    out.assumptions.push_back("drag_coefficient c = " + Num(c) + " N m s^2/rad^2: ASSUMED c/b = " +
                              Num(kDefaultDragRatio) +
                              " m (fixed-pitch propellers: 0.01-0.06 m). It sets the yaw authority only");
  }
  Eigen::Vector3d J;
  if (spec.inertia) {
    J = *spec.inertia;
    Require((J.array() > 0.0).all() && J.allFinite(), "--inertia", "three moments > 0 kg m^2", J.minCoeff());
  } else {
    const double rotors = kRotorMassShare * m, body = (1.0 - kRotorMassShare) * m, r = l / 3.0;
    const double sphere = 0.4 * body * r * r;
    J = Eigen::Vector3d(0.5 * rotors * l * l + sphere, 0.5 * rotors * l * l + sphere, rotors * l * l + sphere);
    out.assumptions.push_back("inertia " + Vec(J) + " kg m^2: ESTIMATED with " + Num(100 * kRotorMassShare) +
                              "% of the mass in the rotors at the arm length and the rest a sphere of radius "
                              "arm/3 (within about 30% for 450-class frames). Measure it (bifilar pendulum) "
                              "before trusting a certificate");
  }

  // The mission.
  const double h = 2.0;  // altitude [m]
  const double R = spec.radius.value_or(kDefaultRadius);
  Require(std::isfinite(R) && R > 0.0 && R <= 1000.0, "--radius", "a radius in (0, 1000] m", R);
  const double a_h = g * std::sqrt(tw * tw - 1.0);  // horizontal acceleration at full thrust, level flight
  const double a_c = kMissionAccelerationShare * a_h;
  std::string reference_yaml, mission_words;
  scenario::Reference ref;
  double period = 0.0;
  if (spec.mission == InitMission::kHover) {
    ref = scenario::Reference::Setpoint(Eigen::Vector3d(0, 0, h), 0.0);
    reference_yaml = "      type: setpoint\n      position: [0, 0, " + Num(h) + "]\n      yaw: 0\n";
    mission_words = "a step to a hover setpoint at " + Num(h) + " m from rest, 0.98 m off";
    period = 0.0;
  } else {
    // Figure-eight x = R sin(w t), y = R/2 sin(2 w t): its peak acceleration is about 2.1 R w^2.
    // Its speed is largest at the crossing, sqrt(2) R w (where it starts); a circle's is R w.
    const bool circle = spec.mission == InitMission::kCircle;
    const double accel_per_rw2 = circle ? 1.0 : 2.1, speed_per_rw = circle ? 1.0 : std::sqrt(2.0);
    double w = std::sqrt(a_c / (accel_per_rw2 * R));
    if (spec.speed) {
      Require(std::isfinite(*spec.speed) && *spec.speed > 0.0 && *spec.speed <= 100.0, "--speed",
              "a speed in (0, 100] m/s", *spec.speed);
      w = *spec.speed / (speed_per_rw * R);
    } else {
      out.assumptions.push_back("path speed " + Num(speed_per_rw * w * R) + " m/s (omega " + Num(w) + " rad/s): " +
                                Num(100 * kMissionAccelerationShare) +
                                "% of the horizontal acceleration the rotors can give (--speed to choose)");
    }
    period = 2 * kPi / w;
    if (spec.mission == InitMission::kCircle) {
      ref = scenario::Reference::Circle(Eigen::Vector3d(0, 0, h), R, w, 0.0);
      reference_yaml = "      type: circle\n      center: [0, 0, " + Num(h) + "]\n      radius: " + Num(R) +
                       "                   # m\n      omega: " + Num(w) + "                  # rad/s: " +
                       Num(w * R) + " m/s, one lap every " + Num(period) + " s\n      yaw: 0\n";
      mission_words = "a circle of radius " + Num(R) + " m at " + Num(w * R) + " m/s, " + Num(h) + " m up";
    } else {
      ref = scenario::Reference::Lissajous(Eigen::Vector3d(0, 0, h), Eigen::Vector3d(R, R / 2, 0),
                                           Eigen::Vector3d(w, 2 * w, 0), Eigen::Vector3d::Zero(), 0.0);
      reference_yaml = "      type: lissajous                 # x = R sin(w t), y = R/2 sin(2 w t)\n"
                       "      center: [0, 0, " + Num(h) + "]\n      amplitude: [" + Num(R) + ", " + Num(R / 2) +
                       ", 0]\n      omega: [" + Num(w) + ", " + Num(2 * w) + ", 0]   # rad/s\n      yaw: 0\n";
      mission_words = "a figure-eight " + Num(2 * R) + " m wide, " + Num(h) + " m up";
    }
  }
  const double duration = period > 0.0 ? std::clamp(RoundTime(3.0 * period), 10.0, 30.0) : 10.0;
  const double steady_from = period > 0.0 ? std::min(RoundTime(period), duration / 2) : duration / 2;

  // Disturbances (ASSUMED, stated in the file): wind and a gust as accelerations; a 3 mm
  // centre-of-mass offset and propeller imbalance as torques.
  const Eigen::Vector3d d_const(0.3, 0.15, 0.0);
  const double gust_time = RoundTime(0.6 * duration);
  // Both scale with the frame: a centre-of-mass offset of 1.2% of the arm (3 mm on a 450 frame,
  // 0.55 mm on a 92 mm micro) and an imbalance torque of 70% of its moment.
  const double com_offset = 0.012 * l;          // m
  const double com_torque = m * g * com_offset;  // N m
  const double imbalance = 0.7 * com_torque;     // N m

  // The start: on the reference (a hand-over in flight at its velocity and attitude), or, for
  // the setpoint, at rest 0.98 m off.
  const scenario::ReferenceSample r0 = ref.Sample(0.0);
  Eigen::Vector3d p0 = r0.p, v0 = r0.v, q0, qd0 = Eigen::Vector3d::Zero();
  std::string start_words;
  if (spec.mission == InitMission::kHover) {
    p0 = r0.p + Eigen::Vector3d(-0.6, 0.6, -0.5);
    v0.setZero();
    q0.setZero();
    start_words = "      # At rest and level, 0.98 m from the setpoint: a step response.\n";
  } else {
    q0 = AttitudeFor(r0.a + g * Eigen::Vector3d::UnitZ() - d_const, r0.psi);
    // The attitude the path needs turns with it: its rate by a central difference, so that
    // the start needs no attitude transient either. With dt = 1e-4 s the difference error, of
    // order dt^2 times the third derivative, is far below the 8 digits written.
    constexpr double dt = 1e-4;
    const scenario::ReferenceSample rp = ref.Sample(dt), rm = ref.Sample(-dt);
    qd0 = (AttitudeFor(rp.a + g * Eigen::Vector3d::UnitZ() - d_const, rp.psi) -
           AttitudeFor(rm.a + g * Eigen::Vector3d::UnitZ() - d_const, rm.psi)) /
          (2 * dt);
    start_words = "      # A hand-over in flight: on the path at its velocity, with the attitude its acceleration\n"
                  "      # and the steady wind need. Starting at rest instead would make the first second a\n"
                  "      # catch-up at " + Num(r0.v.norm()) + " m/s (quadtune check warns about that).\n";
  }
  const std::string layout_name(model::ToString(spec.layout));

  std::string y;
  y += "# Generated by `quadtune init` for a " + Num(m) + " kg, " + layout_name + " airframe (arm " + Num(l) +
       " m). Review every line marked ASSUMED or ESTIMATED: they are guesses, not measurements.\n";
  y += "# Next: quadtune check THIS_FILE; quadtune tune THIS_FILE; quadtune verify THIS_FILE --gains DIR/gains.yaml\n";
  y += "# (docs/new-airframe.md walks through it).\n";
  y += "schema_version: 1\n";
  y += "name: " + spec.name + "\n";
  y += "description: \"" + Num(m) + " kg " + layout_name + " airframe: " + mission_words + ", wind and a gust\"\n";
  y += "airframe:\n";
  y += "  mass: " + Given(m) + "                 # kg\n";
  y += "  inertia: " + (spec.inertia ? "[" + Given(J[0]) + ", " + Given(J[1]) + ", " + Given(J[2]) + "]" : Vec(J)) + "   # kg m^2, diag(Jxx, Jyy, Jzz)" + (spec.inertia ? "" : ", ESTIMATED") + "\n";
  y += "  gravity: " + Given(g) + "              # m/s^2\n";
  y += "  layout: " + layout_name + "\n";
  y += "  arm_length: " + Given(l) + "           # m, centre to each rotor\n";
  y += "  lift_coefficient: " + (spec.lift_coefficient ? Given(b) : Num(b)) + "     # N s^2/rad^2, thrust per rotor b w^2" +
       (spec.lift_coefficient ? "" : "; from thrust-to-weight " + Num(tw) + (spec.thrust_to_weight ? "" : ", ASSUMED")) +
       "\n";
  y += "  drag_coefficient: " + (spec.drag_coefficient ? Given(c) : Num(c)) + "     # N m s^2/rad^2, yaw torque per rotor c w^2" +
       (spec.drag_coefficient ? "" : ", ASSUMED c/b = " + Num(kDefaultDragRatio) + " m") + "\n";
  y += "  rotor_speed_max: " + Given(w_max) + "       # rad/s\n";
  y += "controller:\n";
  y += "  type: dob_dsc\n";
  y += "  gains:                   # a start for tuning: the gains of Section 4 of Ha & Park\n";
  y += "    K1: [3, 3, 3]          # 1/s, decay rate of e_1, the velocity surface (F and alpha_1, (15))\n";
  y += "    K2: [5, 5, 5]          # 1/s, decay rate of e_2, the attitude error (alpha_2, (22))\n";
  y += "    K3: [5, 5, 5]          # 1/s, decay rate of e_3, the attitude-rate error (tau, (27))\n";
  y += "    L1: [10, 10, 10]       # 1/s, bandwidth of the force disturbance observer (16)-(17)\n";
  y += "    L2: [10, 10, 10]       # 1/s, bandwidth of the torque disturbance observer (28)-(29)\n";
  y += "    Gamma_p: [1, 1, 1]     # 1/s, weight of e_p in e_1 = Phi (e_p' + Gamma_p e_p) (8): e_p's decay rate\n";
  y += "    Gamma1: [0.01, 0.01]   # s, time constant of the filter on alpha_1, the attitude command (11)\n";
  y += "    Gamma2: [0.01, 0.01, 0.01]  # s, time constant of the filter on alpha_2, the rate command (11)\n";
  y += "    eps2: 0.5              # m/s^2, the value of zeta when eps_1 = 0 (keeps F/m defined)\n";
  y += "simulation:\n";
  y += "  duration: " + Num(duration) + "             # s" +
       (period > 0.0 ? ": " + Num(std::round(10 * duration / period) / 10) + " laps of " + Num(period) + " s" : "") +
       "\n";
  y += "  loop: continuous\n  integrator: dopri5\n  rtol: 1.0e-5\n  atol: 1.0e-7\n";
  y += "  sample_period: 0.005      # s, metrics grid\n";
  y += "  noise_period: 0.004       # s, measurement noise held over 4 ms (250 Hz)\n";
  y += "  tilt_limit_deg: 85\n  position_error_limit: 50  # m\n";
  y += "metrics:\n";
  y += "  steady_state_from: " + Num(steady_from) + "     # s, after " +
       (period > 0.0 && steady_from >= period ? "the first lap" : "the first half of the run") + "\n";
  y += "  settling_band: 0.05       # rad, on ||q - q_d||\n";
  y += "output:\n  trace_period: 0.05        # s\n";

  // Tuning: quad_450's boxes (log scales, lower bounds with a margin above Theorem 1's
  // structural conditions), goals scaled to the airframe.
  const model::Airframe frame = [&] {
    problem::Problem p;
    p.airframe.m = m;
    p.airframe.J = J;
    p.airframe.g = g;
    p.airframe.l = l;
    p.airframe.b = b;
    p.airframe.c = c;
    p.airframe.w_max = w_max;
    p.airframe.layout = spec.layout;
    return p.airframe;
  }();
  problem::Problem probe;
  probe.airframe = frame;
  const Diagnosis d0 = Diagnose(probe);
  double roll_pitch_authority = std::numeric_limits<double>::infinity();
  for (const Quantity& q : d0.airframe) {
    if (q.name == "roll_torque_authority" || q.name == "pitch_torque_authority") {
      roll_pitch_authority = std::min(roll_pitch_authority, q.value);
    }
  }
  const double torque_target = 0.5 * roll_pitch_authority;
  const double rmse_target = spec.mission == InitMission::kHover ? 0.005 : std::max(0.002, 0.002 * R);
  y += "tuning:\n";
  y += "  # One value per gain matrix, log scales. Lower bounds keep Theorem 1's structural conditions\n";
  y += "  # (K1, K2, L1, L2 > 1/2, K3 > 0) with a margin; Gamma1, Gamma2 are time constants in seconds.\n";
  y += "  gains:\n";
  y += "    K1: {min: 0.6, max: 20, scale: log, tie: all}\n";
  y += "    K2: {min: 0.6, max: 30, scale: log, tie: all}\n";
  y += "    K3: {min: 0.5, max: 50, scale: log, tie: all}\n";
  y += "    L1: {min: 0.6, max: 50, scale: log, tie: all}\n";
  y += "    L2: {min: 0.6, max: 100, scale: log, tie: all}\n";
  y += "    Gamma_p: {min: 0.2, max: 5, scale: log, tie: all}\n";
  y += "    Gamma1: {min: 0.002, max: 0.1, scale: log, tie: all}\n";
  y += "    Gamma2: {min: 0.002, max: 0.1, scale: log, tie: all}\n";
  y += "  goals:\n";
  y += "    - {metric: rmse_steady, target: " + Num(rmse_target) + "}        # m, steady tracking error\n";
  y += "    # N m, peak |tau|: half the roll/pitch torque the rotors give about hover (" +
       Num(roll_pitch_authority) + " N m)\n";
  y += "    - {metric: torque_abs_max, target: " + Num(torque_target) + "}\n";
  y += "    - {metric: input_overshoot_thrust, target: 0.3}  # (max F - max_ss F) / max_ss F\n";
  y += "    # Hard: no saturated sample (any target below one sample's share means none).\n";
  y += "    - {metric: saturation_fraction, target: 1.0e-6, hard: true}\n";
  y += "  aggregate: max            # the worst goal (each normalised by its target) is minimised\n";
  y += "  scenarios: worst\n  starts: 1\n  seed: 1\n";
  y += "  # No stages: the default search (CMA-ES with restarts, then a minimax polish), 500\n";
  y += "  # evaluations unless --budget says otherwise.\n";

  auto scenario_yaml = [&](const std::string& sname, bool noisy) {
    std::string s;
    s += "  - name: " + sname + "\n";
    if (noisy) s += "    # The same flight with measurement noise on the attitude and its rate.\n";
    s += "    reference:\n" + reference_yaml;
    s += "    initial_state:\n";
    if (!noisy) s += start_words;
    s += "      p: " + Vec(Clean(p0)) + "            # m\n";
    s += "      p_dot: " + Vec(Clean(v0)) + "        # m/s\n";
    s += "      q_deg: " + Vec(Clean(q0 * kDeg)) + "        # roll, pitch, yaw [deg]\n";
    s += "      q_dot: " + Vec(Clean(qd0)) + "          # rad/s\n";
    s += "    force_disturbance:          # m/s^2 (force / mass)\n";
    if (!noisy) {
      s += "      # ASSUMED: a steady wind, slow turbulence and a gust rising over 0.3 s.\n";
    }
    s += "      constant: " + Vec(d_const) + "\n";
    s += "      sinusoids:\n        - {axis: x, amplitude: 0.2, frequency_hz: 0.3}\n";
    s += "      steps:\n        - {time: " + Num(gust_time) + ", rise_time: 0.3, value: [0.6, -0.4, 0]}\n";
    s += "    torque_disturbance:\n";
    if (!noisy) {
      s += "      # ASSUMED: a " + Num(1000 * com_offset) + " mm centre-of-mass offset (" + Num(com_torque) +
           " N m on roll and pitch) and propeller\n"
           "      # imbalance, as torques in N m (the _Nm keys; divided by J at load: the _rad_s2 keys\n"
           "      # give the angular acceleration itself).\n";
    }
    s += "      constant_Nm: " + Vec(Eigen::Vector3d(com_torque, -com_torque, 0.0)) + "\n";
    s += "      sinusoids:\n";
    s += "        - {axis: x, amplitude_Nm: " + Num(imbalance) + ", frequency_hz: 3}\n";
    s += "        - {axis: y, amplitude_Nm: " + Num(imbalance) + ", frequency_hz: 2, phase_deg: 30}\n";
    if (noisy) {
      s += "    # ASSUMED: 0.2 deg rms on q and 0.5 deg/s rms on q' (a PX4-class IMU and estimator).\n";
      s += "    noise: {q_std_deg: 0.2, q_dot_std_deg_s: 0.5, seed: 7}\n";
    }
    return s;
  };
  y += "scenarios:\n";
  y += scenario_yaml("nominal", false);
  y += scenario_yaml("noisy", true);

  // Loaded back: a file init writes always loads (its name is checked here too).
  const problem::Problem loaded = problem::LoadProblemString(y, spec.name + ".yaml");
  for (const Warning& w : Diagnose(loaded).warnings) out.warnings.push_back(w.key_path + ": " + w.message);
  out.yaml = std::move(y);
  return out;
}

}  // namespace quadtune::app
