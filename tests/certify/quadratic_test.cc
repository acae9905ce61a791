#include "certify/quadratic.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cstdio>
#include <cstdlib>
#include <random>

#include "certify/flow.h"
#include "problem/problem.h"

namespace quadtune::certify {
namespace {

TEST(QuadraticExperiment, Hover) {
  VerifyInput in = problem::VerifyInputOf(problem::LoadProblemFile("problems/hover_450_practical.yaml"));
  ExogenousBox W;
  const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, 1.0);
  W.values = region.exo;
  W.rates = DisturbanceRateRanges(in.scenarios);
  std::array<double, kExoDims> wc{};
  std::array<double, kRateDims> rc{};
  for (int i = 0; i < kExoDims; ++i) wc[i] = (W.values[i].lo + W.values[i].hi) / 2;
  const Eigen::MatrixXd A = LinearisedErrorDynamics(in.gains, in.airframe, wc, rc);
  ExogenousBox W0 = W;
  for (auto& v : W0.values) v.lo = v.hi = (v.lo + v.hi) / 2;
  for (auto& v : W0.rates) v.lo = v.hi = 0.0;
  {
    const double frac = 0;
    const double ab = 0;
    QuadraticOptions o; o.level_min = 1e-10; o.level_max = 1; o.level_grid = 21;
    o.search_per_state = std::getenv("PER") != nullptr; o.search_evaluations = std::getenv("EV") ? std::atoi(std::getenv("EV")) : 400;
    int evals = 0;
    for (double fr : {0.5, 0.7, 0.9}) {
      QuadraticLyapunov t = BuildLyapunov(A, fr * 0.9999);
      double lv = 0;
      const double m = QuadraticMerit(in.gains, in.airframe, t, W, t.lambda, o, &lv);
      std::printf("fr %.2f lambda %.4g merit %.4g at %.3g\n", fr, t.lambda, m, lv);
    }
    QuadraticLyapunov q = SearchLyapunov(in.gains, in.airframe, A, W, o, &evals);
    double lev = 0;
    std::printf("evals %d merit %.4g at %.3g\n", evals, QuadraticMerit(in.gains, in.airframe, q, W, q.lambda, o, &lev), lev);
    std::printf("frac %.2f abscissa %.4g alpha %.4g residual %.3g rho %.3g lambda %.6g condN %.3g\n", frac, ab, q.alpha, q.residual, q.rho, q.lambda, q.N.norm()*q.M.norm());
    for (double s = 1e-12; s < 1e3; s *= 10) {
      RemainderBound b = BoundRemainder(in.gains, in.airframe, q, W, s, 8);
      RemainderBound b0 = BoundRemainder(in.gains, in.airframe, q, W0, s, 1);
      double smax = 0, smax0 = 0;
      std::mt19937_64 rng(1);
      std::normal_distribution<double> nd;
      std::uniform_int_distribution<int> bit(0, 1);
      for (int k = 0; k < 20000; ++k) {
        Eigen::Matrix<double, 23, 1> y;
        for (int i = 0; i < 23; ++i) y[i] = nd(rng);
        y *= std::sqrt(s) / y.norm();
        Eigen::Matrix<double, 23, 1> z = q.M * y;
        std::array<double, kExoDims> w = wc;
        std::array<double, kRateDims> rr{};
        for (int i = 0; i < kExoDims; ++i) w[i] = bit(rng) ? W.values[i].lo : W.values[i].hi;
        for (int i = 0; i < kRateDims; ++i) rr[i] = bit(rng) ? W.rates[i].lo : W.rates[i].hi;
        smax = std::max(smax, RemainderAt(in.gains, in.airframe, q, z, w, rr));
        smax0 = std::max(smax0, RemainderAt(in.gains, in.airframe, q, z, wc, rc));
      }
      std::printf("    sampled %.4g sampled(point) %.4g\n", smax, smax0);
      RemainderBound b2 = BoundRemainder(in.gains, in.airframe, q, W, s, 256);
      std::printf("  s %.1e  G %.4g G(point) %.4g G(256) %.4g (%ld) lambda sqrt(s)/2 %.4g ratio %.3g\n", s, b.G, b0.G, b2.G, (long)b2.boxes, q.lambda*std::sqrt(s)/2, 2*b.G/(q.lambda*std::sqrt(s)));
    }
  }
}

}  // namespace
}  // namespace quadtune::certify
