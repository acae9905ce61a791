// Bounds of the disturbance and reference classes (Assumptions 1 and 2 of [HaPark2022]) from
// the scenario formulas, the maximum over the problem's scenarios; a bound declared in the
// problem's certify section wins, and the result says which.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "certify/options.h"
#include "model/airframe.h"
#include "scenario/scenario.h"
#include "sim/simulate.h"

namespace quadtune::certify {

/// One bound with where it came from.
struct BoundValue {
  double value = 0.0;
  std::string evidence;       ///< "formula" or "declared".
  double formula_value = 0.0; ///< What the formulas give (also when a declared value wins).
  std::string scenario;       ///< Scenario attaining the formula maximum.
  /// The largest value at sampled times t in [0, t_ref] of the problem's own scenarios (for
  /// delta_d: ||d'(t)||; for mu_1: the sum of the sampled sups of the eight reference
  /// derivatives): a LOWER bound of the supremum, whatever the grid. A declared bound below it
  /// is false for the problem's own scenarios (Verify reports it). Infinite for a jump step.
  double sampled_value = 0.0;
  std::string sampled_scenario;  ///< Scenario attaining sampled_value.
  double sampled_time = 0.0;     ///< Where it was attained [s] (delta_d, delta_tau only).
};

struct ClassBounds {
  BoundValue delta_d;    ///< sup ||d'|| [m/s^3]: norm of the per-axis bounds sum |A| w (+ ramps).
  BoundValue delta_tau;  ///< sup ||tau_d'|| [rad/s^3].
  BoundValue mu_1;       ///< Reference::Bounds().mu1().
  /// Lower bound of g + z_r''(t) - d_3(t) over all t and scenarios [m/s^2]:
  /// g - sup|z_r''| - (offset_3 + sum |A| + sum of positive ramps).
  double zeta_ref_min = 0.0;
  Eigen::Vector3d e_p0_abs = Eigen::Vector3d::Zero();  ///< max_scenarios |p(0) - p_r(0)| per axis.
  double t_ref = 0.0;  ///< Horizon over which set samples draw the reference time [s].
};

/// Sample grid of the lower bounds: at most kMaxBoundSamples + 1 times over [0, t_ref], spaced
/// at most 1/kSamplesPerPeriod of the fastest term's period when that fits. A sinusoid sampled
/// 64 times per period is seen within cos(pi/64) = 0.9988 of its peak; a coarser grid (the
/// cap) still gives a valid, only looser, lower bound.
inline constexpr int kSamplesPerPeriod = 64;
inline constexpr int kMaxBoundSamples = 50000;

/// `airframe` is the controller's model (its g enters zeta).
[[nodiscard]] ClassBounds ComputeClassBounds(const model::Airframe& airframe,
                                             const std::vector<scenario::Scenario>& scenarios,
                                             const CertifyOptions& options,
                                             const sim::SimulationOptions& simulation);

}  // namespace quadtune::certify
