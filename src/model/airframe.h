// Airframe: the immutable physical description of one quadrotor [HaPark2022, Eqs. (1)-(3)].
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"

namespace quadtune::model {

/// Vehicle parameters. SI units; the rotor layout is the "+" layout of (3).
struct Airframe {
  double m = 1.0;                                   ///< Mass m [kg], > 0.
  Eigen::Vector3d J = Eigen::Vector3d::Ones();      ///< Inertia diag(Jxx, Jyy, Jzz) [kg m^2], > 0.
  double g = 9.81;                                  ///< Gravity g [m/s^2], > 0.
  double l = 0.2;                                   ///< Arm length l [m], > 0.
  double b = 1e-5;                                  ///< Lift coefficient b [N s^2/rad^2], > 0.
  double c = 1e-7;                                  ///< Anti-torque coefficient c [N m s^2/rad^2], > 0.
  double w_max = 1000.0;                            ///< Rotor speed limit [rad/s], > 0.

  /// Hover thrust m g [N].
  [[nodiscard]] double HoverThrust() const { return m * g; }
  /// Largest collective thrust 4 b w_max^2 [N].
  [[nodiscard]] double MaxThrust() const { return 4.0 * b * w_max * w_max; }

  /// Every violated range, each naming its field under `prefix` (e.g. "airframe.").
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const Airframe&) const = default;
};

}  // namespace quadtune::model
