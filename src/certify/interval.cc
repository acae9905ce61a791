#include "certify/interval.h"

#include <mpfr.h>

#include <numbers>

namespace quadtune::certify {

namespace {

enum class Fn { kSin, kCos, kAtan };

/// f(x) rounded toward -inf (down) or +inf, correctly (MPFR at 53 bits: the double result is
/// the exact value rounded in that direction).
double Eval(Fn f, double x, bool up) {
  mpfr_t in, out;
  mpfr_init2(in, 53);
  mpfr_init2(out, 53);
  mpfr_set_d(in, x, MPFR_RNDN);  // exact: x is a double
  const mpfr_rnd_t rnd = up ? MPFR_RNDU : MPFR_RNDD;
  switch (f) {
    case Fn::kSin:
      mpfr_sin(out, in, rnd);
      break;
    case Fn::kCos:
      mpfr_cos(out, in, rnd);
      break;
    case Fn::kAtan:
      mpfr_atan(out, in, rnd);
      break;
  }
  const double r = mpfr_get_d(out, rnd);  // exact at 53 bits
  mpfr_clear(in);
  mpfr_clear(out);
  return r;
}

/// Whether [a, b] may contain a point offset + 2 pi k (k integer). Conservative: the test is
/// widened by 1e-9 periods, far above the rounding of a / (2 pi) for |a| < 1e6 (~1e-10).
bool MayContain(double a, double b, double offset) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  constexpr double kSlack = 1e-9;
  const double ka = std::ceil((a - offset) / kTwoPi - kSlack);
  const double kb = std::floor((b - offset) / kTwoPi + kSlack);
  return ka <= kb;
}

Interval Periodic(const Interval& a, Fn f) {
  if (!a.IsValid()) return {std::nan(""), std::nan("")};
  // Beyond 1e6 rad or over a full period the periodicity test is not worth trusting: [-1, 1].
  if (!(a.Width() < 2.0 * std::numbers::pi) || a.Mag() > 1e6) return {-1.0, 1.0};
  // cos: max at 2 pi k, min at pi + 2 pi k; sin: max at pi/2 + 2 pi k, min at -pi/2 + 2 pi k.
  const double at_max = f == Fn::kCos ? 0.0 : std::numbers::pi / 2.0;
  const double at_min = f == Fn::kCos ? std::numbers::pi : -std::numbers::pi / 2.0;
  // Between critical points the function is monotone: the extremes are at the ends.
  const double hi =
      MayContain(a.lo, a.hi, at_max) ? 1.0 : std::max(Eval(f, a.lo, true), Eval(f, a.hi, true));
  const double lo =
      MayContain(a.lo, a.hi, at_min) ? -1.0 : std::min(Eval(f, a.lo, false), Eval(f, a.hi, false));
  return {std::max(-1.0, lo), std::min(1.0, hi)};
}

}  // namespace

Interval sin(const Interval& a) { return Periodic(a, Fn::kSin); }
Interval cos(const Interval& a) { return Periodic(a, Fn::kCos); }

Interval atan(const Interval& a) {
  if (!a.IsValid()) return {std::nan(""), std::nan("")};
  return {Eval(Fn::kAtan, a.lo, false), Eval(Fn::kAtan, a.hi, true)};  // increasing
}

}  // namespace quadtune::certify
