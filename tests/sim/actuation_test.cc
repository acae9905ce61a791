// The rotor chain in the loop (actuation: rotors): a motor lag follows exp(-t/T) in closed
// form, a command delay shifts a thrust step by exactly its length (whole periods and a
// fraction of one), and what the rotors realise is what the allocator gives.
#include <cmath>
#include <limits>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>

#include "control/controller.h"
#include "model/airframe.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"

namespace quadtune::sim {
namespace {

/// Collective thrust F0 before t1 and F1 from t1 on; no torque, no internal state.
class ThrustStep final : public control::Controller {
 public:
  ThrustStep(double F0, double F1, double t1) : F0_(F0), F1_(F1), t1_(t1) {}
  [[nodiscard]] std::string_view name() const override { return "thrust_step"; }
  [[nodiscard]] int state_size() const override { return 0; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState&, const scenario::ReferenceSample&) const override {
    return control::ControllerState(0);
  }
  using control::Controller::Evaluate;
  void Evaluate(double t, const model::RigidState&, const model::AngleTrig&,
                const scenario::ReferenceSample&, const control::ControllerState&,
                control::ControlOutput* u, control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    u->F = t < t1_ ? F0_ : F1_;
    u->tau.setZero();
    if (z_dot != nullptr) z_dot->resize(0);
    if (s != nullptr) *s = control::ControlSignals{};
  }

 private:
  double F0_, F1_, t1_;
};

/// F = 4 b (w0 + r t)^2: each rotor of a symmetric quad is asked for w0 + r t, a ramp whose
/// lagged response has a closed form.
class SpeedRamp final : public control::Controller {
 public:
  SpeedRamp(double b, double w0, double r) : b_(b), w0_(w0), r_(r) {}
  [[nodiscard]] std::string_view name() const override { return "speed_ramp"; }
  [[nodiscard]] int state_size() const override { return 0; }
  [[nodiscard]] control::ControllerState InitialState(
      double, const model::RigidState&, const scenario::ReferenceSample&) const override {
    return control::ControllerState(0);
  }
  using control::Controller::Evaluate;
  void Evaluate(double t, const model::RigidState&, const model::AngleTrig&,
                const scenario::ReferenceSample&, const control::ControllerState&,
                control::ControlOutput* u, control::ControllerState* z_dot,
                control::ControlSignals* s) const override {
    const double w = w0_ + r_ * t;
    u->F = 4.0 * b_ * w * w;
    u->tau.setZero();
    if (z_dot != nullptr) z_dot->resize(0);
    if (s != nullptr) *s = control::ControlSignals{};
  }

