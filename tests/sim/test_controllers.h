// Controllers with closed-form closed loops, for testing the simulator.
#pragma once

#include <cmath>
#include <limits>
#include <string_view>

#include "control/controller.h"
#include "model/airframe.h"

namespace quadtune::sim::testing {

/// Holds hover (F = m g, tau = 0) while its internal state is a harmonic oscillator
/// z' = [[0, 1], [-w^2, 0]] z, z(t) = [z0 cos wt + v0/w sin wt, -z0 w sin wt + v0 cos wt].
/// With zero disturbance the plant stays exactly at rest (choose m g exact in double, e.g. m = 1),
/// so the closed loop's only motion is the oscillator, which traces expose as d_hat = [z, 0].
class OscillatorController final : public control::Controller {
 public:
  OscillatorController(const model::Airframe& a, double w, double z0, double v0)
      : a_(a), w_(w), z0_(z0), v0_(v0) {}
  [[nodiscard]] std::string_view name() const override { return "oscillator"; }
  [[nodiscard]] int state_size() const override { return 2; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState&, const scenario::ReferenceSample&) const override {
    control::ControllerState z(2);
    z << z0_, v0_;
    return z;
  }
  using control::Controller::Evaluate;
  void Evaluate(double,
                const model::RigidState&,
                const model::AngleTrig& /*trig*/,
                const scenario::ReferenceSample&,
                const control::ControllerState& z,
                control::ControlOutput* u,
                control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    u->F = a_.m * a_.g;
    u->tau.setZero();
    if (z_dot != nullptr) {
      z_dot->resize(2);
      (*z_dot) << z[1], -w_ * w_ * z[0];
    }
    if (s != nullptr) {
      s->d_hat = Eigen::Vector3d(z[0], z[1], 0.0);
      s->tau_hat.setZero();
      s->q_d.setZero();
    }
  }
  /// Closed form of the oscillator at t.
  [[nodiscard]] Eigen::Vector2d Exact(double t) const {
    return {z0_ * std::cos(w_ * t) + v0_ / w_ * std::sin(w_ * t),
            -z0_ * w_ * std::sin(w_ * t) + v0_ * std::cos(w_ * t)};
  }

 private:
  model::Airframe a_;
  double w_, z0_, v0_;
};

/// Constant command (F, tau), no internal state; F = NaN from `nan_from` on.
class ConstantController final : public control::Controller {
 public:
  explicit ConstantController(double F, double nan_from = std::numeric_limits<double>::infinity())
      : F_(F), nan_from_(nan_from) {}
  [[nodiscard]] std::string_view name() const override { return "constant"; }
  [[nodiscard]] int state_size() const override { return 0; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState&, const scenario::ReferenceSample&) const override {
    return control::ControllerState(0);
  }
  using control::Controller::Evaluate;
  void Evaluate(double t,
                const model::RigidState&,
                const model::AngleTrig& /*trig*/,
                const scenario::ReferenceSample&,
                const control::ControllerState&,
                control::ControlOutput* u,
                control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    u->F = t >= nan_from_ ? std::numeric_limits<double>::quiet_NaN() : F_;
    u->tau.setZero();
    if (z_dot != nullptr) z_dot->resize(0);
    if (s != nullptr) *s = control::ControlSignals{};
  }

 private:
  double F_, nan_from_;
};

/// Hover command with no state; exposes the attitude and rates it measures as signals:
/// q_d = measured q, d_hat = measured q', so that sample.s - sample.x is the measurement noise.
class MeasurementEcho final : public control::Controller {
 public:
  explicit MeasurementEcho(const model::Airframe& a) : a_(a) {}
  [[nodiscard]] std::string_view name() const override { return "echo"; }
  [[nodiscard]] int state_size() const override { return 0; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState&, const scenario::ReferenceSample&) const override {
    return control::ControllerState(0);
  }
  using control::Controller::Evaluate;
  void Evaluate(double,
                const model::RigidState& y,
                const model::AngleTrig& /*trig*/,
                const scenario::ReferenceSample&,
                const control::ControllerState&,
                control::ControlOutput* u,
                control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    u->F = a_.m * a_.g;
    u->tau.setZero();
    if (z_dot != nullptr) z_dot->resize(0);
    if (s != nullptr) {
      s->q_d = y.q;
      s->d_hat = y.q_dot;
      s->tau_hat.setZero();
    }
  }

 private:
  model::Airframe a_;
};

}  // namespace quadtune::sim::testing
