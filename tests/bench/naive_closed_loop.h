// The paper problem's closed loop written the direct way, as a first implementation would be:
// std::vector state, a std::function right-hand side, every trigonometric value recomputed where
// it is used, a new vector per stage, the full trajectory stored. It is the benchmark's plain
// reference point (README "Speed"), and a second, independent transcription of equations.md:
// the benchmark checks that both give the same RMSE.
#pragma once

#include <cmath>
#include <functional>
#include <numbers>
#include <vector>

namespace quadtune::bench {

inline double NaivePaperRmse(double h) {
  using V = std::vector<double>;
  const double pi = std::numbers::pi, m = 4.34, g = 9.8;
  const double J[3] = {0.082, 0.0845, 0.1377};
  const double K1 = 3, K2 = 5, K3 = 5, L1 = 10, L2 = 10, Gp = 1, G1 = 0.01, G2 = 0.01, eps2 = 0.5;
  auto ref = [&](double t, int axis, int n) {  // n-th derivative of p_r
    const double w[3] = {pi / 10, pi / 10, pi / 60}, a[3] = {5, 4, 5}, ph[3] = {pi / 2, 0, 0};
    return a[axis] * std::pow(w[axis], n) * std::sin(w[axis] * t + ph[axis] + n * pi / 2);
  };
  auto taud = [&](double t, int i) {
    const double k = 1 / std::sqrt(3.0);
    return i == 0 ? std::sin(8 * pi * t) * k / J[0]
                  : i == 1 ? std::sin(pi * t) * k / J[1] : std::cos(4 * pi * t) * k / J[2];
  };
  const double d[3] = {2.5, 1.25, 2};
  // x: p(3) v(3) q(3) w(3) ab1(2) ab2(3) rho1(3) rho2(3)
  struct Out { double F; double tau[3]; double a1[2]; double a2[3]; double dh[3]; double th[3]; double e1[3]; double e3[3]; };
  auto law = [&](double t, const V& x, Out* o) {
    const double phi = x[6], th = x[7], psi = x[8];
    double ep[3], epd[3];
    for (int i = 0; i < 3; ++i) { ep[i] = x[i] - ref(t, i, 0); epd[i] = x[3 + i] - ref(t, i, 1); }
    double s[3];
    for (int i = 0; i < 3; ++i) s[i] = epd[i] + Gp * ep[i];
    o->e1[0] = std::cos(psi) * s[0] + std::sin(psi) * s[1];
    o->e1[1] = std::sin(psi) * s[0] - std::cos(psi) * s[1];
    o->e1[2] = s[2];
    for (int i = 0; i < 3; ++i) { o->dh[i] = x[17 + i] + L1 * x[3 + i]; o->th[i] = x[20 + i] + L2 * x[9 + i]; }
    const double ax = Gp * epd[0] - ref(t, 0, 2), ay = Gp * epd[1] - ref(t, 1, 2);
    const double f11 = std::cos(psi) * ax + std::sin(psi) * ay, f12 = std::sin(psi) * ax - std::cos(psi) * ay;
    const double f13 = -g - ref(t, 2, 2) + Gp * epd[2];
    const double eps1 = -K1 * o->e1[2] - f13 - o->dh[2];
    const double zeta = eps1 != 0 ? eps1 : eps2;
    const double pb = std::tan(phi), tb = std::tan(th), Sp = std::sqrt(1 + pb * pb), St = std::sqrt(1 + tb * tb);
    o->F = m * zeta * St * Sp;
    o->a1[0] = (-K1 * o->e1[1] - f12 - o->dh[0] * std::sin(psi) + o->dh[1] * std::cos(psi)) / (zeta * St);
    o->a1[1] = (-K1 * o->e1[0] - f11 - o->dh[0] * std::cos(psi) - o->dh[1] * std::sin(psi)) / zeta;
    const double w1[2] = {x[12] - o->a1[0], x[13] - o->a1[1]};
    const double e2[3] = {pb - x[12], tb - x[13], psi - pi / 4};
    const double Y[3] = {1 / (std::cos(phi) * std::cos(phi)), 1 / (std::cos(th) * std::cos(th)), 1};
    const double ft[3] = {w1[0] / G1, w1[1] / G1, 0.0};
    const double cp[3] = {o->e1[1] * zeta * St, o->e1[0] * zeta, 0};
    double w2[3];
    for (int i = 0; i < 3; ++i) {
      o->a2[i] = (-K2 * e2[i] - ft[i] - cp[i]) / Y[i];
      w2[i] = x[14 + i] - o->a2[i];
      o->e3[i] = x[9 + i] - x[14 + i];
    }
    const double C[3] = {(J[1] - J[2]) * x[10] * x[11], (J[2] - J[0]) * x[9] * x[11], (J[0] - J[1]) * x[9] * x[10]};
    for (int i = 0; i < 3; ++i) o->tau[i] = J[i] * (-K3 * o->e3[i] - o->th[i] - w2[i] / G2 - Y[i] * e2[i]) - C[i];
  };
  std::function<V(double, const V&)> f = [&](double t, const V& x) {
    Out o;
    law(t, x, &o);
    V dx(23);
    const double phi = x[6], th = x[7], psi = x[8];
    const double R[3] = {std::cos(psi) * std::sin(th) * std::cos(phi) + std::sin(psi) * std::sin(phi),
                         std::sin(psi) * std::sin(th) * std::cos(phi) - std::cos(psi) * std::sin(phi),
                         std::cos(th) * std::cos(phi)};
    const double C[3] = {(J[1] - J[2]) * x[10] * x[11], (J[2] - J[0]) * x[9] * x[11], (J[0] - J[1]) * x[9] * x[10]};
    for (int i = 0; i < 3; ++i) {
      dx[i] = x[3 + i];
      dx[3 + i] = R[i] * o.F / m + d[i] - (i == 2 ? g : 0);
      dx[6 + i] = x[9 + i];
      dx[9 + i] = (C[i] + o.tau[i]) / J[i] + taud(t, i);
      dx[14 + i] = (o.a2[i] - x[14 + i]) / G2;
      dx[17 + i] = L1 * ((i == 2 ? g : 0) - R[i] * o.F / m - o.dh[i]) +
                   (i == 0 ? std::cos(psi) * o.e1[0] + std::sin(psi) * o.e1[1]
                           : i == 1 ? std::sin(psi) * o.e1[0] - std::cos(psi) * o.e1[1] : o.e1[2]);
      dx[20 + i] = -L2 * ((o.tau[i] + C[i]) / J[i] + o.th[i]) + o.e3[i];
    }
    for (int i = 0; i < 2; ++i) dx[12 + i] = (o.a1[i] - x[12 + i]) / G1;
    return dx;
  };
  V x(23, 0.0);
  x[1] = -3;
  x[2] = 1;
  for (int i = 0; i < 3; ++i) { x[17 + i] = 0; x[20 + i] = 0; }  // zero rates: rho = 0
  Out o;
  law(0, x, &o);
  x[12] = o.a1[0]; x[13] = o.a1[1];
  law(0, x, &o);
  for (int i = 0; i < 3; ++i) x[14 + i] = o.a2[i];
  const long n = std::lround(60.0 / h);
  std::vector<V> trajectory;
  trajectory.push_back(x);
  auto axpy = [](const V& a, double s, const V& b) { V r(a.size()); for (size_t i = 0; i < a.size(); ++i) r[i] = a[i] + s * b[i]; return r; };
  for (long k = 0; k < n; ++k) {
    const double t = k * h;
    const V k1 = f(t, x), k2 = f(t + h / 2, axpy(x, h / 2, k1)), k3 = f(t + h / 2, axpy(x, h / 2, k2)), k4 = f(t + h, axpy(x, h, k3));
    for (size_t i = 0; i < x.size(); ++i) x[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    trajectory.push_back(x);
  }
  double sum = 0;
  long count = 0;
  for (long k = 0; k <= n; ++k) {
    const double t = k * h;
    if (t < 20 - 1e-9) continue;
    double e2 = 0;
    for (int i = 0; i < 3; ++i) e2 += std::pow(trajectory[k][i] - ref(t, i, 0), 2);
    sum += e2;
    ++count;
  }
  return std::sqrt(sum / count);
}

}  // namespace quadtune::bench
