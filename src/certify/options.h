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

/// Options of the quadratic certificate (certify/quadratic.h, docs/quadratic-certificate.md).
struct QuadraticOptions {
  /// alpha = decay_fraction * (-max Re eig A): the Lyapunov equation of A + alpha I, so that
  /// V decays at least at 2 alpha on the linearisation. In (0, 1).
  double decay_fraction = 0.5;
  double level_min = 1e-16;  ///< Smallest top level c tried.
  double level_max = 1e4;    ///< Largest top level c tried.
  int level_grid = 41;       ///< Log-grid candidates in [level_min, level_max].
  int level_refine = 10;     ///< Log bisections between the best and the next level.
  /// Shells: sqrt(s_{j+1}) = (2 G(s_j)/lambda) min(kappa, (1/r_j + 1)/2), r_j =
  /// 2 G(s_j)/(lambda sqrt(s_j)) < 1, kappa > 1: every shell has a positive decrease rate,
  /// so the time to cross it is finite.
  double kappa = 1.1;
  int max_shells = 400;
  int max_boxes = 32;  ///< Branch and bound budget of one G(s) (boxes evaluated), >= 1.
  /// Evaluations of the search for Q = diag(weights of the 8 groups of z) and the decay
  /// fraction (pattern search on the merit below); 0 keeps Q = I and decay_fraction.
  int search_evaluations = 1500;
  /// One weight per error state (23) instead of one per group (8). Per state proves the
  /// hover of problems/hover_450_practical.yaml; per group does not (ratio 1.2 at the start).
  bool search_per_state = true;
  /// Stop the search at the first candidate whose (floating) merit proves some level: what a
  /// tuning hard goal needs (proved or not), not the smallest ultimate bound. The search with
  /// a budget B is the first B candidates of every longer search, and its merit only improves
  /// with the budget (the rigorous proof at the result decides the verdict).
  bool stop_when_proved = false;
  /// Every scenario's initial error state must lie in the proved level set (else the
  /// scenario is uncovered and nothing is certified). False: the largest level around zero
  /// error is proved whatever the starts; a start outside it is noted and its run is not
  /// checked against the claim (what the proof gives for the class, e.g. the paper's 5 m start).
  bool require_starts = true;
  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix) const;
  bool operator==(const QuadraticOptions&) const = default;
};

/// Which theorem a certificate is of.
enum class Theorem { kTheorem1, kQuadratic };

/// A certificate as a tuning hard goal (`tuning.certificate`): the gains are feasible only
/// where the certificate of `theorem` is "certified", and its margin (CertificateMargin or
/// QuadraticMargin) is the constraint a search moves on.
struct CertificateGoal {
  Theorem theorem = Theorem::kTheorem1;
  CertifyOptions theorem1;      ///< Theorem 1: the problem's certify: options in the goal's mode.
  QuadraticOptions quadratic;   ///< The quadratic certificate (stop_when_proved, a small search).
};

}  // namespace quadtune::certify
