// CertifyOptions: the `certify:` section of a problem file -- how `quadtune verify` checks
// Theorem 1 of [HaPark2022] (README "Certificates", docs/interval-evidence.md): which form of
// the conditions, which evidence for the suprema, the mu_2 search range, sample counts, seed,
// and declared disturbance/reference bounds that override the ones computed from the scenario
// formulas.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "common/errors.h"

namespace quadtune::certify {

/// `paper`: exactly (32)-(33) of the paper, mu_0 = c1/c0 and its claim ||p - p_r|| <= mu_0.
/// `strict`: the sound form of certification.md: y_max^2 in the Gamma_2 condition,
/// V_T' <= -2 c0 V_T + c1 (mu_0 = c1/(2 c0)) and ||e_p|| <= sqrt(2 mu_0)/min(gamma_p).
enum class Mode { kStrict, kPaper };

/// How beta_1, beta_2, Psi_max and y_max are obtained: sup along the simulated runs
/// (`trajectory`), over sampled and locally maximised points of the region (`set-sampled`,
/// a lower estimate: the certificate is "certified on sampled evidence" at best), or rigorous
/// interval enclosures over the region by branch and bound (`interval`: "proved").
enum class Evidence { kTrajectory, kSetSampled, kInterval };

[[nodiscard]] std::string_view ToString(Mode mode);
[[nodiscard]] std::string_view ToString(Evidence evidence);
/// "strict" | "paper"; std::nullopt otherwise.
[[nodiscard]] std::optional<Mode> ParseMode(std::string_view s);
/// "trajectory" | "set-sampled" | "interval"; std::nullopt otherwise.
[[nodiscard]] std::optional<Evidence> ParseEvidence(std::string_view s);

/// Largest box budget of one interval enclosure: a box costs about 0.25 ms and 0.6 kB, so the
/// cap bounds one enclosure to about a minute and 120 MB.
inline constexpr int kMaxIntervalBoxes = 200000;

struct CertifyOptions {
  Mode mode = Mode::kStrict;
  Evidence evidence = Evidence::kSetSampled;
  /// mu_2 search range [mu2_min, mu2_max] (the search starts at max(mu2_min, V_T(0))).
  double mu2_min = 1e-6;
  double mu2_max = 1e6;
  int mu2_grid = 24;         ///< Log-spaced mu_2 candidates over the range, >= 2.
  int mu2_refine = 8;        ///< Bisection steps between the last failing and first certifying.
  int samples = 4096;        ///< Random points of Q1 x Q2 per mu_2 (set-sampled), >= 1.
  int local_starts = 3;      ///< NLopt local maximisations per supremum, from the worst samples.
  int local_evaluations = 400;  ///< Objective evaluations per local maximisation, >= 1.
  std::uint64_t seed = 1;    ///< Seed of the set samples (counter-based: per sample index).
  int interval_boxes = 2000;  ///< Box budget of one interval enclosure (per mu_2), >= 1.
  double interval_gap = 1e-3;  ///< Relative gap at which branch and bound stops, > 0.
  /// Declared bounds: when set they win over the formula bounds; the certificate says which.
  std::optional<double> delta_d;    ///< >= sup ||d'|| [m/s^3].
  std::optional<double> delta_tau;  ///< >= sup ||tau_d'|| [rad/s^3].
  std::optional<double> mu_1;       ///< Assumption 2 bound on the reference.

  /// Every inconsistent field, named under `prefix` (e.g. "certify.").
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix = "") const;

  bool operator==(const CertifyOptions&) const = default;
};

}  // namespace quadtune::certify
