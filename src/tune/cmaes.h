// RunCmaes(): the covariance matrix adaptation evolution strategy with increasing population
// restarts (IPOP-CMA-ES [Auger2005]) on the unit box u in [0, 1]^n, the global stage of the
// default search. The update is the (mu/mu_w, lambda) CMA-ES of Hansen's tutorial
// [Hansen2016, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, Table 1 and
// eqs. (39)-(47)]; the equation numbers below are the tutorial's.
//
// The weights are those of active CMA-ES (the tutorial's default, eqs. (49)-(53)): the worse
// half of a generation gets negative weights and shrinks C along its directions.
//
// What differs from the textbook, and why:
// - Ranking: candidates are ranked by Better() (feasible before infeasible, then cost, then
//   total constraint violation), i.e. Deb's feasibility rules, so the hard goals steer the
//   global stage itself and a feasible point is found early; no penalty weight to tune.
// - Bounds: a sample outside [0, 1]^n is reflected into the box and the reflected point is
//   what is evaluated and what enters the update (a Lamarckian repair); the box is the search
//   space, so no evaluation is spent outside it.
// - Random numbers are counter-based (StandardNormalAt(seed, k)), so a run is a pure function
//   of (u0, budget, seed) and the evaluations of one generation may run in any order or in
//   parallel: the same bytes for any thread count.
// - The budget is used to the last evaluation: a run that stagnates restarts (population
//   doubled, mean drawn uniformly in the box, sigma reset), and the last generation is
//   truncated to the evaluations left (it is evaluated, not used for an update).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "tune/tuner.h"

namespace quadtune::tune {

struct CmaesOptions {
  /// Initial step size in u (the box has width 1). 0.1, not the textbook 0.3 of the box: the
  /// tuning boxes are wide (a decade or more per gain, on log scales) and the problem's gains
  /// are usually a sensible start, so a first population spread over a third of the box wastes
  /// the small budgets tuning has. Measured with tests/bench/peer_bench.py, 5 seeds, quad_450 and
  /// crazyflie_2x at 200, 500 and 1,000 evaluations (reports/bench/peers.md): with 0.1 the median and
  /// the worst beat python3-cmaes's at every budget on both airframes; 0.3, 0.2 and 0.15 lost some of those
  /// comparisons to python3-cmaes (which starts at 0.3; 6, 6 and 3 of 12), 0.5 (quad_450 only)
  /// was worse than 0.3. The choice was made on those runs: reports/bench/peers.md says how much
  /// that evidence is worth.
  double sigma0 = 0.1;
  int lambda0 = 0;         ///< First population; 0: 4 + floor(3 ln n) (tutorial, Table 1).
  double tol_x = 1e-6;     ///< Restart once sigma max_i sqrt(C_ii) is below this (in u).
  std::uint64_t seed = 1;  ///< Seeds every sample and every restart mean.
};

struct CmaesResult {
  int evaluations = 0;
  int generations = 0;
  int restarts = 0;
  std::string termination;  ///< "MAXEVAL_REACHED" or "FORCED_STOP".
};

/// Evaluates a batch of points of [0, 1]^n (any order, possibly in parallel); returns one
/// evaluation per point, in the order given.
using BatchFn = std::function<std::vector<Evaluation>(const std::vector<Eigen::VectorXd>& u)>;

/// Minimises with IPOP-CMA-ES from mean u0 until `budget` evaluations are spent or `stopped`
/// says so (checked before each generation). The first population is centred on u0; restarts
/// on uniform means.
[[nodiscard]] CmaesResult RunCmaes(const Eigen::VectorXd& u0, int budget, const CmaesOptions& options,
                                   const BatchFn& evaluate, const std::function<bool()>& stopped);

/// Reflects a coordinate into [0, 1] (periodic mirror: -0.2 -> 0.2, 1.3 -> 0.7).
[[nodiscard]] double ReflectIntoUnit(double x);

}  // namespace quadtune::tune
