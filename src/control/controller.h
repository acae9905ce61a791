// Controller: the interface every closed-loop law implements. A Controller is an immutable
// description (gains, airframe); its internal state z lives with the caller, and the law is
// given as outputs and dz/dt as functions of (t, measurement, reference, z), so the closed loop
// can integrate z with the plant (continuous) or advance it once per sample (sampled).
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "model/plant.h"
#include "scenario/reference.h"

namespace quadtune::control {

/// Largest internal state of any controller; fixed capacity keeps per-step code allocation-free.
inline constexpr int kMaxControllerStates = 16;
using ControllerState = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxControllerStates, 1>;

/// What the vehicle is commanded: collective thrust F [N] and torque tau [N m] of (1)-(2).
struct ControlOutput {
  double F = 0.0;
  Eigen::Vector3d tau = Eigen::Vector3d::Zero();
};

/// Signals a controller exposes for traces and metrics (NaN where a controller has no such
/// signal is not allowed: each controller fills all of them).
struct ControlSignals {
  Eigen::Vector3d d_hat = Eigen::Vector3d::Zero();    ///< Force-disturbance estimate [m/s^2].
  Eigen::Vector3d tau_hat = Eigen::Vector3d::Zero();  ///< Torque-disturbance estimate [rad/s^2].
  Eigen::Vector3d q_d = Eigen::Vector3d::Zero();      ///< Desired Euler angles [rad].
};

class Controller {
 public:
  virtual ~Controller() = default;
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  /// Identifier used in problem files and reports, e.g. "dob_dsc".
  [[nodiscard]] virtual std::string_view name() const = 0;
  /// Dimension of z, <= kMaxControllerStates.
  [[nodiscard]] virtual int state_size() const = 0;
  /// z(0) for a run starting at measurement y (filters on their input, observers at zero).
  [[nodiscard]] virtual ControllerState InitialState(double t, const model::RigidState& y,
                                                     const scenario::ReferenceSample& r) const = 0;
  /// Output u and dz/dt at (t, y, r, z). Thread-safe; never throws; `signals` may be null.
  void Evaluate(double t, const model::RigidState& y, const scenario::ReferenceSample& r,
                const ControllerState& z, ControlOutput* u, ControllerState* z_dot,
                ControlSignals* signals) const {
    Evaluate(t, y, model::AngleTrig::Of(y.q), r, z, u, z_dot, signals);
  }
  /// Same, with the sines and cosines of the measured angles given (`trig` must be
  /// model::AngleTrig::Of(y.q)): the closed loop computes them once for plant and controller.
  virtual void Evaluate(double t, const model::RigidState& y, const model::AngleTrig& trig,
                        const scenario::ReferenceSample& r, const ControllerState& z,
                        ControlOutput* u, ControllerState* z_dot,
                        ControlSignals* signals) const = 0;

 protected:
  Controller() = default;
};

}  // namespace quadtune::control
