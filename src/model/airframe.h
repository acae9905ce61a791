// Airframe: the immutable physical description of one quadrotor [HaPark2022, Eqs. (1)-(3)].
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"
#include "model/rotors.h"

namespace quadtune::model {

/// How the plant turns the controller's command into force and torque (docs/actuation.md).
enum class ActuationModel {
  kIdeal,   ///< The paper's plant: (F, tau) act exactly as commanded (1)-(2).
  kRotors,  ///< Allocated to the rotors, desaturated, lagged and delayed; the plant integrates
            ///< what the rotors produce.
};
[[nodiscard]] std::string_view ToString(ActuationModel model);

struct Actuation {
  ActuationModel model = ActuationModel::kIdeal;
  double delay = 0.0;  ///< Command delay [s], >= 0 (kRotors, sampled loop only).
  [[nodiscard]] bool ideal() const { return model == ActuationModel::kIdeal; }
  bool operator==(const Actuation&) const = default;
};

/// Vehicle parameters. SI units. The default rotor layout is the "+" layout of (3); `layout`
/// picks another preset built from l, b, c, w_min, w_max and motor_time_constant, or kCustom
/// with an explicit list in `custom_rotors` (then those scalars are unused).
struct Airframe {
  double m = 1.0;                                   ///< Mass m [kg], > 0.
  Eigen::Vector3d J = Eigen::Vector3d::Ones();      ///< Inertia diag(Jxx, Jyy, Jzz) [kg m^2], > 0.
  double g = 9.81;                                  ///< Gravity g [m/s^2], > 0.
  double l = 0.2;                                   ///< Arm length l [m], > 0.
  double b = 1e-5;                                  ///< Lift coefficient b [N s^2/rad^2], > 0.
  double c = 1e-7;                                  ///< Anti-torque coefficient c [N m s^2/rad^2], > 0.
  double w_max = 1000.0;                            ///< Rotor speed limit [rad/s], > 0.
  double w_min = 0.0;                ///< Slowest rotor speed [rad/s], >= 0 (presets).
  double motor_time_constant = 0.0;  ///< Motor lag [s], >= 0 (presets; 0: none).
  RotorLayout layout = RotorLayout::kQuadPlus;
  std::vector<Rotor> custom_rotors;  ///< The rotors when layout == kCustom.
  Actuation actuation;               ///< The problem's `actuation:` (ideal by default).

  /// The rotors: the preset's, or custom_rotors.
  [[nodiscard]] std::vector<Rotor> Rotors() const;
  /// Hover thrust m g [N].
  [[nodiscard]] double HoverThrust() const { return m * g; }
  /// Largest collective thrust sum_i b_i w_max,i^2 [N] (4 b w_max^2 for the "+" preset).
  [[nodiscard]] double MaxThrust() const;

  /// Every violated range, each naming its field under `prefix` (e.g. "airframe.").
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const Airframe&) const = default;
};

}  // namespace quadtune::model
