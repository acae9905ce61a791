// A scalar signal offset + sum_k A_k sin(w_k t + phi_k) with exact derivatives of any order and
// exact bounds on them. References and disturbances are built from it.
#pragma once

#include <cmath>
#include <vector>

#include "common/trig.h"

namespace quadtune::scenario {

/// One term A sin(w t + phase).
struct SinusoidTerm {
  double amplitude = 0.0;  ///< A, in the unit of the signal.
  double omega = 0.0;      ///< w [rad/s], >= 0.
  double phase = 0.0;      ///< Phase [rad].
  bool operator==(const SinusoidTerm&) const = default;
};

/// offset + sum A_k sin(w_k t + phase_k).
struct SinusoidSignal {
  double offset = 0.0;
  std::vector<SinusoidTerm> terms;

  /// d^n/dt^n of the signal at t for n = 0..3, written to out[0..3].
  /// d^n/dt^n A sin(w t + phi) = A w^n sin(w t + phi + n pi/2).
  void Derivatives(double t, double out[4]) const {
    out[0] = offset;
    out[1] = out[2] = out[3] = 0.0;
    for (const auto& s : terms) {
      const double arg = s.omega * t + s.phase;
      const SinCosValue v = SinCos(arg);
      const double sn = v.s, cs = v.c;
      const double a1 = s.amplitude * s.omega, a2 = a1 * s.omega, a3 = a2 * s.omega;
      out[0] += s.amplitude * sn;
      out[1] += a1 * cs;
      out[2] -= a2 * sn;
      out[3] -= a3 * cs;
    }
  }

  /// A bound on sup_t |d^n/dt^n signal|: |offset| + sum|A| for n = 0, sum |A| w^n for n >= 1.
  /// Exact for a single term; for several terms it is the triangle-inequality bound.
  [[nodiscard]] double DerivativeBound(int n) const {
    double bound = (n == 0) ? std::abs(offset) : 0.0;
    for (const auto& s : terms) bound += std::abs(s.amplitude) * std::pow(s.omega, n);
    return bound;
  }

  bool operator==(const SinusoidSignal&) const = default;
};

}  // namespace quadtune::scenario
