// Interval: a closed interval [lo, hi] of reals with outward-rounded arithmetic, the number type
// of interval evidence (certify/enclosure.h). Every operation returns an interval that contains
// the exact result for every pair of reals in its operands:
//  - +, -, *, / and sqrt are correctly rounded to nearest by IEEE 754, so the exact result lies
//    within half an ulp of the computed one; each computed end is moved one ulp outward with
//    std::nextafter. This does not touch the FPU rounding mode: Boost.Interval switches it,
//    which GCC at -O2 does not honour without -frounding-math (constant folding and code motion
//    across the mode switch), and our builds use -O2; MPFI is rigorous too but allocates per
//    number, thousands of times per enclosure of the nested forward-mode type.
//  - sin, cos and atan: glibc's are not correctly rounded, so their ends are computed by MPFR
//    (correctly rounded, MPFR_RNDD / MPFR_RNDU), with the extrema of sin and cos added when the
//    interval may contain one (decided conservatively: a doubtful case includes the extremum).
//  - Division by an interval that contains 0 gives the whole line, and sqrt of an interval with
//    negative part is taken on its non-negative part (sound for the law's sqrt(1 + x^2), whose
//    exact argument is >= 1); any NaN end makes the interval "invalid" (IsValid() false), which
//    the enclosure turns into an unbounded result, never into a finite number.
// This translation unit and its users are compiled with -ffp-contract=off (no fused a*b + c).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace quadtune::certify {

struct Interval {
  double lo = 0.0, hi = 0.0;

  constexpr Interval() = default;
  // NOLINTNEXTLINE(google-explicit-constructor): a double is the degenerate interval [v, v].
  constexpr Interval(double v) : lo(v), hi(v) {}
  constexpr Interval(double l, double h) : lo(l), hi(h) {}

