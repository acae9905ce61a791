// Certificate: the verdict of `quadtune verify` with every constant, its evidence and the
// margin of every condition of Theorem 1 (README "Certificates", docs/interval-evidence.md),
// as certificate.json; and the re-check of a certificate's algebra from its recorded constants
// (check-certificate).
#pragma once

#include <string>
#include <vector>

#include "certify/bounds.h"
#include "certify/enclosure.h"
#include "certify/region.h"
#include "certify/options.h"
#include "certify/suprema.h"
#include "certify/theorem.h"
#include "control/dob_dsc_controller.h"

namespace quadtune::certify {

/// Set-sampled suprema are lower estimates: a sampled certificate uses them inflated by this
/// relative margin in every supremum-dependent condition (Gamma1*, Gamma2*, mu0 < mu2). An
/// audit of the certified hover problem found random sampling alone at 84-87% of the true
/// beta_1 and beta_2 and random + local maximisation at about 99.5%; 5% is ten times that
/// shortfall, and a margin a real supremum can still beat on an unlucky problem, which is why
/// such a certificate says "sampled", never "proved".
inline constexpr double kSampledSupremumMargin = 0.05;

/// Refutation slack on V_T(t) <= max(V_T(0), mu_2): RK4 at the problem's step reproduces V_T
/// to ~1e-10 relative on these smooth runs; 1e-6 relative flags any real excursion.
inline constexpr double kRefutationRelTol = 1e-6;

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
  /// The explanation as its separate reasons, the most important first (for a failure: the
  /// first failing condition and its margin); `explanation` is them joined by spaces. The
  /// terminal prints one per line.
  std::vector<std::string> reasons;
  /// The set the claim is about (at the certificate's mu_2).
  CertifiedRegion region;
  /// Relative safety margin applied to the sampled suprema before the algebra (set-sampled
  /// evidence; 0 otherwise): constants = estimate * (1 + margin).
  double sampled_margin = 0.0;
  bool has_enclosure = false;      ///< Interval evidence: `enclosure` holds its bounds.
  /// Interval evidence only: the upper ends fail a condition that the attained lower ends meet
  /// (verdict "unknown": the enclosure could not decide within its budget).
  bool undecided = false;
  EnclosureResult enclosure;
  /// What the verdict proves: "proved" (interval evidence, certified), "sampled" (certified on
  /// set-sampled evidence: a lower estimate with a margin, not a proof), "trajectory"
  /// (certified on the runs only), "none" (not certified or refuted).
  std::string strength = "none";
  std::string statement;           ///< The claim in words, with its region.
  control::DobDscGains gains;
  std::string problem;
  std::string version;
};

/// For a certified verdict: "proved" (strict mode, interval evidence), "sampled" (strict,
/// set-sampled), "trajectory" (strict, trajectory), "paper_conditions" (paper mode, any
/// evidence: the paper's conditions are not a sound proof); else "none".
[[nodiscard]] std::string StrengthOf(const std::string& verdict, Evidence evidence, Mode mode);
/// The claim in words: what holds, on what evidence, for which region.
[[nodiscard]] std::string StatementOf(const Certificate& c);

/// certificate.json (stable keys: verdict, mode, evidence, conditions, constants, c0, c1, mu_0,
/// position_bound, binding_condition, dominant_c1_term, V_T0, refutation, gains, problem,
/// version). Non-finite numbers are written as null. Same certificate, same bytes.
[[nodiscard]] std::string CertificateJson(const Certificate& c);

/// How close a certificate is to holding, for tuning with the certificate as a hard goal: the
/// smallest relative margin over the conditions of Theorem 1 at the certificate's (mu_2, eps),
/// each margin divided by the size of what it compares so that conditions of different units
/// weigh alike:
///   K1*, K2*, L1*, L2*:   lambda_min(X - I/2) / (1/2)
///   K3:                   min K3 / max K3
///   zeta_positive_on_set: zeta_min / g   (g = 9.80665 m/s^2, a fixed scale)
///   Gamma1*, Gamma2*:     lambda_min(X*) / min(Gamma^-1)   (= 1 - Gamma_max (Young + Psi/2 terms))
///   mu0_below_mu2:        (mu_2 - mu_0) / mu_2
///   VT0_within_mu2:       (mu_2 - V_T(0)) / mu_2, only when it fails (the mu_2 search puts
///                         mu_2 at V_T(0) whenever it can, so its margin is 0 when it holds)
/// >= 0 iff the verdict is "certified"; otherwise at most -kNotCertifiedMinMargin (a strict
/// condition met with equality is not met), and -kUnknownMarginPenalty when every condition
/// holds but the refutation found violations (verdict "unknown"). Non-finite margins
/// (unbounded suprema) are clamped to -kMarginFloor, so the value is always finite.
inline constexpr double kMarginFloor = 1e6;
inline constexpr double kUnknownMarginPenalty = 1.0;
/// Far below any margin a real condition has (relative margins of O(1e-3) or more) and far
/// above the rounding of the margins (1e-16 relative): it only separates "exactly 0" from "holds".
inline constexpr double kNotCertifiedMinMargin = 1e-12;
[[nodiscard]] double CertificateMargin(const Certificate& c);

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
