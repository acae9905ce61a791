// Scenario: one mission a closed loop flies: reference, disturbances, measurement noise and the
// initial state. A value type; the problem file lists several.
#pragma once

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "common/random.h"
#include "model/plant.h"
#include "scenario/disturbance.h"
#include "scenario/reference.h"

namespace quadtune::scenario {

/// Gaussian noise on the measured q and q' (Section 4 of [HaPark2022]: mean 0, variance 0.001),
/// drawn once per hold period (SimulationOptions) and held (zero-order hold). Counter-based, so sample k of a seed is
/// the same number whatever the integrator or thread.
struct MeasurementNoise {
  double q_variance = 0.0;      ///< Variance of each component of the q noise [rad^2], >= 0.
  double q_dot_variance = 0.0;  ///< Variance of each component of the q' noise [rad^2/s^2], >= 0.
  std::uint64_t seed = 0;       ///< Stream seed.

  [[nodiscard]] bool enabled() const { return q_variance > 0.0 || q_dot_variance > 0.0; }
  /// Noise held over hold period number k.
  void Sample(std::uint64_t k, Eigen::Vector3d* n_q, Eigen::Vector3d* n_q_dot) const {
    const double sq = std::sqrt(q_variance), sqd = std::sqrt(q_dot_variance);
    for (int i = 0; i < 3; ++i) {
      (*n_q)[i] = sq * StandardNormalAt(seed, 6 * k + static_cast<std::uint64_t>(i));
      (*n_q_dot)[i] = sqd * StandardNormalAt(seed, 6 * k + 3 + static_cast<std::uint64_t>(i));
    }
  }
  bool operator==(const MeasurementNoise&) const = default;
};

struct Scenario {
  std::string name = "nominal";
  Reference reference;
  Disturbance d;      ///< Force-level disturbance d(t) [m/s^2] of (1).
  Disturbance tau_d;  ///< Torque-level disturbance tau_d(t) [rad/s^2] of (2).
  MeasurementNoise noise;
  model::RigidState initial;  ///< p(0), p'(0), q(0), q'(0).
  double mass_scale = 1.0;    ///< Plant mass = scale * airframe mass (robustness variants), > 0.
  /// Plant inertia = scale (per axis) * airframe inertia, > 0.
  Eigen::Vector3d inertia_scale = Eigen::Vector3d::Ones();
  double lift_scale = 1.0;         ///< Plant b = scale * airframe b, > 0.
  double drag_scale = 1.0;         ///< Plant c = scale * airframe c, > 0.
  double rotor_speed_scale = 1.0;  ///< Plant w_max = scale * airframe w_max, > 0.

  /// Whether the plant is the controller's model (every scale 1).
  [[nodiscard]] bool PlantIsModel() const {
    return mass_scale == 1.0 && inertia_scale == Eigen::Vector3d::Ones() && lift_scale == 1.0 &&
           drag_scale == 1.0 && rotor_speed_scale == 1.0;
  }
  /// Whether a scale other than the mass differs from 1 (those keys are saved only then).
  [[nodiscard]] bool HasRotorOrInertiaScales() const {
    return inertia_scale != Eigen::Vector3d::Ones() || lift_scale != 1.0 || drag_scale != 1.0 ||
           rotor_speed_scale != 1.0;
  }

  bool operator==(const Scenario&) const = default;
};

/// The airframe the plant flies in `scenario`: `model` (what the controller knows) with the
/// scenario's mass, inertia, lift, drag and rotor-speed scales applied.
[[nodiscard]] model::Airframe PlantAirframe(const model::Airframe& model,
                                            const Scenario& scenario);

}  // namespace quadtune::scenario
