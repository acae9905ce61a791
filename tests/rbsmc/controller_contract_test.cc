// The controller contract (issue 6): what every control::Controller must satisfy, written once
// as a typed suite and run on DOB-DSC with the paper's gains and on RB-SMC with its starting
// gains under every combination of its options.
//   - InitialState has the documented size (and Evaluate's z' too);
//   - hovering at a setpoint with zero disturbance is an equilibrium of the closed loop, with
//     the initial filter state the controller chooses;
//   - outputs are finite on random states with |phi|, |theta| < 1.2 rad;
//   - Evaluate is deterministic.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>

#include "common/random.h"
#include "control/dob_dsc_controller.h"
#include "control/rb_smc_controller.h"
#include "model/plant.h"
#include "scenario/reference.h"
#include "sim/closed_loop.h"
#include "test_utils/matrices_near.h"
#include "test_utils/paper_problem.h"
#include "test_utils/tolerances.h"

namespace quadtune::control {
namespace {

using quadtune::testing::kEquilibriumTol;
using quadtune::testing::MatricesNear;
using V3 = Eigen::Vector3d;

// One tag per controller configuration under test: how to build it, its documented name and
// state size (from its header, written here as literals so that a change of either fails).
struct DobDscPaper {
  static constexpr const char* kName = "dob_dsc";
  static std::string Label() { return "DobDscPaperGains"; }
  static constexpr int kStateSize = 11;  // [alphabar_1 (2), alphabar_2 (3), rho_1 (3), rho_2 (3)]
  static std::unique_ptr<Controller> Make(const model::Airframe& a) {
    return std::make_unique<DobDscController>(DobDscGains::HaPark2022(), a);
  }
};

template <RbSmcSwitching kSw, RbSmcThrustInversion kInv, RbSmcAttitudeDerivatives kDer>
struct RbSmc {
  static constexpr const char* kName = "rb_smc";
  static std::string Label() {
    return std::string("RbSmc_") + std::string(ToString(kSw)) + "_" + std::string(ToString(kInv)) +
           "_" + std::string(ToString(kDer));
  }
  static constexpr int kStateSize = 4;  // [phi_f, theta_f, phi_f', theta_f'], whatever the options
  static std::unique_ptr<Controller> Make(const model::Airframe& a) {
    RbSmcGains g = RbSmcGains::StartingGains();
    g.options = {.switching = kSw, .thrust_inversion = kInv, .attitude_derivatives = kDer};
    return std::make_unique<RbSmcController>(g, a);
  }
};
using Sw = RbSmcSwitching;
using Inv = RbSmcThrustInversion;
using Der = RbSmcAttitudeDerivatives;

template <typename Tag>
class ControllerContractTest : public ::testing::Test {
 protected:
  const model::Airframe airframe_ = quadtune::testing::PaperAirframe();
  const std::unique_ptr<Controller> controller_ = Tag::Make(airframe_);
};

using Configurations =
    ::testing::Types<DobDscPaper,
                     RbSmc<Sw::kTanh, Inv::kAttitudeCoupled, Der::kFilter>,  // the problem file's
                     RbSmc<Sw::kSgn, Inv::kAttitudeCoupled, Der::kFilter>,
                     RbSmc<Sw::kTanh, Inv::kExact, Der::kFilter>,
                     RbSmc<Sw::kSgn, Inv::kExact, Der::kFilter>,
                     RbSmc<Sw::kTanh, Inv::kAttitudeCoupled, Der::kZero>,
                     RbSmc<Sw::kSgn, Inv::kAttitudeCoupled, Der::kZero>,
                     RbSmc<Sw::kTanh, Inv::kExact, Der::kZero>,
                     RbSmc<Sw::kSgn, Inv::kExact, Der::kZero>>;
struct ConfigurationName {
  template <typename Tag>
  static std::string GetName(int /*index*/) {
    return Tag::Label();
  }
};
TYPED_TEST_SUITE(ControllerContractTest, Configurations, ConfigurationName);

// Uniform in [lo, hi] from draw `i` of a fixed stream (counter-based: order-independent).
double Uniform(std::uint64_t i, double lo, double hi) {
  return lo + (hi - lo) * UniformOpen(Mix64(SplitSeed(20250611, i)));
}

model::RigidState RandomState(std::uint64_t* counter) {
  auto u = [&](double lo, double hi) { return Uniform((*counter)++, lo, hi); };
  model::RigidState y;
  y.p = V3(u(-8, 8), u(-8, 8), u(-8, 8));
  y.p_dot = V3(u(-5, 5), u(-5, 5), u(-5, 5));
  y.q = V3(u(-1.2, 1.2), u(-1.2, 1.2), u(-std::numbers::pi, std::numbers::pi));
  y.q_dot = V3(u(-4, 4), u(-4, 4), u(-4, 4));
  return y;
}

bool AllFinite(const ControlOutput& u, const ControllerState& z_dot, const ControlSignals& s) {
  return std::isfinite(u.F) && u.tau.allFinite() && z_dot.allFinite() && s.d_hat.allFinite() &&
         s.tau_hat.allFinite() && s.q_d.allFinite();
}

TYPED_TEST(ControllerContractTest, DescribesItself) {
  EXPECT_EQ(this->controller_->name(), TypeParam::kName);
  EXPECT_EQ(this->controller_->state_size(), TypeParam::kStateSize);
  EXPECT_LE(this->controller_->state_size(), kMaxControllerStates);
}

TYPED_TEST(ControllerContractTest, InitialStateAndItsRateHaveTheDocumentedSize) {
  const Controller& c = *this->controller_;
  const scenario::Reference ref = scenario::Reference::HaPark2022();
  std::uint64_t counter = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const double t = Uniform(counter++, 0.0, 60.0);
    const scenario::ReferenceSample r = ref.Sample(t);
    const model::RigidState y = RandomState(&counter);
    const ControllerState z = c.InitialState(t, y, r);
    ASSERT_EQ(z.size(), TypeParam::kStateSize);
    ControlOutput u;
    ControllerState z_dot;
    c.Evaluate(t, y, r, z, &u, &z_dot, nullptr);
    ASSERT_EQ(z_dot.size(), TypeParam::kStateSize);
  }
}

TYPED_TEST(ControllerContractTest, HoverAtASetpointIsAnEquilibriumOfTheClosedLoop) {
  const model::Airframe& a = this->airframe_;
  const Controller& c = *this->controller_;
  const int n = sim::kPlantStates + TypeParam::kStateSize;
  for (const double yaw : {0.0, std::numbers::pi / 4, -2.0}) {
    scenario::Scenario s;  // zero disturbances, no noise
    s.reference = scenario::Reference::Setpoint(V3(1.0, -2.0, 3.0), yaw);
    s.initial.p = V3(1.0, -2.0, 3.0);
    s.initial.q = V3(0.0, 0.0, yaw);
    const sim::ClosedLoop loop(a, c, s);
    const sim::State x = loop.InitialState();  // the controller's own initial filter state
    for (const double t : {0.0, 5.0}) {
      sim::State x_dot;
      sim::Sample sample;
      loop.Derivative(t, x, sim::NoiseSample{}, &x_dot, &sample);
      ASSERT_EQ(x_dot.size(), n);
      EXPECT_TRUE(MatricesNear(x_dot, sim::State::Zero(n), kEquilibriumTol)) << "yaw " << yaw;
      EXPECT_NEAR(sample.u.F, a.m * a.g, kEquilibriumTol * a.m);
      EXPECT_TRUE(MatricesNear(sample.u.tau, V3::Zero(), kEquilibriumTol));
      EXPECT_TRUE(MatricesNear(sample.s.q_d, V3(0.0, 0.0, yaw), kEquilibriumTol));
    }
  }
}

TYPED_TEST(ControllerContractTest, OutputsAreFiniteOnRandomStates) {
  // Random plant states with |phi|, |theta| < 1.2 rad, random reference times, and controller
  // states both at InitialState and perturbed away from it (filters off their inputs).
  const Controller& c = *this->controller_;
  const scenario::Reference ref = scenario::Reference::HaPark2022();
  std::uint64_t counter = 1000;
  for (int trial = 0; trial < 2000; ++trial) {
    const double t = Uniform(counter++, 0.0, 60.0);
    const scenario::ReferenceSample r = ref.Sample(t);
    const model::RigidState y = RandomState(&counter);
    ControllerState z = c.InitialState(t, y, r);
    if (trial % 2 == 1) {
      for (int i = 0; i < z.size(); ++i) z[i] += Uniform(counter++, -0.5, 0.5);
    }
    ControlOutput u;
    ControllerState z_dot;
    ControlSignals sig;
    c.Evaluate(t, y, r, z, &u, &z_dot, &sig);
    ASSERT_TRUE(AllFinite(u, z_dot, sig))
        << "trial " << trial << ": F " << u.F << ", tau " << u.tau.transpose() << ", z' "
        << z_dot.transpose() << ", q " << y.q.transpose();
  }
}

TYPED_TEST(ControllerContractTest, EvaluateIsDeterministic) {
  // Same inputs, same bits: twice on one instance, once on an identically built second one,
  // and with the optional outputs left out.
  const Controller& c = *this->controller_;
  const std::unique_ptr<Controller> twin = TypeParam::Make(this->airframe_);
  const scenario::Reference ref = scenario::Reference::HaPark2022();
  std::uint64_t counter = 5000;
  for (int trial = 0; trial < 50; ++trial) {
    const double t = Uniform(counter++, 0.0, 60.0);
    const scenario::ReferenceSample r = ref.Sample(t);
    const model::RigidState y = RandomState(&counter);
    const ControllerState z0 = c.InitialState(t, y, r);
    ASSERT_TRUE(MatricesNear(twin->InitialState(t, y, r), z0, 0.0));
    ControllerState z = z0;
    for (int i = 0; i < z.size(); ++i) z[i] += Uniform(counter++, -0.3, 0.3);
    ControlOutput u1, u2, u3;
    ControllerState zd1, zd2;
    ControlSignals s1, s2;
    c.Evaluate(t, y, r, z, &u1, &zd1, &s1);
    c.Evaluate(t, y, r, z, &u2, &zd2, &s2);
    twin->Evaluate(t, y, r, z, &u3, nullptr, nullptr);
    EXPECT_EQ(u1.F, u2.F);
    EXPECT_EQ(u1.F, u3.F);
    EXPECT_TRUE(MatricesNear(u1.tau, u2.tau, 0.0));
    EXPECT_TRUE(MatricesNear(u1.tau, u3.tau, 0.0));
    EXPECT_TRUE(MatricesNear(zd1, zd2, 0.0));
    EXPECT_TRUE(MatricesNear(s1.d_hat, s2.d_hat, 0.0));
    EXPECT_TRUE(MatricesNear(s1.tau_hat, s2.tau_hat, 0.0));
    EXPECT_TRUE(MatricesNear(s1.q_d, s2.q_d, 0.0));
  }
}

}  // namespace
}  // namespace quadtune::control
