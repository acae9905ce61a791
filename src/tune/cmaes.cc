#include "tune/cmaes.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include <Eigen/Eigenvalues>

#include "common/errors.h"
#include "common/random.h"

namespace quadtune::tune {

double ReflectIntoUnit(double x) {
  if (!std::isfinite(x)) return 0.5;
  double y = std::fmod(std::abs(x), 2.0);
  if (y > 1.0) y = 2.0 - y;
  return y;
}

namespace {

/// Strategy parameters of Table 1 for dimension n and population lambda, with the negative
/// weights of active CMA-ES (the tutorial's default): the worst candidates shrink C along
/// their directions.
struct Strategy {
  int n = 0, lambda = 0, mu = 0;
  Eigen::VectorXd w;  // w_1..w_lambda: positive part sums to 1, negative part to -alpha_min
  double mueff = 0, c_sigma = 0, d_sigma = 0, c_c = 0, c_1 = 0, c_mu = 0, chi_n = 0;

  Strategy(int n_, int lambda_) : n(n_), lambda(lambda_), mu(lambda_ / 2) {
    Eigen::VectorXd wp(lambda);
    for (int i = 0; i < lambda; ++i) wp[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);  // (49)
    const double pos = wp.head(mu).sum(), pos2 = wp.head(mu).squaredNorm();
    const double neg = wp.tail(lambda - mu).sum(), neg2 = wp.tail(lambda - mu).squaredNorm();
    mueff = pos * pos / pos2;                                                     // (8)
    const double mueff_minus = neg2 > 0.0 ? neg * neg / neg2 : 0.0;
    c_sigma = (mueff + 2.0) / (n + mueff + 5.0);                                  // (55)
    d_sigma = 1.0 + 2.0 * std::max(0.0, std::sqrt((mueff - 1.0) / (n + 1.0)) - 1.0) + c_sigma;
    c_c = (4.0 + mueff / n) / (n + 4.0 + 2.0 * mueff / n);                       // (56)
    c_1 = 2.0 / ((n + 1.3) * (n + 1.3) + mueff);                                  // (57)
    c_mu = std::min(1.0 - c_1 - 1e-8,                                             // (58)
                    2.0 * (mueff - 2.0 + 1.0 / mueff) / ((n + 2.0) * (n + 2.0) + mueff));
    // (50)-(53): the negative weights scaled by the smallest of three bounds.
    const double alpha_min = std::min({1.0 + c_1 / c_mu, 1.0 + 2.0 * mueff_minus / (mueff + 2.0),
                                       (1.0 - c_1 - c_mu) / (n * c_mu)});
    w.resize(lambda);
    for (int i = 0; i < lambda; ++i) {
      w[i] = wp[i] >= 0.0 ? wp[i] / pos : (neg != 0.0 ? alpha_min * wp[i] / std::abs(neg) : 0.0);
    }
    chi_n = std::sqrt(static_cast<double>(n)) * (1.0 - 1.0 / (4.0 * n) + 1.0 / (21.0 * n * n));
  }
};

}  // namespace

CmaesResult RunCmaes(const Eigen::VectorXd& u0, int budget, const CmaesOptions& options,
                     const BatchFn& evaluate, const std::function<bool()>& stopped) {
  const int n = static_cast<int>(u0.size());
  QUADTUNE_DEMAND(n > 0 && budget >= 0 && options.sigma0 > 0.0);
  CmaesResult result;
  int lambda = options.lambda0 > 0 ? options.lambda0
                                   : 4 + static_cast<int>(std::floor(3.0 * std::log(static_cast<double>(n))));
  lambda = std::max(lambda, 2);
  Eigen::VectorXd mean = u0.unaryExpr([](double v) { return ReflectIntoUnit(v); });
  for (int run = 0;; ++run) {
    const Strategy s(n, lambda);
    const std::uint64_t run_seed = SplitSeed(options.seed, static_cast<std::uint64_t>(run));
    std::uint64_t draw = 0;
    double sigma = options.sigma0;
    Eigen::MatrixXd C = Eigen::MatrixXd::Identity(n, n), B = C;
    Eigen::VectorXd D = Eigen::VectorXd::Ones(n);
    Eigen::VectorXd p_sigma = Eigen::VectorXd::Zero(n), p_c = Eigen::VectorXd::Zero(n);
    Evaluation run_best;
    bool have_best = false;
    int since_improvement = 0;
    const int stagnation = 10 + static_cast<int>(std::ceil(30.0 * n / lambda));
    for (int g = 0;; ++g) {
      if (stopped && stopped()) {
        result.termination = "FORCED_STOP";
        return result;
      }
      const int left = budget - result.evaluations;
      if (left <= 0) {
        result.termination = "MAXEVAL_REACHED";
        return result;
      }
      // (38)-(40): y_k = B D z_k, x_k = m + sigma y_k; reflected into the box.
      const int count = std::min(lambda, left);
      std::vector<Eigen::VectorXd> x(static_cast<std::size_t>(count));
      std::vector<Eigen::VectorXd> y(static_cast<std::size_t>(count));
      for (int k = 0; k < count; ++k) {
        Eigen::VectorXd z(n);
        for (int i = 0; i < n; ++i) z[i] = StandardNormalAt(run_seed, draw++);
        Eigen::VectorXd xk = mean + sigma * (B * D.cwiseProduct(z));
        xk = xk.unaryExpr([](double v) { return ReflectIntoUnit(v); });
        y[static_cast<std::size_t>(k)] = (xk - mean) / sigma;  // the repaired step
        x[static_cast<std::size_t>(k)] = std::move(xk);
      }
      const std::vector<Evaluation> f = evaluate(x);
      QUADTUNE_DEMAND(static_cast<int>(f.size()) == count);
      result.evaluations += count;
      ++result.generations;
      if (count < lambda) continue;  // truncated last generation: evaluated, not used
      // Rank: stable sort by Better() so ties keep sample order (deterministic).
      std::vector<int> order(static_cast<std::size_t>(lambda));
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return Better(f[static_cast<std::size_t>(a)], f[static_cast<std::size_t>(b)]);
      });
      const Evaluation& gen_best = f[static_cast<std::size_t>(order[0])];
      if (!have_best || Better(gen_best, run_best)) {
        run_best = gen_best;
        have_best = true;
        since_improvement = 0;
      } else {
        ++since_improvement;
      }
      // (41)-(42): <y>_w and the new mean (c_m = 1).
      Eigen::VectorXd y_w = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < s.mu; ++i) y_w += s.w[i] * y[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
      mean += sigma * y_w;
      mean = mean.unaryExpr([](double v) { return std::clamp(v, 0.0, 1.0); });
      // (43): cumulation for sigma, with C^{-1/2} = B D^{-1} B^T.
      const Eigen::VectorXd c_inv_half_y = B * (B.transpose() * y_w).cwiseQuotient(D);
      p_sigma = (1.0 - s.c_sigma) * p_sigma + std::sqrt(s.c_sigma * (2.0 - s.c_sigma) * s.mueff) * c_inv_half_y;
      // (45): h_sigma stalls p_c while ||p_sigma|| is large.
      const double ps_norm = p_sigma.norm();
      const bool h_sigma = ps_norm / std::sqrt(1.0 - std::pow(1.0 - s.c_sigma, 2.0 * (g + 1))) <
                           (1.4 + 2.0 / (n + 1.0)) * s.chi_n;
      p_c = (1.0 - s.c_c) * p_c + (h_sigma ? std::sqrt(s.c_c * (2.0 - s.c_c) * s.mueff) : 0.0) * y_w;
      // (46)-(47): rank-one and rank-mu update; a negative weight is rescaled by
      // n / ||C^{-1/2} y_i||^2 so that the update stays positive definite.
      const double delta_h = (h_sigma ? 0.0 : 1.0) * s.c_c * (2.0 - s.c_c);
      Eigen::MatrixXd rank_mu = Eigen::MatrixXd::Zero(n, n);
      for (int i = 0; i < lambda; ++i) {
        const Eigen::VectorXd& yi = y[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
        double wi = s.w[i];
        if (wi < 0.0) wi *= n / std::max(1e-300, (B * (B.transpose() * yi).cwiseQuotient(D)).squaredNorm());
        rank_mu += wi * yi * yi.transpose();
      }
      C = (1.0 + s.c_1 * delta_h - s.c_1 - s.c_mu * s.w.sum()) * C + s.c_1 * p_c * p_c.transpose() +
          s.c_mu * rank_mu;
      C = 0.5 * (C + C.transpose());
      // (44): step size; capped so that one standard deviation never exceeds the box.
      sigma *= std::exp((s.c_sigma / s.d_sigma) * (ps_norm / s.chi_n - 1.0));
      const double max_sd = std::sqrt(C.diagonal().maxCoeff());
      if (sigma * max_sd > 1.0) sigma = 1.0 / max_sd;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(C);
      const bool broken = eig.info() != Eigen::Success || !(eig.eigenvalues().minCoeff() > 0.0);
      if (!broken) {
        B = eig.eigenvectors();
        D = eig.eigenvalues().cwiseSqrt();
      }
      // Restart criteria: step below tol_x, no progress for 10 + 30 n / lambda generations,
      // an ill-conditioned C (> 1e14, the tutorial's ConditionCov), or a broken factorisation.
      const bool small = sigma * max_sd < options.tol_x;
      const bool ill = !broken && D.maxCoeff() > 1e7 * D.minCoeff();
      if (broken || small || ill || since_improvement > stagnation) break;
    }
    // IPOP: double the population, draw a new mean in the box.
    ++result.restarts;
    lambda *= 2;
    const std::uint64_t mean_seed = SplitSeed(options.seed, 0x5EED0000ull + static_cast<std::uint64_t>(run));
    for (int i = 0; i < n; ++i) mean[i] = UniformOpen(SplitSeed(mean_seed, static_cast<std::uint64_t>(i)));
  }
}

}  // namespace quadtune::tune
