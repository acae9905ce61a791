// PackRunRecord / UnpackRunRecord (certify/suprema.h): a refutation run made on another rank of
// an MPI job reaches the certificate as bytes, and must come back as the same record, bit for
// bit: the refutation and the trajectory suprema are computed from it on every rank.
#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <stdexcept>

#include "certify/suprema.h"
#include "test_utils/paper_problem.h"

namespace quadtune::certify {
namespace {

/// The paper's scenario, flown for 1 s with the paper's gains: a real record with the
/// trajectory suprema and the refutation samples filled in.
RunRecord PaperRun() {
  sim::SimulationOptions sim;
  sim.duration = 1.0;
  cost::MetricsOptions m;
  m.t_ss = 0.5;
  const std::vector<RunRecord> runs = RunScenarios(control::DobDscGains::HaPark2022(), testing::PaperAirframe(),
                                                   {testing::PaperScenario()}, sim, m, 1);
  return runs.at(0);
}

TEST(RunRecordBytes, ARunsRecordComesBackBitForBit) {
  RunRecord r = PaperRun();
  ASSERT_FALSE(r.t.empty());
  ASSERT_FALSE(r.suprema.beta_1.state.empty());
  r.suprema.psi_max.route_samples = -0.0;  // a signed zero survives
  r.suprema.y_max.converged = true;
  const std::string bytes = PackRunRecord(r);
  const RunRecord back = UnpackRunRecord(bytes);
  EXPECT_EQ(PackRunRecord(back), bytes);  // every packed field survived
  EXPECT_EQ(back.scenario, r.scenario);
  EXPECT_EQ(back.status, r.status);
  EXPECT_EQ(back.samples, r.samples);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.max_V_T), std::bit_cast<std::uint64_t>(r.max_V_T));
  EXPECT_EQ(back.t, r.t);
  EXPECT_EQ(back.V_T, r.V_T);
  EXPECT_EQ(back.e_p, r.e_p);
  EXPECT_EQ(back.suprema.beta_1.state, r.suprema.beta_1.state);
  EXPECT_EQ(back.suprema.beta_2.at.e_p, r.suprema.beta_2.at.e_p);
  EXPECT_EQ(back.suprema.beta_2.at.w1, r.suprema.beta_2.at.w1);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(back.suprema.psi_max.route_samples), std::bit_cast<std::uint64_t>(-0.0));
  EXPECT_TRUE(back.suprema.y_max.converged);
  // What the certificate takes from the runs is the same.
  const Suprema a = TrajectorySuprema({r}), b = TrajectorySuprema({back});
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.beta_1.value), std::bit_cast<std::uint64_t>(b.beta_1.value));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.y_max.value), std::bit_cast<std::uint64_t>(b.y_max.value));
}

TEST(RunRecordBytes, DamagedBytesAreRefused) {
  const std::string bytes = PackRunRecord(PaperRun());
  EXPECT_THROW((void)UnpackRunRecord(bytes.substr(0, bytes.size() / 2)), std::logic_error);
  EXPECT_THROW((void)UnpackRunRecord(bytes + "x"), std::logic_error);
}

}  // namespace
}  // namespace quadtune::certify
