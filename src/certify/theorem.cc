#include "certify/theorem.h"

#include <algorithm>
#include <cmath>

namespace quadtune::certify {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

const std::vector<std::string>& ConditionNames() {
  static const std::vector<std::string> kNames = {
      "K1_star", "K2_star", "K3", "L1_star", "L2_star", "zeta_positive_on_set",
      "Gamma1_star", "Gamma2_star", "mu0_below_mu2", "VT0_within_mu2"};
  return kNames;
}

const Condition* TheoremResult::FirstFailure() const {
  for (const Condition& c : conditions) {
    if (!c.holds) return &c;
  }
  return nullptr;
}

double ZetaLowerBound(const control::DobDscGains& k, double zeta_ref_min, double e_pz0_max,
                      double mu_2) {
  const double r = std::sqrt(2.0 * mu_2);
  const double gp3 = k.Gamma_p[2], a = k.K1[2] + gp3;
  const double R_z = std::max(e_pz0_max, r / gp3);
  return zeta_ref_min - r * std::sqrt(1.0 + a * a) - gp3 * gp3 * R_z;
}

double Mu2TiltCeiling(const control::DobDscGains& k, double zeta_ref_min, double e_pz0_max) {
  if (!(ZetaLowerBound(k, zeta_ref_min, e_pz0_max, 0.0) > 0.0)) return 0.0;
  // Decreasing in mu_2 and continuous: bisection on mu_2 (the bound is affine in r = sqrt(2 mu_2)
  // on each side of r = gp3 |e_pz(0)|, so 200 halvings reach the double nearest the root).
  double lo = 0.0, hi = 1.0;
  while (ZetaLowerBound(k, zeta_ref_min, e_pz0_max, hi) > 0.0) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 0.0; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (ZetaLowerBound(k, zeta_ref_min, e_pz0_max, mid) > 0.0 ? lo : hi) = mid;
  }
  return lo;
}

namespace {

/// Smallest entry of the diagonal (its smallest eigenvalue).
template <typename V>
double MinEntry(const V& v) {
  return v.minCoeff();
}

/// c0 contributions that do not depend on eps and the two filter rows' parts.
struct Parts {
  double fixed = 0.0;         // min of K1*, K2*, K3, L1*, L2*
  double G1 = 0.0, b1 = 0.0;  // Gamma1* = G1 - b1/eps
  double G2 = 0.0, b2 = 0.0;  // Gamma2* = G2 - b2/eps
  double c1_0 = 0.0;          // c1 - eps
};

Parts MakeParts(Mode mode, const control::DobDscGains& k, const TheoremConstants& c) {
  Parts p;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  p.fixed = std::min({MinEntry(k.K1 - half), MinEntry(k.K2 - half), MinEntry(k.K3),
                      MinEntry(k.L1 - half), MinEntry(k.L2 - half)});
  p.G1 = MinEntry(k.Gamma1.cwiseInverse()) - c.psi_max / 2.0;
  p.b1 = c.beta_1 * c.beta_1 / 2.0;
  const double y2 = mode == Mode::kStrict ? c.y_max * c.y_max : 1.0;
  p.G2 = MinEntry(k.Gamma2.cwiseInverse()) - y2 / 2.0;
  p.b2 = c.beta_2 * c.beta_2 / 2.0;
  p.c1_0 = (c.delta_d * c.delta_d + c.delta_tau * c.delta_tau + k.eps2 * k.eps2) / 2.0;
  return p;
}

double Mu0(Mode mode, const Parts& p, double eps) {
  const double c0 = std::min({p.fixed, p.G1 - p.b1 / eps, p.G2 - p.b2 / eps});
  if (!(c0 > 0.0)) return kInf;
  const double c1 = p.c1_0 + eps;
  return mode == Mode::kStrict ? c1 / (2.0 * c0) : c1 / c0;
}

}  // namespace

double Mu0OfEps(Mode mode, const control::DobDscGains& k, const TheoremConstants& c, double eps) {
  return Mu0(mode, MakeParts(mode, k, c), eps);
}

