// ClosedLoop: plant (1)-(2) + controller + scenario as one ODE x' = f(t, x). For DOB-DSC the
// state has 23 numbers: p, p', q, q' (12) followed by the controller's internal state (11);
// with `actuation: rotors` and a motor lag, the n rotor speeds follow (docs/actuation.md).
#pragma once

#include <optional>

#include <Eigen/Core>

#include "control/controller.h"
#include "model/airframe.h"
#include "model/plant.h"
#include "model/rotors.h"
#include "scenario/scenario.h"

namespace quadtune::sim {

inline constexpr int kPlantStates = 12;
inline constexpr int kMaxStates =
    kPlantStates + control::kMaxControllerStates + model::kMaxRotors;
using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxStates, 1>;

/// Measurement noise held over one sample: added to the measured q and q'.
struct NoiseSample {
  Eigen::Vector3d q = Eigen::Vector3d::Zero();
  Eigen::Vector3d q_dot = Eigen::Vector3d::Zero();
};

/// Every signal of the loop at one time; what traces and metrics are made of.
struct Sample {
  double t = 0.0;                 ///< [s]
  model::RigidState x;            ///< True plant state.
  control::ControlOutput u;       ///< Commanded F [N], tau [N m].
  /// What acts on the plant: u for the ideal plant; B w^2 of the rotors' actual speeds with
  /// `actuation: rotors`. In the sampled loop, what acts at t (a delayed command).
  control::ControlOutput realised;
  model::RotorVector rotor_w2;    ///< Actual squared rotor speeds (empty for the ideal plant).
  bool allocation_limited = false;  ///< The allocator held some rotor at a limit.
  control::ControlSignals s;      ///< Estimates and desired angles.
  Eigen::Vector3d d = Eigen::Vector3d::Zero();      ///< True d(t) [m/s^2].
  Eigen::Vector3d tau_d = Eigen::Vector3d::Zero();  ///< True tau_d(t) [rad/s^2].
  scenario::ReferenceSample r{};  ///< Reference at t.
};

/// The inputs of the loop that depend on time only: reference and true disturbances.
/// Computed once per distinct time so that integrator stages at equal times share them.
struct Exogenous {
  double t = 0.0;
  scenario::ReferenceSample r{};
  Eigen::Vector3d d = Eigen::Vector3d::Zero();      ///< d(t) [m/s^2].
  Eigen::Vector3d tau_d = Eigen::Vector3d::Zero();  ///< tau_d(t) [rad/s^2].
};

[[nodiscard]] model::RigidState PlantPart(const State& x);
void SetPlantPart(const model::RigidState& s, State* x);

class ClosedLoop {
 public:
  /// `airframe` is the nominal airframe; the plant uses it with the scenario's mass scale.
  /// The references must outlive the ClosedLoop.
  ClosedLoop(const model::Airframe& airframe, const control::Controller& controller,
             const scenario::Scenario& scenario);

  [[nodiscard]] int size() const { return kPlantStates + controller_.state_size() + lag_states_; }
  /// Index of the first rotor speed in the state (== size() without a motor lag).
  [[nodiscard]] int rotor_offset() const { return kPlantStates + controller_.state_size(); }
  /// The allocator of `actuation: rotors` (built from the nominal airframe: the autopilot's);
  /// null for the ideal plant.
  [[nodiscard]] const model::Allocator* allocator() const {
    return allocator_ ? &*allocator_ : nullptr;
  }
  [[nodiscard]] State InitialState() const;

  /// Reference and disturbances at t.
  [[nodiscard]] Exogenous ExogenousAt(double t) const;

  /// Continuous loop: x' = f(t, x) with the controller seeing q + n.q, q' + n.q_dot.
  /// Fills `sample` at (t, x) when not null.
  void Derivative(double t, const State& x, const NoiseSample& n, State* x_dot,
                  Sample* sample) const {
    Derivative(ExogenousAt(t), x, n, x_dot, sample);
  }
  /// Same, with the time-dependent inputs already evaluated at e.t.
  void Derivative(const Exogenous& e, const State& x, const NoiseSample& n, State* x_dot,
                  Sample* sample) const;

  /// Controller alone at (e.t, x): output, dz/dt and signals (for the sampled loop).
  void EvaluateController(const Exogenous& e, const State& x, const NoiseSample& n,
                          control::ControlOutput* u, control::ControllerState* z_dot,
                          Sample* sample) const;

  /// Same, with the sines and cosines of the measured angles q + n.q given.
  void EvaluateController(const Exogenous& e, const State& x, const NoiseSample& n,
                          const model::AngleTrig& measured_trig, control::ControlOutput* u,
                          control::ControllerState* z_dot, Sample* sample) const;
  /// Fills sample->realised, rotor_w2 and allocation_limited for `applied` acting at state x.
  void FillRealised(const State& x, const control::ControlOutput& applied, Sample* sample) const;

  /// Plant alone with the command held: the first 12 entries of x' and the rotor speeds'
  /// derivatives (sampled loop); the controller's entries are left as they are.
  void PlantDerivative(const Exogenous& e, const State& x, const control::ControlOutput& u,
                       State* x_dot) const;
  /// Same, with the sines and cosines of the true angles given.
  void PlantDerivative(const Exogenous& e, const State& x, const model::AngleTrig& trig,
                       const control::ControlOutput& u, State* x_dot) const;
  void PlantDerivative(double t, const State& x, const control::ControlOutput& u,
                       State* x_dot) const {
    PlantDerivative(ExogenousAt(t), x, u, x_dot);
  }

  [[nodiscard]] const model::Airframe& plant_airframe() const { return plant_; }
  [[nodiscard]] const control::Controller& controller() const { return controller_; }
  [[nodiscard]] const scenario::Scenario& scenario() const { return scenario_; }

 private:
  /// [F, tau] acting on the plant for command u at state x (the rotors' B w^2), with the rotor
  /// speeds' derivatives written to x_dot when not null.
  Eigen::Vector4d Actuate(const State& x, const control::ControlOutput& u, State* x_dot,
                          Sample* sample) const;

  model::Airframe plant_;
  const control::Controller& controller_;
  const scenario::Scenario& scenario_;
  std::optional<model::Allocator> allocator_;  // actuation: rotors, the nominal rotors
  model::EffectivenessMatrix plant_B_;         // B of the plant's rotors (scales applied)
  model::RotorVector plant_lo_, plant_hi_;     // their w_min^2, w_max^2
  model::RotorVector plant_T_;                 // their motor time constants [s]
  int lag_states_ = 0;                         // n when some rotor has a time constant
};

}  // namespace quadtune::sim
