// Sine and cosine of one argument together, the hot path's trigonometry.
//
// Why not std::sin / std::cos: a profile of the 60 s paper run (README "Speed") put 42% of the
// time in glibc's sin, cos and sincos, about half of it in saving and restoring the rounding mode
// around every call (libc_feholdsetround_sse_ctx). The closed loop evaluates 9 to 12 of them per
// right-hand side (the three Euler angles, every reference and disturbance sinusoid).
//
// What this is: fdlibm's algorithm [fdlibm, e_rem_pio2.c medium case, k_sin.c, k_cos.c; also in
// FreeBSD msun, musl, V8]: Cody-Waite reduction by pi/2 in three parts (each exact in a product
// with the quadrant number), then the degree-13/14 minimax kernels on [-pi/4, pi/4]. Error below
// 1 ulp, the same bound as glibc's; tests/common/trig_test.cc checks <= 1 ulp against long double
// over 4 million arguments, and next to multiples of pi/2 where the reduction cancels.
//
// What it is not: arguments with |x| >= 2^19 pi/2 (about 8.2e5) go to std::sin / std::cos, which
// have the Payne-Hanek reduction such arguments need. So do NaN and Inf.
//
// A side benefit: the result no longer depends on which glibc variant the CPU selects
// (__sin_fma or __sin_sse2), only on IEEE double arithmetic.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace quadtune {

struct SinCosValue {
  double s = 0.0;  ///< sin x
  double c = 1.0;  ///< cos x
};

namespace trig_detail {

/// fdlibm __kernel_sin(x, y, iy = 1): sin(x + y) for |x| <= pi/4, y the tail of x.
inline double KernelSin(double x, double y) {
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, w = z * z;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  const double v = z * x;
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

/// fdlibm __kernel_cos(x, y): cos(x + y) for |x| <= pi/4.
inline double KernelCos(double x, double y) {
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z;
  const double w1 = 1.0 - hz;
  return w1 + (((1.0 - w1) - hz) + (z * r - x * y));
}

/// Biased exponent of x (bits 52..62).
inline int Exponent(double x) {
  return static_cast<int>((std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff);
}

}  // namespace trig_detail

/// sin x and cos x, each within 1 ulp (see the file comment).
inline SinCosValue SinCos(double x) {
  using namespace trig_detail;
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(x);
  const std::uint32_t ix = static_cast<std::uint32_t>(bits >> 32) & 0x7fffffffu;  // |x|'s high word
  if (ix <= 0x3fe921fbu) return {KernelSin(x, 0.0), KernelCos(x, 0.0)};  // |x| <~ pi/4
  if (ix >= 0x413921fbu) return {std::sin(x), std::cos(x)};  // |x| >~ 2^19 pi/2, NaN, Inf
  // x = n pi/2 + (y0 + y1), |y0 + y1| <= pi/4 (e_rem_pio2.c, medium case). pio2_k has 33
  // significant bits, so fn * pio2_k is exact for |fn| < 2^20; pio2_kt is the rest of pi/2.
  constexpr double invpio2 = 6.36619772367581382433e-01;
  constexpr double pio2_1 = 1.57079632673412561417e+00, pio2_1t = 6.07710050650619224932e-11;
  constexpr double pio2_2 = 6.07710050630396597660e-11, pio2_2t = 2.02226624879595063154e-21;
  constexpr double pio2_3 = 2.02226624871116645580e-21, pio2_3t = 8.47842766036889956997e-32;
  constexpr double kRound = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double fn = (x * invpio2 + kRound) - kRound;
  const int n = static_cast<int>(fn);
  double r = x - fn * pio2_1;
  double w = fn * pio2_1t;  // first round: 85 bits of pi/2
  double y0 = r - w;
  const int j = static_cast<int>(ix >> 20);
  if (j - Exponent(y0) > 16) {  // cancellation: second round, 118 bits
    double t = r;
    w = fn * pio2_2;
    r = t - w;
    w = fn * pio2_2t - ((t - r) - w);
    y0 = r - w;
    if (j - Exponent(y0) > 49) {  // third round, 151 bits
      t = r;
      w = fn * pio2_3;
      r = t - w;
      w = fn * pio2_3t - ((t - r) - w);
      y0 = r - w;
    }
  }
  const double y1 = (r - y0) - w;
  const double ks = KernelSin(y0, y1), kc = KernelCos(y0, y1);
  switch (n & 3) {
    case 0: return {ks, kc};
    case 1: return {kc, -ks};
    case 2: return {-ks, -kc};
    default: return {-kc, ks};
  }
}

}  // namespace quadtune