double OptimalEps(Mode mode, const control::DobDscGains& k, const TheoremConstants& c) {
  const Parts p = MakeParts(mode, k, c);
  if (!(p.fixed > 0.0 && p.G1 > 0.0 && p.G2 > 0.0) || !std::isfinite(p.b1) ||
      !std::isfinite(p.b2) || !std::isfinite(p.c1_0)) {
    return kInf;
  }
  // c0(eps) > 0 exactly for eps > eps_lo; c0 stops growing at eps_sat (when both filter rows
  // exceed the fixed part), after which mu_0 grows linearly. The minimum is in (eps_lo, eps_hi].
  const double eps_lo = std::max(p.b1 / p.G1, p.b2 / p.G2);
  double eps_hi = 0.0;
  auto sat = [&](double G, double b) { return G > p.fixed ? b / (G - p.fixed) : kInf; };
  eps_hi = std::max(sat(p.G1, p.b1), sat(p.G2, p.b2));
  // Below eps_sat, c0 < fixed; the scale of c1 bounds where the optimum can be.
  const double scale = std::max({p.c1_0, eps_lo, 1e-300});
  if (!std::isfinite(eps_hi)) eps_hi = std::max(eps_lo, scale) * 1e8;
  eps_hi = std::max(eps_hi, eps_lo * (1.0 + 1e-9));
  double lo = std::log(eps_lo > 0.0 ? eps_lo : std::min(eps_hi, scale) * 1e-12);
  double hi = std::log(std::max(eps_hi, 1e-300));
  if (eps_lo == 0.0 && eps_hi == 0.0) {
    // Suprema zero: c0 does not depend on eps, the infimum is at eps -> 0; take a tiny eps.
    return scale * 1e-12;
  }
  const double invphi = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = lo, b = hi;
  double x1 = b - invphi * (b - a), x2 = a + invphi * (b - a);
  double f1 = Mu0(mode, p, std::exp(x1)), f2 = Mu0(mode, p, std::exp(x2));
  for (int i = 0; i < 200 && b - a > 1e-14 * std::max(1.0, std::abs(a)); ++i) {
    if (f1 <= f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - invphi * (b - a);
      f1 = Mu0(mode, p, std::exp(x1));
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + invphi * (b - a);
      f2 = Mu0(mode, p, std::exp(x2));
    }
  }
  const double best = std::exp(f1 <= f2 ? x1 : x2);
  // The saturation point itself is often the optimum (kink of c0); compare with it.
  if (std::isfinite(eps_hi) && Mu0(mode, p, eps_hi) < Mu0(mode, p, best)) return eps_hi;
  return best;
}

TheoremResult EvaluateTheorem(Mode mode, const control::DobDscGains& k, const TheoremConstants& c,
                              double V_T0) {
  TheoremResult res;
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  auto matrix = [&](const std::string& name, double lambda) {
    res.conditions.push_back({name, lambda, lambda, lambda > 0.0});
  };
  matrix("K1_star", MinEntry(k.K1 - half));
  matrix("K2_star", MinEntry(k.K2 - half));
  matrix("K3", MinEntry(k.K3));
  matrix("L1_star", MinEntry(k.L1 - half));
  matrix("L2_star", MinEntry(k.L2 - half));
  res.zeta_min = ZetaLowerBound(k, c.zeta_ref_min, c.e_pz0_max, c.mu_2);
  res.conditions.push_back({"zeta_positive_on_set", kNaN, res.zeta_min, res.zeta_min > 0.0});
  const double young1 = c.beta_1 * c.beta_1 / (2.0 * c.eps);
  const double young2 = c.beta_2 * c.beta_2 / (2.0 * c.eps);
  const double y2 = mode == Mode::kStrict ? c.y_max * c.y_max : 1.0;
  matrix("Gamma1_star", MinEntry(k.Gamma1.cwiseInverse()) - young1 - c.psi_max / 2.0);
  matrix("Gamma2_star", MinEntry(k.Gamma2.cwiseInverse()) - young2 - y2 / 2.0);
  // c0 over the seven matrices (in order; the first one attaining the minimum binds).
  res.c0 = kInf;
  for (const Condition& cond : res.conditions) {
    if (std::isnan(cond.lambda_min)) continue;
    if (cond.lambda_min < res.c0) {
      res.c0 = cond.lambda_min;
      res.binding_condition = cond.name;
    }
  }
  const double terms[4] = {c.delta_d * c.delta_d / 2.0, c.delta_tau * c.delta_tau / 2.0,
                           k.eps2 * k.eps2 / 2.0, c.eps};
  static const char* const kTermNames[4] = {"delta_d^2/2", "delta_tau^2/2", "eps2^2/2", "eps"};
  res.c1 = (terms[0] + terms[1] + terms[2]) + terms[3];
  int dom = 0;
  for (int i = 1; i < 4; ++i) {
    if (terms[i] > terms[dom]) dom = i;
  }
  res.dominant_c1_term = kTermNames[dom];
  if (res.c0 > 0.0 && std::isfinite(res.c1)) {
    res.mu_0 = mode == Mode::kStrict ? res.c1 / (2.0 * res.c0) : res.c1 / res.c0;
    res.position_bound =
        mode == Mode::kStrict ? std::sqrt(2.0 * res.mu_0) / MinEntry(k.Gamma_p) : res.mu_0;
  } else {
    res.mu_0 = kInf;
    res.position_bound = kInf;
  }
  const double m_mu = std::isfinite(res.mu_0) ? c.mu_2 - res.mu_0 : -kInf;
  res.conditions.push_back({"mu0_below_mu2", kNaN, m_mu, m_mu > 0.0});
  const double m_v = c.mu_2 - V_T0;
  res.conditions.push_back({"VT0_within_mu2", kNaN, m_v, m_v >= 0.0});
  res.all_hold = true;
  for (const Condition& cond : res.conditions) res.all_hold = res.all_hold && cond.holds;
  return res;
}

}  // namespace quadtune::certify
