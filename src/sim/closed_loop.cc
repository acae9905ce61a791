#include "sim/closed_loop.h"

#include <algorithm>
#include <cmath>

namespace quadtune::sim {

model::RigidState PlantPart(const State& x) {
  model::RigidState s;
  s.p = x.segment<3>(0);
  s.p_dot = x.segment<3>(3);
  s.q = x.segment<3>(6);
  s.q_dot = x.segment<3>(9);
  return s;
}

void SetPlantPart(const model::RigidState& s, State* x) {
  x->segment<3>(0) = s.p;
  x->segment<3>(3) = s.p_dot;
  x->segment<3>(6) = s.q;
  x->segment<3>(9) = s.q_dot;
}

ClosedLoop::ClosedLoop(const model::Airframe& airframe, const control::Controller& controller,
                       const scenario::Scenario& scenario)
    : plant_(scenario::PlantAirframe(airframe, scenario)),
      controller_(controller),
      scenario_(scenario) {
  if (!plant_.actuation.ideal()) {
    // The autopilot allocates with the rotors it knows (the nominal airframe); the rotors the
    // plant has (the scenario's lift, drag and speed scales applied) give what they give.
    allocator_.emplace(airframe.Rotors());
    const std::vector<model::Rotor> rotors = plant_.Rotors();
    plant_B_ = model::Effectiveness(rotors);
    const int n = static_cast<int>(rotors.size());
    plant_lo_.resize(n);
    plant_hi_.resize(n);
    plant_T_.resize(n);
    for (int i = 0; i < n; ++i) {
      const model::Rotor& r = rotors[static_cast<std::size_t>(i)];
      plant_lo_[i] = r.w_min * r.w_min;
      plant_hi_[i] = r.w_max * r.w_max;
      plant_T_[i] = r.time_constant;
      if (r.time_constant > 0.0) lag_states_ = n;
    }
  }
}

State ClosedLoop::InitialState() const {
  State x(size());
  SetPlantPart(scenario_.initial, &x);
  const scenario::ReferenceSample r = scenario_.reference.Sample(0.0);
  x.segment(kPlantStates, controller_.state_size()) =
      controller_.InitialState(0.0, scenario_.initial, r);
  if (lag_states_ > 0) {
    // The motors start at the speeds the first command asks for (a vehicle at rest on its
    // trajectory, not spinning up from zero).
    x.tail(lag_states_).setZero();
    control::ControlOutput u;
    control::ControllerState z_dot(controller_.state_size());
    EvaluateController(ExogenousAt(0.0), x, NoiseSample{}, &u, &z_dot, nullptr);
    const model::Allocation a =
        allocator_->Allocate(Eigen::Vector4d(u.F, u.tau[0], u.tau[1], u.tau[2]));
    x.tail(lag_states_) = a.w_squared.cwiseMax(plant_lo_).cwiseMin(plant_hi_).cwiseSqrt();
  }
  return x;
}

Exogenous ClosedLoop::ExogenousAt(double t) const {
  Exogenous e;
  e.t = t;
  e.r = scenario_.reference.Sample(t);
  e.d = scenario_.d.Value(t);
  e.tau_d = scenario_.tau_d.Value(t);
  return e;
}

void ClosedLoop::EvaluateController(const Exogenous& e, const State& x, const NoiseSample& n,
                                    control::ControlOutput* u, control::ControllerState* z_dot,
                                    Sample* sample) const {
  model::RigidState y = PlantPart(x);
  EvaluateController(e, x, n, model::AngleTrig::Of(y.q + n.q), u, z_dot, sample);
}

void ClosedLoop::EvaluateController(const Exogenous& e, const State& x, const NoiseSample& n,
                                    const model::AngleTrig& measured_trig,
                                    control::ControlOutput* u, control::ControllerState* z_dot,
                                    Sample* sample) const {
  const int nz = controller_.state_size();
  model::RigidState y = PlantPart(x);
  if (sample != nullptr) sample->x = y;
  y.q += n.q;
  y.q_dot += n.q_dot;
  const control::ControllerState z = x.segment(kPlantStates, nz);
  controller_.Evaluate(e.t, y, measured_trig, e.r, z, u, z_dot,
                       sample != nullptr ? &sample->s : nullptr);
  if (sample != nullptr) {
    sample->t = e.t;
    sample->u = *u;
    sample->r = e.r;
    sample->d = e.d;
    sample->tau_d = e.tau_d;
  }
}

void ClosedLoop::PlantDerivative(const Exogenous& e, const State& x,
                                 const control::ControlOutput& u, State* x_dot) const {
  PlantDerivative(e, x, model::AngleTrig::Of(x.segment<3>(6)), u, x_dot);
}

Eigen::Vector4d ClosedLoop::Actuate(const State& x, const control::ControlOutput& u,
                                    State* x_dot, Sample* sample) const {
  // (A2)-(A5): the rotor speeds the command asks for, within the limits the autopilot knows,
  // then within the limits the plant's rotors have.
  const model::Allocation a =
      allocator_->Allocate(Eigen::Vector4d(u.F, u.tau[0], u.tau[1], u.tau[2]));
  model::RotorVector w2 = a.w_squared.cwiseMax(plant_lo_).cwiseMin(plant_hi_);
  if (lag_states_ > 0) {
    const int off = rotor_offset();
    for (int i = 0; i < w2.size(); ++i) {
      const double T = plant_T_[i];
      const double w = x[off + i];
      if (T > 0.0) {
        // (A6) on the speed; the thrust follows the actual speed, kept within the limits.
        if (x_dot != nullptr) (*x_dot)[off + i] = model::MotorLagDerivative(w, std::sqrt(w2[i]), T);
        w2[i] = std::clamp(w * w, plant_lo_[i], plant_hi_[i]);
      } else if (x_dot != nullptr) {
        (*x_dot)[off + i] = 0.0;  // a rotor without lag follows its command at once
      }
    }
  }
  // (A1) with the plant's rotors.
  const Eigen::Vector4d wrench = plant_B_ * w2;
  if (sample != nullptr) {
    sample->realised.F = wrench[0];
    sample->realised.tau = wrench.tail<3>();
    sample->rotor_w2 = w2;
    sample->allocation_limited = a.limited;
  }
  return wrench;
}

void ClosedLoop::FillRealised(const State& x, const control::ControlOutput& applied,
                              Sample* sample) const {
  if (!allocator_) {
    sample->realised = applied;
    return;
  }
  Actuate(x, applied, nullptr, sample);
}

void ClosedLoop::PlantDerivative(const Exogenous& e, const State& x, const model::AngleTrig& trig,
                                 const control::ControlOutput& u, State* x_dot) const {
  const model::RigidState s = PlantPart(x);
  Eigen::Vector3d p_ddot, q_ddot;
  if (!allocator_) {
    model::PlantAccelerations(plant_, s, trig, u.F, u.tau, e.d, e.tau_d, &p_ddot, &q_ddot);
  } else {
    const Eigen::Vector4d wrench = Actuate(x, u, x_dot, nullptr);
    model::PlantAccelerations(plant_, s, trig, wrench[0], wrench.tail<3>(), e.d, e.tau_d,
                              &p_ddot, &q_ddot);
  }
  x_dot->segment<3>(0) = s.p_dot;
  x_dot->segment<3>(3) = p_ddot;
  x_dot->segment<3>(6) = s.q_dot;
  x_dot->segment<3>(9) = q_ddot;
}

void ClosedLoop::Derivative(const Exogenous& e, const State& x, const NoiseSample& n,
                            State* x_dot, Sample* sample) const {
  const int nz = controller_.state_size();
  x_dot->resize(size());
  control::ControlOutput u;
  control::ControllerState z_dot(nz);
  // One set of sines and cosines for plant and controller unless the measured angles differ.
  const Eigen::Vector3d q = x.segment<3>(6);
  const model::AngleTrig trig = model::AngleTrig::Of(q);
  if (n.q.isZero()) {
    EvaluateController(e, x, n, trig, &u, &z_dot, sample);
  } else {
    EvaluateController(e, x, n, model::AngleTrig::Of(q + n.q), &u, &z_dot, sample);
  }
  PlantDerivative(e, x, trig, u, x_dot);
  x_dot->segment(kPlantStates, nz) = z_dot;
  if (sample != nullptr) FillRealised(x, u, sample);
}

}  // namespace quadtune::sim
