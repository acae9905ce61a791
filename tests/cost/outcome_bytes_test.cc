// PackOutcome / UnpackOutcome (cost/objective.h): a scenario's outcome crosses the ranks of an
// MPI job as bytes, and must come back as the same outcome, bit for bit, so that the
// aggregation on every rank is the one a single process makes.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <stdexcept>

#include "control/dob_dsc_controller.h"
#include "cost/objective.h"
#include "test_utils/paper_problem.h"

namespace quadtune::cost {
namespace {

/// The paper's scenario, flown for 2 s: a real outcome (every metric set, the NaN ones too).
ScenarioOutcome PaperOutcome() {
  const model::Airframe a = testing::PaperAirframe();
  const control::DobDscController c(control::DobDscGains::HaPark2022(), a);
  sim::SimulationOptions sim;
  sim.duration = 2.0;
  MetricsOptions m;
  m.t_ss = 1.0;
  return EvaluateScenario(a, c, testing::PaperScenario(), sim, m);
}

std::uint64_t Bits(double v) { return std::bit_cast<std::uint64_t>(v); }

TEST(OutcomeBytes, ARunsOutcomeComesBackBitForBit) {
  ScenarioOutcome o = PaperOutcome();
  ASSERT_EQ(o.metrics.status, "ok");
  ASSERT_FALSE(o.residuals.empty());
  // The parts a run of the ideal plant leaves empty, set by hand so that they travel too.
  o.metrics.steady_errors = {Eigen::Vector3d(1e-3, -2e-3, 0.5), Eigen::Vector3d(-0.0, 7.0, 1e-300)};
  o.metrics.actuation.present = true;
  o.metrics.actuation.unallocated_torque_rms = Eigen::Vector3d(0.25, 0.5, 0.75);
  o.metrics.actuation.rotor_peak_usage = {0.9, 1.1, 0.2, 0.4};
  o.metrics.message = std::string("with a\0NUL", 10);
  const std::string bytes = PackOutcome(o);
  const ScenarioOutcome back = UnpackOutcome(bytes);
  // Packing what came back gives the same bytes: every field Fields() lists survived.
  EXPECT_EQ(PackOutcome(back), bytes);
  // And the fields a reader uses, checked directly (a NaN compares by its bits).
  EXPECT_EQ(back.scenario, o.scenario);
  EXPECT_EQ(back.metrics.status, o.metrics.status);
  EXPECT_EQ(back.metrics.message, o.metrics.message);
  EXPECT_EQ(back.metrics.samples, o.metrics.samples);
  EXPECT_EQ(back.metrics.steady_samples, o.metrics.steady_samples);
  EXPECT_EQ(Bits(back.metrics.rmse_steady), Bits(o.metrics.rmse_steady));
  EXPECT_EQ(Bits(back.metrics.thrust_max), Bits(o.metrics.thrust_max));
  EXPECT_EQ(Bits(back.metrics.saturation_first_time), Bits(o.metrics.saturation_first_time));
  EXPECT_EQ(Bits(back.metrics.actuation.limited_fraction), Bits(o.metrics.actuation.limited_fraction));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(Bits(back.metrics.torque_abs_max[i]), Bits(o.metrics.torque_abs_max[i]));
    EXPECT_EQ(Bits(back.metrics.actuation.unallocated_torque_rms[i]),
              Bits(o.metrics.actuation.unallocated_torque_rms[i]));
  }
  EXPECT_EQ(back.metrics.attitude_settled, o.metrics.attitude_settled);
  EXPECT_EQ(back.metrics.actuation.present, true);
  EXPECT_EQ(back.metrics.actuation.rotor_peak_usage, o.metrics.actuation.rotor_peak_usage);
  ASSERT_EQ(back.metrics.steady_errors.size(), 2u);
  EXPECT_EQ(Bits(back.metrics.steady_errors[1][0]), Bits(-0.0));
  EXPECT_EQ(back.residuals, o.residuals);
  // The aggregation of the unpacked outcome is the aggregation of the original.
  ObjectiveOptions opt;
  opt.goals = {{.metric = "rmse_steady", .target = 0.01}, {.metric = "thrust_max", .target = 30.0, .hard = true}};
  const ObjectiveResult ra = Aggregate({o}, opt), rb = Aggregate({back}, opt);
  EXPECT_EQ(Bits(ra.cost), Bits(rb.cost));
  EXPECT_EQ(ra.constraints, rb.constraints);
}

TEST(OutcomeBytes, DamagedBytesAreRefused) {
  const std::string bytes = PackOutcome(PaperOutcome());
  EXPECT_THROW((void)UnpackOutcome(bytes.substr(0, bytes.size() - 1)), std::logic_error);
  EXPECT_THROW((void)UnpackOutcome(bytes + "x"), std::logic_error);
  EXPECT_THROW((void)UnpackOutcome(""), std::logic_error);
}

}  // namespace
}  // namespace quadtune::cost
