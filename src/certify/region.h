// CertifiedRegion: the set a certificate speaks about, written into the claim. Theorem 1's
// suprema are taken over it, and the statement is "for every initial state in the region and
// every reference and disturbance in its classes":
//  - the level set {V_T <= mu_2} of the error coordinates (a ball of radius sqrt(2 mu_2));
//  - the e_p box |e_p,i| <= R_i = max(|e_p,i(0)|, sqrt(2 mu_2)/gamma_p,i), invariant under
//    e_p' = -Gamma_p e_p + Phi e_1 while |e_1| <= sqrt(2 mu_2) (the paper's Q2 leaves e_p out;
//    without a bound on it the theorem is false: a start 50 m away with a matching velocity has
//    a small V_T(0) and leaves the level set);
//  - the reference class: every reference whose p_r', p_r'', p_r''' and psi_r, ..., psi_r'''
//    lie componentwise in the recorded ranges (p_r itself does not enter: the loop depends on
//    p - p_r only), and whose norms stay within mu_1;
//  - the disturbance class: d and tau_d with values in the recorded ranges and rates within
//    delta_d, delta_tau (Assumption 1);
//  - the paper's plant with the controller's own model (m, J, g): no model mismatch.
// The ranges come from the scenario formulas (sums of sinusoids, steps), outward-rounded, so
// every scenario's reference and disturbance lie in them for all t.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "control/dob_dsc_controller.h"
#include "scenario/scenario.h"

namespace quadtune::certify {

struct ValueRange {
  double lo = 0.0, hi = 0.0;
  [[nodiscard]] bool Contains(const ValueRange& o) const { return lo <= o.lo && o.hi <= hi; }
  [[nodiscard]] bool Degenerate() const { return lo == hi; }
};

/// Exogenous values of a region point: p_r' (3), p_r'' (3), p_r''' (3), psi_r, psi_r',
/// psi_r'', psi_r''', d (3), tau_d (3).
inline constexpr int kExoDims = 19;
/// Names of the exogenous dimensions ("v_x", ..., "psi_dddot", "d_x", ..., "tau_d_z").
[[nodiscard]] const std::array<std::string, kExoDims>& ExoNames();

/// What one scenario spans, for the check that it lies in a region.
struct ScenarioSpan {
  std::string name;
  std::array<ValueRange, kExoDims> exo{};
  Eigen::Vector3d e_p0_abs = Eigen::Vector3d::Zero();  ///< |p(0) - p_r(0)| per axis [m].
  double V_T0 = 0.0;
  double mass_scale = 1.0;  ///< Plant mass / model mass (1: the paper's plant).
  /// Inertia, lift, drag or rotor-speed scale != 1 (not in certificate.json: a certificate is
  /// only written for problems that can state it; Outside() names these scenarios).
  bool other_plant_scales = false;
};

struct CertifiedRegion {
  double mu_2 = 0.0;                                  ///< Level of V_T.
  Eigen::Vector3d e_p_box = Eigen::Vector3d::Zero();  ///< R_i [m].
  std::array<ValueRange, kExoDims> exo{};             ///< Reference and disturbance values.
  std::vector<ScenarioSpan> scenarios;                ///< What the problem's scenarios span.

  /// Every way a scenario leaves the region (empty: all inside).
  [[nodiscard]] std::vector<std::string> Outside() const;
  /// The region in words (for the report and the terminal).
  [[nodiscard]] std::string Describe() const;
};

/// The span of one scenario: formula ranges of the reference derivatives and disturbance values
/// over all t (a sinusoid sum c + sum A sin(w t + phi) in [c - sum|A|, c + sum|A|], its n-th
/// derivative in +-sum |A| w^n; a step adds [min(0, v), max(0, v)]), outward-rounded.
[[nodiscard]] ScenarioSpan SpanOf(const control::DobDscGains& gains,
                                  const model::Airframe& airframe,
                                  const scenario::Scenario& scenario);

/// The region at level mu_2 that holds every scenario: the hull of their spans and the e_p box.
[[nodiscard]] CertifiedRegion RegionOf(const control::DobDscGains& gains,
                                       const model::Airframe& airframe,
                                       const std::vector<scenario::Scenario>& scenarios,
                                       double mu_2);

/// Ranges of d' (3) and tau_d' (3) over all t, the hull over the scenarios, outward-rounded:
/// a sinusoid sum in +-sum |A| w, a ramp adds [min(0, v/T), max(0, v/T)], a jump (rise time
/// 0) makes the range infinite.
[[nodiscard]] std::array<ValueRange, 6> DisturbanceRateRanges(
    const std::vector<scenario::Scenario>& scenarios);

}  // namespace quadtune::certify
