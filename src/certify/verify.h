// Verify(): certify a gain set against Theorem 1 of [HaPark2022] for a problem's airframe,
// scenarios and disturbance classes: bounds, suprema with evidence, the (mu_2, eps) search,
// and refutation by simulation. See README "Certificates" and docs/interval-evidence.md.
#pragma once

#include <string>
#include <vector>

#include "certify/certificate.h"
#include "certify/options.h"
#include "control/dob_dsc_controller.h"
#include "cost/metrics.h"
#include "model/airframe.h"
#include "scenario/scenario.h"
#include "sim/simulate.h"

namespace quadtune::certify {

/// Everything verify needs from a problem (certify does not depend on the problem module).
struct VerifyInput {
  std::string problem_name;
  model::Airframe airframe;
  control::DobDscGains gains;
  sim::SimulationOptions simulation;
  cost::MetricsOptions metrics;
  std::vector<scenario::Scenario> scenarios;
  CertifyOptions options;
  int threads = 1;  ///< OpenMP threads; the certificate does not depend on it.
};

/// mu_2 is reported as max(V_T(0), mu_0 (1 + kMu2RelMargin)) when the infimum mu_0 binds: the
/// condition mu_0 < mu_2 is strict, so the infimum itself never certifies.
inline constexpr double kMu2RelMargin = 1e-6;

/// A declared bound (certify.declared) below the sampled lower bound of the problem's own
/// scenarios by more than this (relative) is a false premise: the samples are computed to
/// ~1e-15 relative, so 1e-12 only absorbs rounding; a bound rounded down when copied from a
/// printout is caught, as it should be.
inline constexpr double kDeclaredBoundRelTol = 1e-12;

/// Throws InputError for bad input (gains with zeros, sign flips or NaN; bad options; no
/// scenarios). Numerical trouble in a run is reported in the certificate, never thrown.
[[nodiscard]] Certificate Verify(const VerifyInput& input);

}  // namespace quadtune::certify