  /// The whole line.
  static constexpr Interval Entire() {
    return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
  [[nodiscard]] bool IsValid() const { return !(std::isnan(lo) || std::isnan(hi)) && lo <= hi; }
  [[nodiscard]] double Mid() const { return lo + (hi - lo) / 2.0; }
  [[nodiscard]] double Width() const { return hi - lo; }
  /// max |x| over the interval (the magnitude).
  [[nodiscard]] double Mag() const { return std::max(std::abs(lo), std::abs(hi)); }
  [[nodiscard]] bool Contains(double v) const { return lo <= v && v <= hi; }
  [[nodiscard]] bool ContainsZero() const { return lo <= 0.0 && 0.0 <= hi; }

  Interval& operator+=(const Interval& o);
  Interval& operator-=(const Interval& o);
  Interval& operator*=(const Interval& o);
  Interval& operator/=(const Interval& o);
};

/// One ulp down / up (identity on infinities of the matching sign; NaN stays NaN).
inline double RoundDown(double x) {
  return std::nextafter(x, -std::numeric_limits<double>::infinity());
}
inline double RoundUp(double x) {
  return std::nextafter(x, std::numeric_limits<double>::infinity());
}

/// Exactly 0 or exactly 1: operations with them are exact (no widening), which keeps the many
/// zero partials of the forward-mode types exact and cheap.
inline bool IsZero(const Interval& a) { return a.lo == 0.0 && a.hi == 0.0; }
inline bool IsOne(const Interval& a) { return a.lo == 1.0 && a.hi == 1.0; }

inline Interval operator+(const Interval& a, const Interval& b) {
  if (IsZero(b)) return a;
  if (IsZero(a)) return b;
  return {RoundDown(a.lo + b.lo), RoundUp(a.hi + b.hi)};
}
inline Interval operator-(const Interval& a, const Interval& b) {
  if (IsZero(b)) return a;
  if (IsZero(a)) return {-b.hi, -b.lo};
  return {RoundDown(a.lo - b.hi), RoundUp(a.hi - b.lo)};
}
inline Interval operator-(const Interval& a) { return {-a.hi, -a.lo}; }
inline Interval operator+(const Interval& a) { return a; }

/// The square of one interval: [0, mag^2] when it contains 0 (x * x of the same quantity).
inline Interval Square(const Interval& a) {
  if (a.lo >= 0.0) return {RoundDown(a.lo * a.lo), RoundUp(a.hi * a.hi)};
  if (a.hi <= 0.0) return {RoundDown(a.hi * a.hi), RoundUp(a.lo * a.lo)};
  const double m = a.Mag();
  return {0.0, RoundUp(m * m)};
}

inline Interval operator*(const Interval& a, const Interval& b) {
  // The same object twice is the same real: its square (tighter than the product of two
  // independent intervals, and still an enclosure). DobDscTerms multiplies phibar by itself.
  if (&a == &b) return Square(a);
  if ((IsZero(a) && std::isfinite(b.lo) && std::isfinite(b.hi)) ||
      (IsZero(b) && std::isfinite(a.lo) && std::isfinite(a.hi))) {
    return Interval(0.0);
  }
  if (IsOne(a)) return b;
  if (IsOne(b)) return a;
  const double p1 = a.lo * b.lo, p2 = a.lo * b.hi, p3 = a.hi * b.lo, p4 = a.hi * b.hi;
  // 0 * inf is NaN: an end with an infinite factor against a zero one is the whole line.
  if (std::isnan(p1) || std::isnan(p2) || std::isnan(p3) || std::isnan(p4)) {
    return (a.IsValid() && b.IsValid()) ? Interval::Entire() : Interval(std::nan(""), std::nan(""));
  }
  return {RoundDown(std::min({p1, p2, p3, p4})), RoundUp(std::max({p1, p2, p3, p4}))};
}

inline Interval operator/(const Interval& a, const Interval& b) {
  if (!a.IsValid() || !b.IsValid()) return {std::nan(""), std::nan("")};
  if (b.ContainsZero()) return Interval::Entire();
  const double q1 = a.lo / b.lo, q2 = a.lo / b.hi, q3 = a.hi / b.lo, q4 = a.hi / b.hi;
  return {RoundDown(std::min({q1, q2, q3, q4})), RoundUp(std::max({q1, q2, q3, q4}))};
}

inline Interval& Interval::operator+=(const Interval& o) { return *this = *this + o; }
inline Interval& Interval::operator-=(const Interval& o) { return *this = *this - o; }
inline Interval& Interval::operator*=(const Interval& o) { return *this = *this * o; }
inline Interval& Interval::operator/=(const Interval& o) { return *this = *this / o; }

/// sqrt on the non-negative part; [NaN, NaN] when the whole interval is negative.
inline Interval sqrt(const Interval& a) {
  if (!a.IsValid() || a.hi < 0.0) return {std::nan(""), std::nan("")};
  const double lo = a.lo <= 0.0 ? 0.0 : std::max(0.0, RoundDown(std::sqrt(a.lo)));
  return {lo, RoundUp(std::sqrt(a.hi))};
}

/// Rigorous (MPFR) enclosures; interval.cc.
Interval sin(const Interval& a);
Interval cos(const Interval& a);
Interval atan(const Interval& a);

/// The hull of two intervals.
inline Interval Hull(const Interval& a, const Interval& b) {
  return {std::min(a.lo, b.lo), std::max(a.hi, b.hi)};
}

/// "Certainly equal": both degenerate and equal. The law's only comparison is zeta's
/// `eps1 == 0` (15); the enclosure refuses boxes where eps1 may be 0 before it gets there.
inline bool operator==(const Interval& a, const Interval& b) {
  return a.lo == a.hi && b.lo == b.hi && a.lo == b.lo;
}

}  // namespace quadtune::certify

namespace Eigen {
template <>
struct NumTraits<quadtune::certify::Interval> : GenericNumTraits<quadtune::certify::Interval> {
  using Real = quadtune::certify::Interval;
  using NonInteger = quadtune::certify::Interval;
  using Nested = quadtune::certify::Interval;
  using Literal = quadtune::certify::Interval;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 4,
    MulCost = 8
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  static inline Real dummy_precision() { return Real(1e-12); }
};
}  // namespace Eigen
