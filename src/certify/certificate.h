// Certificate: the verdict of `quadtune verify` with every constant, its evidence and the
// margin of every condition of Theorem 1 (shared/design/certification.md), as certificate.json;
// and the re-check of a certificate's algebra from its recorded constants (check-certificate).
#pragma once

#include <string>
#include <vector>

#include "certify/bounds.h"
#include "certify/options.h"
#include "certify/suprema.h"
#include "certify/theorem.h"
#include "control/dob_dsc_controller.h"

namespace quadtune::certify {

/// One mu_2 the search evaluated.
struct Mu2Trial {
  double mu_2 = 0.0;
  double eps = 0.0;
  double mu_0 = kInf;
  bool certified = false;
  std::string first_failure;  ///< Empty when certified.
};

struct Certificate {
  std::string verdict = "unknown";  ///< "certified" | "not_certified" | "unknown".
  Mode mode = Mode::kStrict;
  Evidence evidence = Evidence::kSetSampled;
  TheoremConstants constants;
  TheoremResult theorem;
  ClassBounds bounds;
  Suprema suprema;
  bool suprema_unbounded = false;  ///< zeta reaches 0 on the set: no finite suprema.
  double V_T0 = 0.0;               ///< max over scenarios of V_T(0).
  std::string V_T0_scenario;
  double mu2_tilt_ceiling = 0.0;   ///< Above it zeta reaches 0 on the set.
  double mu0_lower_bound = kInf;   ///< c1(eps -> 0) / (k c0_gains): no mu_2 below it certifies.
  std::vector<Mu2Trial> trials;
  std::vector<RunRecord> runs;
  double max_V_T = 0.0;
  std::vector<std::string> violations;
  std::vector<std::string> notes;
  std::string explanation;         ///< Plain words: why, and what would change it.
  control::DobDscGains gains;
  std::string problem;
  std::string version;
};

/// certificate.json (stable keys: verdict, mode, evidence, conditions, constants, c0, c1, mu_0,
/// position_bound, binding_condition, dominant_c1_term, V_T0, refutation, gains, problem,
/// version). Non-finite numbers are written as null. Same certificate, same bytes.
[[nodiscard]] std::string CertificateJson(const Certificate& c);

/// A few lines for the terminal.
[[nodiscard]] std::string VerdictSummary(const Certificate& c);

struct CheckResult {
  bool consistent = false;
  std::string verdict;                ///< The recomputed verdict (when consistent).
  std::vector<std::string> mismatches;  ///< "key: recorded X, recomputed Y".
};

/// Relative tolerance of the re-check: the recomputation runs the same double operations on
/// numbers that JSON round-trips exactly (shortest round-trip printing), so they agree to the
/// last bit; 1e-12 only absorbs a different compiler's contraction of a*b+c (a few ulps).
inline constexpr double kAlgebraRelTol = 1e-12;

/// Re-checks conditions, c0, c1, mu_0, the position bound and the verdict from the recorded
/// constants, gains, mode and V_T0. Throws InputError when the text is not a certificate
/// (unparsable JSON, missing or mistyped key).
[[nodiscard]] CheckResult CheckCertificateJson(const std::string& text);

}  // namespace quadtune::certify
