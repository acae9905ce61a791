// Dual<T, N>: forward-mode differentiation over any scalar T (double, Interval, or another
// Dual), a + sum_i v_i delta_i with delta_i delta_j = 0. ceres::Jet does the same for T = double
// only (its comparisons and Eigen plumbing assume a real scalar); interval evidence needs
// Dual<Dual<Interval, N>, 1>: the inner partials are the gradient over the region, the outer one
// the derivative along the flow (alpha' = d alpha/dx x' + d alpha/dt).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>

#include "certify/interval.h"

namespace quadtune::certify {

template <typename T, int N>
struct Dual {
  T a{};
  std::array<T, N> v{};

  Dual() = default;
  // NOLINTNEXTLINE(google-explicit-constructor): a constant (no partials).
  Dual(double c) : a(T(c)) { v.fill(T(0.0)); }
  /// A constant of type T (no partials).
  static Dual Of(const T& value) {
    Dual d;
    d.a = value;
    d.v.fill(T(0.0));
    return d;
  }
  /// value + delta_k.
  static Dual Variable(const T& value, int k) {
    Dual d = Of(value);
    d.v[static_cast<std::size_t>(k)] = T(1.0);
    return d;
  }

  Dual& operator+=(const Dual& o) { return *this = *this + o; }
  Dual& operator-=(const Dual& o) { return *this = *this - o; }
  Dual& operator*=(const Dual& o) { return *this = *this * o; }
  Dual& operator/=(const Dual& o) { return *this = *this / o; }

  friend Dual operator+(const Dual& x, const Dual& y) {
    Dual r;
    r.a = x.a + y.a;
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] + y.v[i];
    return r;
  }
  friend Dual operator-(const Dual& x, const Dual& y) {
    Dual r;
    r.a = x.a - y.a;
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] - y.v[i];
    return r;
  }
  friend Dual operator-(const Dual& x) {
    Dual r;
    r.a = -x.a;
    for (int i = 0; i < N; ++i) r.v[i] = -x.v[i];
    return r;
  }
  friend Dual operator+(const Dual& x) { return x; }
  friend Dual operator*(const Dual& x, const Dual& y) {
    Dual r;
    r.a = x.a * y.a;  // x * x of one object reaches T's square (interval.h)
    for (int i = 0; i < N; ++i) r.v[i] = x.a * y.v[i] + x.v[i] * y.a;
    return r;
  }
  friend Dual operator/(const Dual& x, const Dual& y) {
    Dual r;
    r.a = x.a / y.a;
    const T inv = T(1.0) / y.a;
    // (x/y)' = (x' - (x/y) y') / y
    for (int i = 0; i < N; ++i) r.v[i] = (x.v[i] - r.a * y.v[i]) * inv;
    return r;
  }
  friend Dual operator+(const Dual& x, double c) { return x + Dual(c); }
  friend Dual operator+(double c, const Dual& x) { return Dual(c) + x; }
  friend Dual operator-(const Dual& x, double c) { return x - Dual(c); }
  friend Dual operator-(double c, const Dual& x) { return Dual(c) - x; }
  friend Dual operator*(const Dual& x, double c) {
    Dual r;
    r.a = x.a * T(c);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * T(c);
    return r;
  }
  friend Dual operator*(double c, const Dual& x) { return x * c; }
  friend Dual operator/(const Dual& x, double c) { return x / Dual(c); }
  friend Dual operator/(double c, const Dual& x) { return Dual(c) / x; }
  /// Compares values only (as ceres::Jet): the law's `eps1 == 0`.
  friend bool operator==(const Dual& x, const Dual& y) { return x.a == y.a; }

  friend Dual sqrt(const Dual& x) {
    using std::sqrt;
    Dual r;
    r.a = sqrt(x.a);
    const T d = T(1.0) / (T(2.0) * r.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * d;
    return r;
  }
  friend Dual sin(const Dual& x) {
    using std::cos;
    using std::sin;
    Dual r;
    r.a = sin(x.a);
    const T d = cos(x.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * d;
    return r;
  }
  friend Dual cos(const Dual& x) {
    using std::cos;
    using std::sin;
    Dual r;
    r.a = cos(x.a);
    const T d = -sin(x.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * d;
    return r;
  }
  friend Dual atan(const Dual& x) {
    using std::atan;
    Dual r;
    r.a = atan(x.a);
    const T d = T(1.0) / (T(1.0) + x.a * x.a);
    for (int i = 0; i < N; ++i) r.v[i] = x.v[i] * d;
    return r;
  }
};

}  // namespace quadtune::certify

namespace Eigen {
template <typename T, int N>
struct NumTraits<quadtune::certify::Dual<T, N>> : GenericNumTraits<quadtune::certify::Dual<T, N>> {
  using Real = quadtune::certify::Dual<T, N>;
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
