// Dual: a minimal forward-mode dual number (value + one directional derivative) for tests.
// Instantiating a templated law with Dual whose derivative parts hold x' gives the exact time
// derivative of every intermediate along the flow, without finite-difference error.
// Comparisons look at the value only (as ceres::Jet does).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <ostream>

namespace quadtune::testing {

struct Dual {
  double v = 0.0;  ///< Value.
  double d = 0.0;  ///< Derivative.

  constexpr Dual() = default;
  constexpr Dual(double value, double derivative = 0.0) : v(value), d(derivative) {}  // NOLINT

  Dual& operator+=(const Dual& o) {
    v += o.v;
    d += o.d;
    return *this;
  }
  Dual& operator-=(const Dual& o) {
    v -= o.v;
    d -= o.d;
    return *this;
  }
  Dual& operator*=(const Dual& o) {
    d = d * o.v + v * o.d;
    v *= o.v;
    return *this;
  }
  Dual& operator/=(const Dual& o) {
    d = (d * o.v - v * o.d) / (o.v * o.v);
    v /= o.v;
    return *this;
  }
};

inline Dual operator+(const Dual& a) { return a; }
inline Dual operator-(const Dual& a) { return {-a.v, -a.d}; }
inline Dual operator+(const Dual& a, const Dual& b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(const Dual& a, const Dual& b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator*(const Dual& a, const Dual& b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator/(const Dual& a, const Dual& b) {
  return {a.v / b.v, (a.d * b.v - a.v * b.d) / (b.v * b.v)};
}
inline Dual operator+(const Dual& a, double b) { return {a.v + b, a.d}; }
inline Dual operator+(double a, const Dual& b) { return {a + b.v, b.d}; }
inline Dual operator-(const Dual& a, double b) { return {a.v - b, a.d}; }
inline Dual operator-(double a, const Dual& b) { return {a - b.v, -b.d}; }
inline Dual operator*(const Dual& a, double b) { return {a.v * b, a.d * b}; }
inline Dual operator*(double a, const Dual& b) { return {a * b.v, a * b.d}; }
inline Dual operator/(const Dual& a, double b) { return {a.v / b, a.d / b}; }
inline Dual operator/(double a, const Dual& b) { return {a / b.v, -a * b.d / (b.v * b.v)}; }

inline bool operator==(const Dual& a, const Dual& b) { return a.v == b.v; }
inline bool operator!=(const Dual& a, const Dual& b) { return a.v != b.v; }
inline bool operator<(const Dual& a, const Dual& b) { return a.v < b.v; }
inline bool operator>(const Dual& a, const Dual& b) { return a.v > b.v; }
inline bool operator<=(const Dual& a, const Dual& b) { return a.v <= b.v; }
inline bool operator>=(const Dual& a, const Dual& b) { return a.v >= b.v; }

inline Dual sin(const Dual& a) { return {std::sin(a.v), std::cos(a.v) * a.d}; }
inline Dual cos(const Dual& a) { return {std::cos(a.v), -std::sin(a.v) * a.d}; }
inline Dual tan(const Dual& a) {
  const double t = std::tan(a.v);
  return {t, (1.0 + t * t) * a.d};
}
inline Dual sqrt(const Dual& a) {
  const double s = std::sqrt(a.v);
  return {s, a.d / (2.0 * s)};
}
inline Dual atan(const Dual& a) { return {std::atan(a.v), a.d / (1.0 + a.v * a.v)}; }
inline Dual abs(const Dual& a) { return a.v < 0.0 ? -a : a; }
inline bool isfinite(const Dual& a) { return std::isfinite(a.v) && std::isfinite(a.d); }

inline std::ostream& operator<<(std::ostream& os, const Dual& a) {
  return os << "(" << a.v << " + " << a.d << " eps)";
}

/// Value parts / derivative parts of a Dual matrix.
template <typename Derived>
auto Values(const Eigen::MatrixBase<Derived>& m) {
  return m.unaryExpr([](const Dual& x) { return x.v; }).eval();
}
template <typename Derived>
auto Derivs(const Eigen::MatrixBase<Derived>& m) {
  return m.unaryExpr([](const Dual& x) { return x.d; }).eval();
}

/// Dual vector with the given values and derivatives.
template <int N>
Eigen::Matrix<Dual, N, 1> MakeDual(const Eigen::Matrix<double, N, 1>& value,
                                   const Eigen::Matrix<double, N, 1>& derivative) {
  Eigen::Matrix<Dual, N, 1> out;
  for (int i = 0; i < N; ++i) out[i] = Dual(value[i], derivative[i]);
  return out;
}

}  // namespace quadtune::testing

namespace Eigen {
template <>
struct NumTraits<quadtune::testing::Dual> : GenericNumTraits<double> {
  using Real = quadtune::testing::Dual;
  using NonInteger = quadtune::testing::Dual;
  using Nested = quadtune::testing::Dual;
  using Literal = quadtune::testing::Dual;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 2,
    AddCost = 2,
    MulCost = 4,
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline Real highest() { return Real(std::numeric_limits<double>::max()); }
  static inline Real lowest() { return Real(std::numeric_limits<double>::lowest()); }
  static inline int digits10() { return std::numeric_limits<double>::digits10; }
};
}  // namespace Eigen
