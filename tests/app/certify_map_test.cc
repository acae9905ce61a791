// quadtune certify-map's use case: the grid and the marked point, every point's verdicts equal
// to verifying that point directly, the same map for any thread count, and bad requests.
#include "app/certify_map.h"

#include <gtest/gtest.h>

#include "certify/verify.h"
#include "common/errors.h"

namespace quadtune::app {
namespace {

CertifyMapInput ShortHover() {
  CertifyMapInput in;
  in.problem = problem::LoadProblemFile("problems/hover_450_practical.yaml");
  in.problem.simulation.duration = 1.0;  // the refutation runs; the proofs do not depend on it
  in.problem.metrics.t_ss = 0.5;
  // Theorem 1 on trajectory evidence: seconds faster per point than set-sampled (the map's
  // machinery is what is tested here, not Theorem 1).
  in.problem.certify.evidence = certify::Evidence::kTrajectory;
  in.x_min = 0.005;
  in.x_max = 0.02;
  in.y_min = 0.005;
  in.y_max = 0.02;
  in.grid = 2;
  in.quadratic.search_evaluations = 20;
  return in;
}

TEST(CertifyMap, PointsAreTheGridAndTheProblemsGainsAndMatchDirectVerification) {
  CertifyMapInput in = ShortHover();
  in.threads = 1;
  const CertifyMapResult r = RunCertifyMap(in);
  ASSERT_EQ(r.points.size(), 5u);
  EXPECT_DOUBLE_EQ(r.points[0].x, 0.005);
  EXPECT_DOUBLE_EQ(r.points[1].x, 0.02);
  EXPECT_DOUBLE_EQ(r.points[2].y, 0.02);
  EXPECT_TRUE(r.points[4].problem_point);
  EXPECT_DOUBLE_EQ(r.points[4].x, in.problem.controller.dob_dsc.Gamma1[0]);
  EXPECT_DOUBLE_EQ(r.points[4].y, in.problem.controller.dob_dsc.Gamma2[0]);
  // Point 3 verified directly: the same verdicts.
  problem::Problem p = in.problem;
  p.controller.dob_dsc.Gamma1.setConstant(r.points[3].x);
  p.controller.dob_dsc.Gamma2.setConstant(r.points[3].y);
  const certify::VerifyInput vin = problem::VerifyInputOf(p, 1);
  EXPECT_EQ(r.points[3].theorem1, certify::Verify(vin).verdict);
  EXPECT_EQ(r.points[3].quadratic, certify::VerifyQuadratic(vin, in.quadratic).verdict);
  // On trajectory evidence Theorem 1 can certify "on the runs" but never prove; the quadratic
  // certificate, when it certifies, always proves.
  for (const auto& pt : r.points) {
    EXPECT_NE(pt.strength1, "proved");
    if (pt.quadratic == "certified") {
      EXPECT_GT(pt.ultimate_e_p, 0.0);
    }
  }
}

TEST(CertifyMap, SameMapForAnyThreadCount) {
  CertifyMapInput in = ShortHover();
  in.threads = 1;
  const std::string one = CertifyMapJson(RunCertifyMap(in));
  in.threads = 2;
  EXPECT_EQ(CertifyMapJson(RunCertifyMap(in)), one);
}

TEST(CertifyMap, BadRequestsAreInputErrors) {
  CertifyMapInput in = ShortHover();
  in.x_gain = "Gamma3";
  EXPECT_THROW((void)RunCertifyMap(in), InputError);
  in = ShortHover();
  in.y_gain = in.x_gain;
  EXPECT_THROW((void)RunCertifyMap(in), InputError);
  in = ShortHover();
  in.grid = 1;
  EXPECT_THROW((void)RunCertifyMap(in), InputError);
  in = ShortHover();
  in.x_min = -1.0;
  EXPECT_THROW((void)RunCertifyMap(in), InputError);
  in = ShortHover();
  in.problem.controller.type = "rb_smc";
  EXPECT_THROW((void)RunCertifyMap(in), InputError);
}

}  // namespace
}  // namespace quadtune::app
