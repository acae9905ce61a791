// Affine<N, B>: rigorous affine arithmetic (a reduced affine form, one accumulated error term),
// the number type of interval evidence. A quantity is
//     x = c + sum_{i<N} a_i eps_i + e u,   e >= 0, u in [-1, 1],
// where the noise symbols eps_0..eps_{B-1} range over the unit BALL (the error coordinates of
// the level set {V_T <= mu_2}, scaled by sqrt(2 mu_2)) and eps_B..eps_{N-1} over [-1, 1] (e_p
// and the exogenous values of a box). Why affine and not plain intervals: the enclosure goes
// from error coordinates to a state and back through the law, and interval arithmetic forgets
// that the recomputed e_1 is the e_1 it started from (the dependency problem: on the hover
// problem plain intervals overestimate beta_2 8.6-fold). Affine forms keep every linear
// correlation exactly, so only genuinely nonlinear terms are bounded, and the ball is used as a
// ball (|sum a_i eps_i| <= ||a||_2 over it), not as its bounding box.
//
// Soundness: every operation returns a form whose set of values over the symbols contains the
// exact real result:
//  - linear operations are exact up to the rounding of each coefficient, which is bounded
//    (u = 2^-53 per rounding, on the magnitudes of the terms) and added to e;
//  - a product bounds the product of the deviations: its ball-ball part exactly (a centre shift
//    a.b/2 and a radius |a||b|/2, from the two eigenvalues of the symmetrised outer product), the
//    rest by magnitudes;
//  - a unary function f (1/x, sqrt, sin, cos, atan) is replaced by its first-order Taylor form
//    at the centre with a Lagrange remainder: f(x) = f(c) + f'(c)(x - c) + f''(xi)(x - c)^2/2,
//    f(c) and f'(c) in Interval arithmetic (certify/interval.h: outward rounding, MPFR for sin,
//    cos, atan) and f'' enclosed over the whole range of x;
//  - sums of the error terms are computed in round-to-nearest and then raised by 2^-40
//    relative (a sum of at most a few hundred non-negative terms errs by less than 2^-44).
// A form whose range meets a pole (1/x at 0, sqrt at or below 0), or that overflows, is
// invalid (NaN), and the enclosure treats it as unbounded.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <limits>

#include "certify/interval.h"

namespace quadtune::certify {

template <int N, int B>
struct Affine {
  static_assert(0 <= B && B <= N);
  double c = 0.0;
  std::array<double, N> a{};
  double e = 0.0;

  Affine() { a.fill(0.0); }
  // NOLINTNEXTLINE(google-explicit-constructor): a constant.
  Affine(double v) : c(v) { a.fill(0.0); }

  static Affine Invalid() {
    Affine x;
    x.c = std::numeric_limits<double>::quiet_NaN();
    x.e = std::numeric_limits<double>::quiet_NaN();
    return x;
  }
  [[nodiscard]] bool IsConstant() const {
    if (e != 0.0) return false;
    for (double v : a) {
      if (v != 0.0) return false;
    }
    return true;
  }
  [[nodiscard]] bool IsValid() const { return std::isfinite(c) && std::isfinite(e) && e >= 0.0; }

  /// ||a_ball||_2 rounded up.
  [[nodiscard]] double BallPart() const {
    double s = 0.0;
    for (int i = 0; i < B; ++i)
      s += a[static_cast<std::size_t>(i)] * a[static_cast<std::size_t>(i)];
    return RoundUp(std::sqrt(Raise(s)));
  }
  /// sum_{i >= B} |a_i| rounded up.
  [[nodiscard]] double BoxPart() const {
    double s = 0.0;
    for (int i = B; i < N; ++i) s += std::abs(a[static_cast<std::size_t>(i)]);
    return Raise(s);
  }
  /// sup |x - c| over the symbols, rounded up.
  [[nodiscard]] double Radius() const { return Raise(BallPart() + BoxPart() + e); }
  /// The range of x, outward.
  [[nodiscard]] Interval Range() const {
    if (!IsValid()) return {std::nan(""), std::nan("")};
    const double R = Radius();
    return {RoundDown(c - R), RoundUp(c + R)};
  }
  /// sum |a_i| (all symbols), for rounding-error bounds.
  [[nodiscard]] double L1() const {
    double s = 0.0;
    for (double v : a) s += std::abs(v);
    return Raise(s);
  }

