// The algebra of Theorem 1 of [HaPark2022] ((31)-(34)) made checkable, in the paper's form and
// in the sound ("strict") form (README "Certificates"). Pure functions of the gains
// and the constants: `quadtune verify` uses them to certify and `quadtune check-certificate`
// to re-check a certificate from its recorded numbers.
//
//   K1* = K_1 - I/2,  K2* = K_2 - I/2,  K_3,  L1* = L_1 - I/2,  L2* = L_2 - I/2
//   Gamma1* = Gamma_1^-1 - (beta_1^2/(2 eps) + Psi_max/2) I_2
//   Gamma2* = Gamma_2^-1 - (beta_2^2/(2 eps) + y2/2) I_3,   y2 = 1 (paper), y_max^2 (strict)
//   c0 = min lambda_min{...},  c1 = (delta_d^2 + delta_tau^2 + eps_2^2)/2 + eps
//   paper:  V_T' <= -c0 V_T + c1,   mu_0 = c1/c0,      claimed ||p - p_r|| <= mu_0
//   strict: V_T' <= -2 c0 V_T + c1, mu_0 = c1/(2 c0),  ||e_p|| <= sqrt(2 mu_0)/min(gamma_p)
//   certified <=> every matrix above > 0, zeta > 0 on the set (finite suprema), mu_0 < mu_2,
//                 V_T(0) <= mu_2.
//
// zeta = eps_1 of (15) is affine in the error coordinates:
//   zeta = g + z_r'' - d_3 + dtilde_3 - (k13 + gp3) e13 + gp3^2 e_pz,
// so its minimum over {V_T <= mu_2} x {|e_pz| <= R_z} is, with r = sqrt(2 mu_2),
//   zeta_min = zeta_ref_min - r sqrt(1 + (k13 + gp3)^2) - gp3^2 R_z,   R_z = max(|e_pz(0)|, r/gp3)
// where zeta_ref_min <= inf_t (g + z_r''(t) - d_3(t)). When zeta_min <= 0 the set holds a point
// with zeta = 0, where alpha_1 (the desired tan phi, tan theta) is unbounded: the tilt reaches
// 90 degrees, Psi and Y are unbounded and no finite certificate exists for that mu_2.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "certify/options.h"
#include "control/dob_dsc_controller.h"

namespace quadtune::certify {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// The numbers the conditions are made of. A supremum that is unbounded is +inf.
struct TheoremConstants {
  double delta_d = 0.0;    ///< >= sup ||d'|| [m/s^3].
  double delta_tau = 0.0;  ///< >= sup ||tau_d'|| [rad/s^3].
  double beta_1 = 0.0;     ///< >= sup ||alpha_1'|| [1/s].
  double beta_2 = 0.0;     ///< >= sup ||alpha_2'|| [rad/s^2].
  double psi_max = 0.0;    ///< >= sup zeta^2 (1 + thetabar^2) [m^2/s^4].
  double y_max = 1.0;      ///< >= sup max(sec^2 phi, sec^2 theta), >= 1.
  double eps = 1.0;        ///< Young's constant, > 0.
  double mu_2 = 1.0;       ///< Invariant level, > 0.
  double zeta_ref_min = 0.0;  ///< <= inf_t (g + z_r''(t) - d_3(t)) over the scenarios [m/s^2].
  double e_pz0_max = 0.0;     ///< max |e_pz(0)| over the scenarios [m].
};

struct Condition {
  std::string name;
  double lambda_min = std::numeric_limits<double>::quiet_NaN();  ///< NaN for scalar conditions.
  double margin = 0.0;  ///< > 0 when the condition holds (lambda_min, or a difference).
  bool holds = false;
};

struct TheoremResult {
  std::vector<Condition> conditions;  ///< In the order they are checked (see ConditionNames()).
  double c0 = 0.0, c1 = 0.0, mu_0 = kInf, position_bound = kInf;
  double zeta_min = 0.0;           ///< Lower bound of zeta on the set.
  std::string binding_condition;   ///< The condition whose lambda_min is c0.
  std::string dominant_c1_term;    ///< "delta_d^2/2", "delta_tau^2/2", "eps2^2/2" or "eps".
  bool all_hold = false;
  /// First condition that does not hold, or nullptr.
  [[nodiscard]] const Condition* FirstFailure() const;
};

/// K1_star, K2_star, K3, L1_star, L2_star, zeta_positive_on_set, Gamma1_star, Gamma2_star,
/// mu0_below_mu2, VT0_within_mu2.
[[nodiscard]] const std::vector<std::string>& ConditionNames();

/// Lower bound of zeta over the set at level mu_2 (see the file comment).
[[nodiscard]] double ZetaLowerBound(const control::DobDscGains& k, double zeta_ref_min,
                                    double e_pz0_max, double mu_2);

/// The largest mu_2 with ZetaLowerBound > 0 (0 if none): above it no finite certificate exists.
[[nodiscard]] double Mu2TiltCeiling(const control::DobDscGains& k, double zeta_ref_min,
                                    double e_pz0_max);

/// Evaluates every condition, c0, c1, mu_0 and the position bound.
[[nodiscard]] TheoremResult EvaluateTheorem(Mode mode, const control::DobDscGains& k,
                                            const TheoremConstants& c, double V_T0);

/// c1/c0 (paper) or c1/(2 c0) (strict) as a function of eps with the other constants fixed;
/// +inf where c0 <= 0.
[[nodiscard]] double Mu0OfEps(Mode mode, const control::DobDscGains& k, const TheoremConstants& c,
                              double eps);

/// The eps > 0 that minimises mu_0 (equivalently maximises mu_2 - mu_0 for a fixed mu_2).
/// mu_0 is quasi-convex in eps (c1 affine, c0 concave), so golden-section search on log eps
/// over the bracket where c0 > 0 finds it. Returns +inf when no eps makes c0 > 0.
[[nodiscard]] double OptimalEps(Mode mode, const control::DobDscGains& k,
                                const TheoremConstants& c);

}  // namespace quadtune::certify
