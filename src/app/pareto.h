// `quadtune pareto RUN_DIR`: the Pareto front a tune wrote (tune.json "pareto": feasible,
// non-dominated evaluations on steady RMSE, peak |tau| and peak thrust, each with its gains),
// and any of its points exported as a gains file for simulate, verify or a flight stack. The
// point tune reports is the one of least cost (the problem's aggregate); another trade-off may
// suit a user better (a smaller RMSE for a larger peak torque, say).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "control/controller_spec.h"

namespace quadtune::app {

struct ParetoPoint {
  double rmse_steady = 0.0;      ///< [m]
  double torque_abs_max = 0.0;   ///< [N m]
  double thrust_max = 0.0;       ///< [N]
  std::optional<double> mu_0;    ///< Theorem 1's mu_0, when a certificate goal added it.
  std::optional<double> cost;    ///< The problem's cost at the point.
  control::ControllerSpec gains;
};

/// The front of RUN_DIR/tune.json, in its order (sorted by steady RMSE). @throws InputError
/// naming the file (and the point and key) when it is missing, not a tune run, or damaged.
[[nodiscard]] std::vector<ParetoPoint> ReadParetoFront(const std::string& run_dir);

/// The index of the least-cost point (the one tune reports when its cost is the aggregate), or
/// -1 when no point has a cost.
[[nodiscard]] int LeastCostPoint(const std::vector<ParetoPoint>& front);

}  // namespace quadtune::app
