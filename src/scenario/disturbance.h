// Disturbances of Assumption 1 [HaPark2022]: per axis a constant, smoothed steps and a sum of
// sinusoids, with the exact bound on the norm of the derivative that the certificate needs.
// Force-level d is in m/s^2 (an acceleration, as in (1)); torque-level tau_d in rad/s^2 (2).
#pragma once

#include <array>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "scenario/sinusoid.h"

namespace quadtune::scenario {

/// value * clamp((t - time)/rise_time, 0, 1): a ramp, or a jump when rise_time == 0.
struct StepTerm {
  double time = 0.0;        ///< Start [s].
  double rise_time = 0.0;   ///< Ramp duration [s], >= 0; 0 is a discontinuous jump.
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  ///< Change after the ramp.
  bool operator==(const StepTerm&) const = default;
};

/// d(t) = constant + sum of steps + per-axis sinusoids.
struct Disturbance {
  std::array<SinusoidSignal, 3> axes{};  ///< Constant (offset) and sinusoids, per axis.
  std::vector<StepTerm> steps;

  [[nodiscard]] Eigen::Vector3d Value(double t) const;
  /// d'(t): sum A w cos(w t + phase) per axis plus the slope value / rise_time of each ramp
  /// inside its rise window. A jump (rise_time == 0) has no derivative; it is left out here and
  /// HasJump() says so.
  [[nodiscard]] Eigen::Vector3d Derivative(double t) const;
  /// Whether a step with a non-zero value has rise_time == 0 (sup ||d'|| is then infinite).
  [[nodiscard]] bool HasJump() const;
  /// Per-axis bound on |d_i'|: sum |A| w + sum |step_i| / rise_time (infinite for a jump).
  [[nodiscard]] Eigen::Vector3d DerivativeBoundPerAxis() const;
  /// delta >= sup ||d'||: the norm of the per-axis bounds (Assumption 1).
  [[nodiscard]] double DerivativeBound() const { return DerivativeBoundPerAxis().norm(); }
  [[nodiscard]] bool IsZero() const;

  bool operator==(const Disturbance&) const = default;
};

}  // namespace quadtune::scenario