  /// A non-negative sum computed in round-to-nearest, raised to an upper bound.
  static double Raise(double s) { return s == 0.0 ? 0.0 : RoundUp(s * (1.0 + 0x1p-40)); }

  friend Affine operator+(const Affine& x, const Affine& y) {
    if (y.IsConstant() && y.c == 0.0) return x;
    if (x.IsConstant() && x.c == 0.0) return y;
    Affine r;
    r.c = x.c + y.c;
    double mag = std::abs(r.c);
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      r.a[s] = x.a[s] + y.a[s];
      mag += std::abs(r.a[s]);
    }
    r.e = Raise(x.e + y.e + kU * mag + kTiny);
    return r;
  }
  friend Affine operator-(const Affine& x) {
    Affine r;
    r.c = -x.c;
    for (int i = 0; i < N; ++i)
      r.a[static_cast<std::size_t>(i)] = -x.a[static_cast<std::size_t>(i)];
    r.e = x.e;
    return r;
  }
  friend Affine operator+(const Affine& x) { return x; }
  friend Affine operator-(const Affine& x, const Affine& y) { return x + (-y); }

  friend Affine operator*(const Affine& x, const Affine& y) {
    if (x.IsConstant()) return Scale(y, x.c);
    if (y.IsConstant()) return Scale(x, y.c);
    Affine r;
    r.c = x.c * y.c;
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      r.a[s] = x.c * y.a[s] + y.c * x.a[s];
    }
    // Product of the deviations (X_b + X_o + e_x u)(Y_b + Y_o + e_y v), X_b = a_b . eps_b over
    // the ball: X_b Y_b = eps^T (a b^T + b a^T)/2 eps has eigenvalues (a.b -+ |a||b|)/2 (the
    // rest 0), so over the unit ball it lies in a.b/2 +- |a||b|/2: a centre shift and half the
    // product of the norms. The other parts are bounded by their magnitudes.
    double dot = 0.0, dot_mag = 0.0;
    for (int i = 0; i < B; ++i) {
      const auto s = static_cast<std::size_t>(i);
      dot += x.a[s] * y.a[s];
      dot_mag += std::abs(x.a[s] * y.a[s]);
    }
    const double nx = x.BallPart(), ny = y.BallPart();
    const double ox = Raise(x.BoxPart() + x.e), oy = Raise(y.BoxPart() + y.e);
    const double shift = dot / 2.0;
    const double quad = Raise(nx * ny / 2.0 + nx * oy + ox * ny + ox * oy);
    // Rounding: c (one product, then the shift), a_i (two products and a sum), the dot product.
    const double round =
        kU * (std::abs(r.c) + 3.0 * (std::abs(x.c) * y.L1() + std::abs(y.c) * x.L1()) +
              2.0 * std::abs(r.c + shift) + (B + 2) * dot_mag);
    r.c = r.c + shift;
    r.e = Raise(std::abs(x.c) * y.e + std::abs(y.c) * x.e + quad + round + kTiny);
    return r.Checked();
  }
  friend Affine operator/(const Affine& x, const Affine& y) {
    if (y.IsConstant()) {
      if (y.c == 0.0) return Invalid();
      if (y.c == 1.0) return x;
    }
    return x * Recip(y);
  }
  friend Affine operator+(const Affine& x, double k) { return x + Affine(k); }
  friend Affine operator+(double k, const Affine& x) { return Affine(k) + x; }
  friend Affine operator-(const Affine& x, double k) { return x + Affine(-k); }
  friend Affine operator-(double k, const Affine& x) { return Affine(k) + (-x); }
  friend Affine operator*(const Affine& x, double k) { return Scale(x, k); }
  friend Affine operator*(double k, const Affine& x) { return Scale(x, k); }
  friend Affine operator/(const Affine& x, double k) { return x / Affine(k); }
  friend Affine operator/(double k, const Affine& x) { return Affine(k) / x; }
  Affine& operator+=(const Affine& o) { return *this = *this + o; }
  Affine& operator-=(const Affine& o) { return *this = *this - o; }
  Affine& operator*=(const Affine& o) { return *this = *this * o; }
  Affine& operator/=(const Affine& o) { return *this = *this / o; }
  /// "Certainly equal": two equal constants. The law's only comparison is zeta's eps1 == 0;
  /// the enclosure refuses boxes where eps1 may be 0.
  friend bool operator==(const Affine& x, const Affine& y) {
    return x.IsConstant() && y.IsConstant() && x.c == y.c;
  }

  static Affine Scale(const Affine& x, double k) {
    if (k == 1.0) return x;
    if (k == 0.0) return x.IsValid() ? Affine(0.0) : Invalid();
    Affine r;
    r.c = x.c * k;
    double mag = std::abs(r.c);
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      r.a[s] = x.a[s] * k;
      mag += std::abs(r.a[s]);
    }
    r.e = Raise(x.e * std::abs(k) + kU * mag + kTiny);
    return r.Checked();
  }

  /// f(x) = f(c) + f'(c) (x - c) + f''(xi) (x - c)^2 / 2 with F0 = f(c), F1 = f'(c) and
  /// F2 = f'' over the range of x, all enclosures.
  static Affine Taylor(const Affine& x,
                       const Interval& F0,
                       const Interval& F1,
                       const Interval& F2) {
    if (!F0.IsValid() || !F1.IsValid() || !F2.IsValid() || !std::isfinite(F0.lo) ||
        !std::isfinite(F0.hi) || !std::isfinite(F1.lo) || !std::isfinite(F1.hi) ||
        !std::isfinite(F2.lo) || !std::isfinite(F2.hi)) {
      return Invalid();
    }
    const double R = x.Radius();
    Affine r;
    r.c = F0.Mid();
    const double fp = F1.Mid();
    double mag = std::abs(r.c);
    for (int i = 0; i < N; ++i) {
      const auto s = static_cast<std::size_t>(i);
      r.a[s] = fp * x.a[s];
      mag += std::abs(r.a[s]);
    }
    const double rad0 = std::max(RoundUp(F0.hi - r.c), RoundUp(r.c - F0.lo));
    const double rad1 = std::max(RoundUp(F1.hi - fp), RoundUp(fp - F1.lo));
    r.e = Raise(rad0 + std::abs(fp) * x.e + rad1 * R + RoundUp(F2.Mag() * R * R / 2.0) + kU * mag +
                kU * std::abs(fp) * x.L1() + kTiny);
    return r.Checked();
  }

  static Affine Recip(const Affine& x) {
    const Interval X = x.Range();
    if (!X.IsValid() || X.ContainsZero()) return Invalid();
    const Interval C(x.c);
    const Interval inv = Interval(1.0) / C;
    const Interval Xi = Interval(1.0) / X;
    return Taylor(x, inv, -(inv * inv), Interval(2.0) * Xi * Xi * Xi);
  }

  friend Affine sqrt(const Affine& x) {
    if (x.IsConstant() && x.c >= 0.0) {
      const Interval s = certify::sqrt(Interval(x.c));
      if (s.lo == s.hi) return Affine(s.lo);
    }
    const Interval X = x.Range();
    if (!X.IsValid() || !(X.lo > 0.0)) return Invalid();
    const Interval C(x.c);
    const Interval sc = certify::sqrt(C), sX = certify::sqrt(X);
    return Taylor(
        x, sc, Interval(1.0) / (Interval(2.0) * sc), -(Interval(1.0) / (Interval(4.0) * X * sX)));
  }
  friend Affine sin(const Affine& x) {
    const Interval X = x.Range(), C(x.c);
    return Taylor(x, certify::sin(C), certify::cos(C), -certify::sin(X));
  }
  friend Affine cos(const Affine& x) {
    const Interval X = x.Range(), C(x.c);
    return Taylor(x, certify::cos(C), -certify::sin(C), -certify::cos(X));
  }
  friend Affine atan(const Affine& x) {
    const Interval X = x.Range(), C(x.c);
    const Interval one(1.0);
    const Interval d = one + Square(X);
    return Taylor(x, certify::atan(C), one / (one + Square(C)), -(Interval(2.0) * X) / (d * d));
  }

 private:
  static constexpr double kU = 0x1p-53;       // unit roundoff
  static constexpr double kTiny = 0x1p-1022;  // covers underflow of the roundings (N * 2^-1074)
  Affine Checked() const { return IsValid() ? *this : Invalid(); }
};

}  // namespace quadtune::certify

namespace Eigen {
template <int N, int B>
struct NumTraits<quadtune::certify::Affine<N, B>>
    : GenericNumTraits<quadtune::certify::Affine<N, B>> {
  using Real = quadtune::certify::Affine<N, B>;
  using NonInteger = Real;
  using Nested = Real;
  using Literal = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 3
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
  static inline Real dummy_precision() { return Real(1e-12); }
};
}  // namespace Eigen
