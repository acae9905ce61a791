// Interval evidence: rigorous upper bounds of beta_1 = sup ||alpha_1'||, beta_2 = sup
// ||alpha_2'||, Psi_max = sup zeta^2 (1 + thetabar^2) and y_max = sup max(sec^2 phi, sec^2 theta)
// over a CertifiedRegion (certify/region.h), by branch and bound on boxes:
//  - the 20 error coordinates range over the whole ball {|c| <= r}, r = sqrt(2 mu_2), as 20
//    affine noise symbols constrained to the unit ball (certify/affine.h); e_p (3) and the 19
//    exogenous values range over a box, one symbol each;
//  - on a box, RatesAtT (certify/flow.h) runs on Dual<Affine, 1>: alpha' along the flow as an
//    affine form of the symbols with a rigorous error term; the bound of a vector quantity
//    c + A eps + e u is ||c|| + ||A_ball||_2 (verified eigenvalue bound) + ||A_box rows||_1 +
//    ||e||, of a scalar the upper end of its range;
//  - the box with the largest relative gap to the lower bound (the sampled supremum) is
//    bisected along the box dimension with the largest weighted coefficient, until every gap
//    is within the stated tolerance or the box budget is spent. Boxes where eps_1 (zeta) may
//    be 0 are unbounded.
// The result holds for the exact real closed loop of the paper's plant on the region: every
// rounding of the evaluation is enclosed.
#pragma once

#include <cstdint>
#include <string>

#include "certify/region.h"
#include "control/dob_dsc_controller.h"
#include "model/airframe.h"

namespace quadtune::certify {

struct EnclosureOptions {
  int max_boxes = 4000;   ///< Box budget (boxes evaluated, root included), >= 1.
  double rel_gap = 1e-3;  ///< Stop when every upper bound is within this of its lower bound.
};

/// An enclosure [lower, upper] of one supremum: upper is proved, lower is a value attained.
struct EnclosedSupremum {
  double lower = 0.0;  ///< From points of the region (the sampled supremum).
  double upper = 0.0;  ///< Proved bound (+inf when some box stayed unbounded).
  [[nodiscard]] double RelGap() const { return lower > 0.0 ? (upper - lower) / lower : upper; }
};

struct EnclosureResult {
  EnclosedSupremum beta_1, beta_2, psi_max, y_max;
  std::int64_t boxes = 0;            ///< Boxes evaluated.
  std::int64_t pruned = 0;           ///< Boxes discarded (outside the ball).
  std::int64_t unbounded_boxes = 0;  ///< Leaves where zeta may vanish or the evaluation overflowed.
  bool converged = false;            ///< Every gap within rel_gap.
};

/// Lower bounds (attained values) are passed in; they only steer the search and set the gaps.
[[nodiscard]] EnclosureResult EncloseSuprema(const control::DobDscGains& gains,
                                             const model::Airframe& airframe,
                                             const CertifiedRegion& region,
                                             double lower_beta_1,
                                             double lower_beta_2,
                                             double lower_psi_max,
                                             double lower_y_max,
                                             const EnclosureOptions& options);

/// The four quantities at one point of the region by the same templates in double (tests, and
/// the sampled evidence's box points): [||alpha_1'||, ||alpha_2'||, psi, y]; false where zeta = 0.
bool RegionPointQuantities(const control::DobDscGains& gains,
                           const model::Airframe& airframe,
                           const double coords[20],
                           const Eigen::Vector3d& e_p,
                           const double exo[kExoDims],
                           double out[4]);

}  // namespace quadtune::certify