 private:
  double b_, w0_, r_;
};

class Keep final : public SampleObserver {
 public:
  void OnSample(std::int64_t, const Sample& s) override { samples.push_back(s); }
  std::vector<Sample> samples;
};

/// A 1 kg quad-X with rotors that can lift 4 times its weight.
model::Airframe QuadX() {
  model::Airframe a;
  a.m = 1.0;
  a.g = 9.81;
  a.J = Eigen::Vector3d(0.01, 0.01, 0.02);
  a.l = 0.2;
  a.b = 1e-5;
  a.c = 1e-7;
  a.w_max = 1000.0;
  a.layout = model::RotorLayout::kQuadX;
  a.actuation.model = model::ActuationModel::kRotors;
  return a;
}

// A control period that is exact in binary, so period boundaries land on t1 exactly.
constexpr double kTc = 1.0 / 512.0;
constexpr double kT1 = 0.25;  // 128 periods

SimulationOptions Sampled(double duration) {
  SimulationOptions o;
  o.duration = duration;
  o.loop = LoopType::kSampled;
  o.integrator = IntegratorType::kRk4;
  o.control_period = kTc;
  o.step = kTc;
  o.sample_period = kTc;
  return o;
}

/// RK4 on w' = (w_c - w) / T with h / T = 0.039: local error ~ (h/T)^5 / 120 ~ 1e-9 relative,
/// summed over the 100-odd steps of the transient; 1e-7 relative leaves a factor 10 over that.
constexpr double kLagRelTol = 1e-7;

TEST(MotorLag, StepResponseIsTheClosedFormExponential) {
  // The sampled loop holds each command over a period: a step at a period boundary reaches
  // the motors exactly there.
  model::Airframe a = QuadX();
  const double T = 0.05;
  a.motor_time_constant = T;
  const double F0 = a.m * a.g, F1 = 1.3 * a.m * a.g;
  const ThrustStep c(F0, F1, kT1);
  const scenario::Scenario s;
  const ClosedLoop loop(a, c, s);
  ASSERT_EQ(loop.size(), kPlantStates + 4);
  // Every rotor takes F / (4 b) in the minimum-norm allocation of a symmetric layout.
  const double w0 = std::sqrt(F0 / (4.0 * a.b)), w1 = std::sqrt(F1 / (4.0 * a.b));
  Keep keep;
  const SimulationResult r = Simulate(loop, Sampled(300.0 * kTc), &keep);
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(keep.samples.size(), 301U);
  for (const Sample& x : keep.samples) {
    const double expected = x.t < kT1 ? w0 : w1 + (w0 - w1) * std::exp(-(x.t - kT1) / T);
    ASSERT_EQ(x.rotor_w2.size(), 4);
    for (int i = 0; i < 4; ++i) {
      ASSERT_NEAR(std::sqrt(x.rotor_w2[i]), expected, kLagRelTol * w1)
          << "t = " << x.t << " rotor " << i;
    }
    // The realised thrust is b sum w_i^2 of the lagged speeds, not the command.
    ASSERT_NEAR(x.realised.F, 4.0 * a.b * expected * expected, 4.0 * kLagRelTol * F1)
        << "t = " << x.t;
  }
}

TEST(MotorLag, RampResponseIsTheClosedFormInTheContinuousLoop) {
  // w' = (w0 + r t - w) / T from w(0) = w0: w(t) = w0 + r (t - T (1 - exp(-t / T))). A smooth
  // command, because the continuous loop evaluates the controller inside each step.
  model::Airframe a = QuadX();
  const double T = 0.05, w0 = 500.0, ramp = 200.0;
  a.motor_time_constant = T;
  const SpeedRamp c(a.b, w0, ramp);
  const scenario::Scenario s;
  const ClosedLoop loop(a, c, s);
  for (IntegratorType integrator : {IntegratorType::kRk4, IntegratorType::kDopri5}) {
    SimulationOptions o = Sampled(300.0 * kTc);
    o.loop = LoopType::kContinuous;
    o.integrator = integrator;
    o.rtol = 1e-10;  // Dormand-Prince held to below kLagRelTol
    o.atol = 1e-10;
    Keep keep;
    const SimulationResult r = Simulate(loop, o, &keep);
    ASSERT_TRUE(r.ok()) << r.message;
    ASSERT_EQ(keep.samples.size(), 301U);
    for (const Sample& x : keep.samples) {
      const double expected = w0 + ramp * (x.t - T * (1.0 - std::exp(-x.t / T)));
      for (int i = 0; i < 4; ++i) {
        ASSERT_NEAR(std::sqrt(x.rotor_w2[i]), expected, kLagRelTol * expected)
            << ToString(integrator) << " t = " << x.t << " rotor " << i;
      }
    }
  }
}

/// The vertical motion is p_z'' = F/m - g, piecewise constant: RK4 integrates it exactly, so
/// only rounding of B P (1e-16 relative) and of t is left; 1e-9 m is far below the smallest
/// shift looked for (a delay of 1e-3 s moves z by ~1e-4 m at these accelerations).
constexpr double kDelayPositionTol = 1e-9;

void ExpectStepAt(double delay) {
  model::Airframe a = QuadX();
  a.actuation.delay = delay;
  const double F0 = a.m * a.g, F1 = 1.2 * a.m * a.g;
  const ThrustStep c(F0, F1, kT1);
  const scenario::Scenario s;
  const ClosedLoop loop(a, c, s);
  Keep keep;
  const SimulationResult r = Simulate(loop, Sampled(0.5), &keep);
  ASSERT_TRUE(r.ok()) << r.message;
  const double ts = kT1 + delay;  // when the step reaches the rotors
  const double acc = F1 / a.m - a.g;
  for (const Sample& x : keep.samples) {
    const double dt = std::max(0.0, x.t - ts);
    ASSERT_NEAR(x.x.p.z(), 0.5 * acc * dt * dt, kDelayPositionTol)
        << "delay " << delay << " t = " << x.t;
    // The sample shows the command computed now and the (delayed) one acting now.
    EXPECT_EQ(x.u.F, x.t < kT1 ? F0 : F1);
    const double acting = x.t < ts ? F0 : F1;
    EXPECT_NEAR(x.realised.F, acting, 1e-12 * F1) << "delay " << delay << " t = " << x.t;
  }
}

TEST(CommandDelay, WholePeriodsShiftTheStepByExactlyTheDelay) { ExpectStepAt(5.0 * kTc); }

TEST(CommandDelay, AFractionOfAPeriodShiftsTheStepByExactlyTheDelay) {
  ExpectStepAt(5.0 * kTc + 0.375 * kTc);
  ExpectStepAt(0.5 * kTc);
}

TEST(CommandDelay, NoDelayStepsAtTheCommand) { ExpectStepAt(0.0); }

TEST(RotorPlant, IdealAndRotorsAgreeWhenNothingSaturates) {
  // A hover step within the limits, no lag, no delay: the rotors realise the command, so
  // the two plants fly the same trajectory up to the rounding of B P.
  model::Airframe rotors = QuadX();
  model::Airframe ideal = rotors;
  ideal.actuation = model::Actuation{};
  const ThrustStep c(rotors.m * rotors.g, 1.1 * rotors.m * rotors.g, kT1);
  const scenario::Scenario s;
  const ClosedLoop a(rotors, c, s), b(ideal, c, s);
  Keep ka, kb;
  ASSERT_TRUE(Simulate(a, Sampled(0.5), &ka).ok());
  ASSERT_TRUE(Simulate(b, Sampled(0.5), &kb).ok());
  ASSERT_EQ(ka.samples.size(), kb.samples.size());
  for (std::size_t i = 0; i < ka.samples.size(); ++i) {
    ASSERT_NEAR(ka.samples[i].x.p.z(), kb.samples[i].x.p.z(), kDelayPositionTol);
    EXPECT_FALSE(ka.samples[i].allocation_limited);
  }
}

TEST(RotorPlant, AThrustBeyondTheRotorsIsNotFlown) {
  // Ask for 10 m g from rotors that give 4 m g: the plant climbs at (4 m g - m g) / m at most.
  model::Airframe a = QuadX();
  const double F_max = a.MaxThrust();
  const ThrustStep c(a.m * a.g, 10.0 * a.m * a.g, kT1);
  const scenario::Scenario s;
  const ClosedLoop loop(a, c, s);
  Keep keep;
  ASSERT_TRUE(Simulate(loop, Sampled(0.5), &keep).ok());
  const double acc = F_max / a.m - a.g;
  for (const Sample& x : keep.samples) {
    const double dt = std::max(0.0, x.t - kT1);
    ASSERT_NEAR(x.x.p.z(), 0.5 * acc * dt * dt, kDelayPositionTol) << "t = " << x.t;
    if (x.t >= kT1) {
      EXPECT_TRUE(x.allocation_limited);
      EXPECT_NEAR(x.realised.F, F_max, 1e-12 * F_max);
    }
  }
}

TEST(RotorPlant, TheAutopilotAllocatesWithTheNominalRotorsAndThePlantFliesItsOwn) {
  // A scenario whose rotors give 80% of the nominal lift: the allocation is the nominal one, so
  // the realised thrust is 0.8 times the command (nothing at a limit), and the vehicle sinks at
  // (0.8 F - m g) / m from hover.
  model::Airframe a = QuadX();
  const double F = a.m * a.g;
  const ThrustStep c(F, F, 0.0);
  scenario::Scenario s;
  s.lift_scale = 0.8;
  const ClosedLoop loop(a, c, s);
  Keep keep;
  ASSERT_TRUE(Simulate(loop, Sampled(0.5), &keep).ok());
  const double acc = 0.8 * F / a.m - a.g;
  for (const Sample& x : keep.samples) {
    EXPECT_NEAR(x.realised.F, 0.8 * F, 1e-12 * F) << "t = " << x.t;
    EXPECT_FALSE(x.allocation_limited);
    ASSERT_NEAR(x.x.p.z(), 0.5 * acc * x.t * x.t, kDelayPositionTol) << "t = " << x.t;
  }
}

}  // namespace
}  // namespace quadtune::sim
