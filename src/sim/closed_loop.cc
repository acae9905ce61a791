#include "sim/closed_loop.h"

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
      scenario_(scenario) {}

State ClosedLoop::InitialState() const {
  State x(size());
  SetPlantPart(scenario_.initial, &x);
  const scenario::ReferenceSample r = scenario_.reference.Sample(0.0);
  x.tail(controller_.state_size()) = controller_.InitialState(0.0, scenario_.initial, r);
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
  const control::ControllerState z = x.tail(nz);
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

void ClosedLoop::PlantDerivative(const Exogenous& e, const State& x, const model::AngleTrig& trig,
                                 const control::ControlOutput& u, State* x_dot) const {
  const model::RigidState s = PlantPart(x);
  Eigen::Vector3d p_ddot, q_ddot;
  model::PlantAccelerations(plant_, s, trig, u.F, u.tau, e.d, e.tau_d, &p_ddot, &q_ddot);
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
  x_dot->tail(nz) = z_dot;
}

}  // namespace quadtune::sim
