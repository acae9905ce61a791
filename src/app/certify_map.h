// quadtune certify-map: where each theorem proves the gains, over a grid of two gain blocks
// (say Gamma1 x Gamma2), with the problem's own gains marked. At every grid point the problem's
// gains are changed in those two blocks (every entry of a block set to the grid value) and
// verified by Theorem 1 (the problem's certify options) and by the quadratic certificate
// (docs/quadratic-certificate.md). A map of verdicts, each a full verification: its points are
// proved or not exactly as `quadtune verify` would say.
#pragma once

#include <string>
#include <vector>

#include "certify/quadratic.h"
#include "problem/problem.h"

namespace quadtune::app {

struct CertifyMapInput {
  problem::Problem problem;      ///< DOB-DSC, with the gains to mark.
  std::string x_gain = "Gamma1"; ///< Gain block on the x axis.
  std::string y_gain = "Gamma2"; ///< Gain block on the y axis.
  double x_min = 0.0, x_max = 0.0, y_min = 0.0, y_max = 0.0;  ///< 0, 0: value / 10 .. value * 10.
  int grid = 4;                  ///< Points per axis (log spaced), 2 .. 12.
  int threads = 0;               ///< 0: all cores; the map does not depend on it.
  certify::QuadraticOptions quadratic;  ///< Options of the quadratic certificate per point.
};

struct CertifyMapPoint {
  double x = 0.0, y = 0.0;
  std::string theorem1;   ///< Theorem 1's verdict ("certified", "not_certified", "unknown").
  std::string strength1;  ///< Its claim strength ("proved", "sampled", ...; "none").
  std::string quadratic;  ///< The quadratic certificate's verdict.
  double ultimate_e_p = 0.0;  ///< Its proved ultimate max_i |e_p,i| [m] (0 when not certified).
  bool problem_point = false; ///< The problem's own gains (the marked point).
};

struct CertifyMapResult {
  std::string problem_name, x_gain, y_gain;
  std::vector<CertifyMapPoint> points;  ///< Row-major over y then x; the problem's point last.
  double wall_seconds = 0.0;
};

/// Validates (InputError: not DOB-DSC, unknown or scalar-less block names, bad ranges or grid)
/// and verifies every point.
[[nodiscard]] CertifyMapResult RunCertifyMap(const CertifyMapInput& in);

/// certify_map.json (schema_version 1).
[[nodiscard]] std::string CertifyMapJson(const CertifyMapResult& r);

}  // namespace quadtune::app
