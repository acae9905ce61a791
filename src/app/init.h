// `quadtune init`: a first problem file for a new airframe from the few numbers a builder knows
// (mass, arm length; inertia, rotor constants or thrust-to-weight if known), with a mission
// that starts consistently, a noisy copy of it, and a tuning section with boxes and goals
// scaled to the airframe. Every number it had to assume is listed (InitResult::assumptions)
// and written as a comment beside its key, so the file says what to measure next.
//
// The file is loaded back and diagnosed (app/diagnose.h) before it is returned: `init` never
// writes a problem that does not load.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/rotors.h"

namespace quadtune::app {

enum class InitMission {
  kCircle,   ///< A horizontal circle, joined in flight (a hand-over at the path's speed).
  kFigure8,  ///< A figure-eight (Lissajous 1:2), joined in flight.
  kHover,    ///< A setpoint: a step of about 1 m from rest, for step-response numbers.
};
/// "circle", "figure8", "hover"; false for another name.
[[nodiscard]] bool ParseInitMission(const std::string& name, InitMission* mission);

/// What the user knows. Unset optionals are estimated (and the estimate is listed).
struct InitSpec {
  std::string name = "my_quad";
  double mass = 0.0;        ///< [kg], > 0.
  double arm_length = 0.0;  ///< Centre to rotor [m], > 0.
  model::RotorLayout layout = model::RotorLayout::kQuadX;
  std::optional<Eigen::Vector3d> inertia;   ///< diag(Jxx, Jyy, Jzz) [kg m^2].
  std::optional<double> lift_coefficient;   ///< b [N s^2/rad^2].
  std::optional<double> thrust_to_weight;   ///< sum b w_max^2 / (m g); used when b is unset.
  double rotor_speed_max = 1000.0;          ///< w_max [rad/s].
  std::optional<double> drag_coefficient;   ///< c [N m s^2/rad^2].
  InitMission mission = InitMission::kCircle;
  std::optional<double> radius;  ///< Circle radius or figure-eight half-width [m].
  std::optional<double> speed;   ///< Path speed [m/s] (circle, figure-eight).
  double gravity = 9.81;         ///< [m/s^2].
};

// Defaults, each the middle of the range of small electric multirotors (0.3-10 kg).
/// Thrust-to-weight when neither b nor T/W is given: the usual design point of a camera or
/// survey multirotor (racers are at 4-10, heavy lifters at 1.6-1.8).
inline constexpr double kDefaultThrustToWeight = 2.0;
/// Drag-torque to thrust ratio c/b [m] of fixed-pitch propellers: 0.01-0.06 m (the PX4 iris
/// model has 0.06, a 10" APC propeller about 0.016).
inline constexpr double kDefaultDragRatio = 0.016;
/// Inertia estimate: this share of the mass in the four (or n) motor-and-propeller groups as
/// point masses at the arm length, the rest a solid sphere of radius arm / 3 at the centre. On
/// the PX4 iris (1.5 kg, 0.2555 m) it gives Jxx 0.022 against 0.029 kg m^2: within 30%.
inline constexpr double kRotorMassShare = 0.4;
/// Circle speed rule: centripetal acceleration this share of the horizontal acceleration the
/// rotors can give at full thrust, g sqrt(T/W^2 - 1): room for the tracking transients.
inline constexpr double kMissionAccelerationShare = 0.15;
inline constexpr double kDefaultRadius = 2.0;  ///< [m]

struct InitResult {
  std::string yaml;                      ///< The problem file, commented.
  std::vector<std::string> assumptions;  ///< One line per estimated number.
  std::vector<std::string> warnings;     ///< What `quadtune check` warns about the result.
};

/// @throws InputError naming the option (--mass, ...) for a value out of range, or when the
/// rotors cannot lift the vehicle.
[[nodiscard]] InitResult InitProblem(const InitSpec& spec);

}  // namespace quadtune::app
