#include "certify/enclosure.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "certify/affine.h"
#include "certify/dual.h"
#include "certify/flow.h"
#include "certify/interval.h"

namespace quadtune::certify {

namespace {

constexpr int kBall = kPointErrorDims;       // 20
constexpr int kDims = kBall + 3 + kExoDims;  // 42
constexpr int kQ = 4;                        // beta_1, beta_2, psi_max, y_max
constexpr double kInfinity = std::numeric_limits<double>::infinity();

template <typename T>
RegionPointT<T> PointFrom(const std::array<T, kDims>& u) {
  RegionPointT<T> p;
  for (int i = 0; i < kBall; ++i) p.c[static_cast<std::size_t>(i)] = u[static_cast<std::size_t>(i)];
  for (int i = 0; i < 3; ++i) p.e_p[i] = u[static_cast<std::size_t>(kBall + i)];
  auto exo = [&](int k) { return u[static_cast<std::size_t>(kBall + 3 + k)]; };
  for (int i = 0; i < 3; ++i) {
    p.r.p[i] = T(0.0);
    p.r.v[i] = exo(i);
    p.r.a[i] = exo(3 + i);
    p.r.j[i] = exo(6 + i);
    p.d[i] = exo(13 + i);
    p.tau_d[i] = exo(16 + i);
  }
  p.r.psi = exo(9);
  p.r.psi_dot = exo(10);
  p.r.psi_ddot = exo(11);
  p.r.psi_dddot = exo(12);
  return p;
}

/// Sum of squares rounded up, then its square root rounded up.
double NormUp(const double* mags, int n) {
  Interval s(0.0);
  for (int i = 0; i < n; ++i) s = s + Square(Interval(mags[i]));
  return RoundUp(std::sqrt(s.hi));
}

/// Rigorous upper bound of ||J||_2 over every matrix in the k x 20 interval matrix J (rows
/// given): ||mid||_2 (eigenvalue of mid mid^T verified by Sylvester's criterion on
/// lambda I - mid mid^T in interval arithmetic) + ||rad||_F.
double SpectralUpper(const std::vector<std::array<Interval, kBall>>& J) {
  const int k = static_cast<int>(J.size());
  Eigen::MatrixXd mid(k, kBall);
  Interval rad_sq(0.0);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < kBall; ++j) {
      const Interval& e = J[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      if (!e.IsValid() || !std::isfinite(e.lo) || !std::isfinite(e.hi)) return kInfinity;
      mid(i, j) = e.Mid();
      const double rad = std::max(RoundUp(e.hi - mid(i, j)), RoundUp(mid(i, j) - e.lo));
      rad_sq = rad_sq + Square(Interval(rad));
    }
  }
  // M = mid mid^T in intervals.
  Eigen::Matrix<Interval, Eigen::Dynamic, Eigen::Dynamic> M(k, k);
  Eigen::MatrixXd Mm(k, k);
  for (int a = 0; a < k; ++a) {
    for (int b = 0; b < k; ++b) {
      Interval s(0.0);
      for (int j = 0; j < kBall; ++j) s = s + Interval(mid(a, j)) * Interval(mid(b, j));
      M(a, b) = s;
      Mm(a, b) = s.Mid();
    }
  }
  double trace_hi = 0.0;
  for (int a = 0; a < k; ++a) trace_hi = RoundUp(trace_hi + M(a, a).hi);
  double lambda = trace_hi;  // fallback: lambda_max <= trace (M is positive semidefinite)
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Mm, Eigen::EigenvaluesOnly);
  if (es.info() == Eigen::Success) {
    const double guess = es.eigenvalues().maxCoeff() * (1.0 + 1e-9) + 1e-300 + 1e-12 * trace_hi;
    // lambda I - M positive definite <=> leading principal minors > 0 (k <= 3 here).
    Eigen::Matrix<Interval, Eigen::Dynamic, Eigen::Dynamic> A = -M;
    for (int a = 0; a < k; ++a) A(a, a) = Interval(guess) - M(a, a);
    bool pd = A(0, 0).lo > 0.0;
    if (pd && k >= 2) pd = (A(0, 0) * A(1, 1) - A(0, 1) * A(1, 0)).lo > 0.0;
    if (pd && k >= 3) {
      const Interval det = A(0, 0) * (A(1, 1) * A(2, 2) - A(1, 2) * A(2, 1)) -
                           A(0, 1) * (A(1, 0) * A(2, 2) - A(1, 2) * A(2, 0)) +
                           A(0, 2) * (A(1, 0) * A(2, 1) - A(1, 1) * A(2, 0));
      pd = det.lo > 0.0;
    }
    if (pd && k <= 3 && guess < lambda) lambda = guess;
  }
  const double mid_norm = RoundUp(std::sqrt(lambda));
  const double rad_norm = RoundUp(std::sqrt(rad_sq.hi));
  return RoundUp(mid_norm + rad_norm);
}

constexpr int kY = 3 + kExoDims;  // e_p and the exogenous values: the box part
using Aff = Affine<kDims, kBall>;
using YBox = std::array<Interval, kY>;

struct Leaf {
  YBox box;
  std::array<double, kQ> upper{};
  std::array<double, kY> contribution{};  ///< How much each box dimension widens the bounds.
  bool unbounded = false;
};

/// Evaluates the four bounds on one box of (e_p, exogenous values) times the whole ball.
class Evaluator {
 public:
  Evaluator(const control::DobDscGains& gains, const model::Airframe& airframe, double r)
      : gains_(gains), airframe_(airframe), r_(r) {}

  void SetWeights(const std::array<double, kQ>& w) { weights_ = w; }

  void Evaluate(Leaf* leaf) const {
    std::array<Aff, kDims> u;
    for (int i = 0; i < kBall; ++i) {
      Aff x(0.0);
      x.a[static_cast<std::size_t>(i)] = r_;  // c_i = r eps_i, ||eps_ball|| <= 1
      u[static_cast<std::size_t>(i)] = x;
    }
    for (int k = 0; k < kY; ++k) {
      const Interval& b = leaf->box[static_cast<std::size_t>(k)];
      Aff x(b.lo);
      if (b.hi > b.lo) {
        const double m = b.Mid();
        x.c = m;
        x.a[static_cast<std::size_t>(kBall + k)] = std::max(RoundUp(b.hi - m), RoundUp(m - b.lo));
      }
      u[static_cast<std::size_t>(kBall + k)] = x;
    }
    const RatesT<Aff> f = RatesAtT<Aff>(gains_, airframe_, PointFrom<Aff>(u));
    leaf->contribution.fill(0.0);
    const Interval eps1 = f.eps1.Range();
    leaf->unbounded = !eps1.IsValid() || eps1.ContainsZero();
    if (leaf->unbounded) {
      leaf->upper.fill(kInfinity);
      for (int k = 0; k < kY; ++k)
        leaf->contribution[static_cast<std::size_t>(k)] =
            leaf->box[static_cast<std::size_t>(k)].Width();
      return;
    }
    auto contribute = [&](const Aff& x, double weight) {
      for (int k = 0; k < kY; ++k) {
        leaf->contribution[static_cast<std::size_t>(k)] +=
            weight * std::abs(x.a[static_cast<std::size_t>(kBall + k)]);
      }
    };
    // ||c + A_ball eps + A_box eps' + e u|| <= ||c|| + ||A_ball||_2 + ||box parts|| + ||e||.
    auto vector_bound = [&](const Aff* rows, int k, double weight) {
      double centre[3], box[3], err[3];
      std::vector<std::array<Interval, kBall>> A(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) {
        if (!rows[i].IsValid()) return kInfinity;
        centre[i] = std::abs(rows[i].c);
        box[i] = rows[i].BoxPart();
        err[i] = rows[i].e;
        for (int j = 0; j < kBall; ++j) {
          A[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)] =
              Interval(rows[i].a[static_cast<std::size_t>(j)]);
        }
        contribute(rows[i], weight);
      }
      const double v = RoundUp(RoundUp(NormUp(centre, k) + SpectralUpper(A)) +
                               RoundUp(NormUp(box, k) + NormUp(err, k)));
      return std::isnan(v) ? kInfinity : v;
    };
    auto scalar_bound = [&](const Aff& x, double weight) {
      if (!x.IsValid()) return kInfinity;
      contribute(x, weight);
      return x.Range().hi;
    };
    const double w[kQ] = {
        1.0 / weights_[0], 1.0 / weights_[1], 1.0 / weights_[2], 1.0 / weights_[3]};
    const Aff r1[2] = {f.alpha1_dot[0], f.alpha1_dot[1]};
    const Aff r2[3] = {f.alpha2_dot[0], f.alpha2_dot[1], f.alpha2_dot[2]};
    leaf->upper[0] = vector_bound(r1, 2, w[0]);
    leaf->upper[1] = vector_bound(r2, 3, w[1]);
    leaf->upper[2] = scalar_bound(f.psi, w[2]);
    leaf->upper[3] = std::max(scalar_bound(f.y_phi, w[3]), scalar_bound(f.y_theta, w[3]));
  }

 private:
  const control::DobDscGains& gains_;
  const model::Airframe& airframe_;
  double r_;
  std::array<double, kQ> weights_{1.0, 1.0, 1.0, 1.0};
};

}  // namespace

bool RegionPointQuantities(const control::DobDscGains& gains,
                           const model::Airframe& airframe,
                           const double coords[20],
                           const Eigen::Vector3d& e_p,
                           const double exo[kExoDims],
                           double out[4]) {
  std::array<double, kDims> u{};
  for (int i = 0; i < kBall; ++i) u[static_cast<std::size_t>(i)] = coords[i];
  for (int i = 0; i < 3; ++i) u[static_cast<std::size_t>(kBall + i)] = e_p[i];
  for (int i = 0; i < kExoDims; ++i) u[static_cast<std::size_t>(kBall + 3 + i)] = exo[i];
  const RatesT<double> f = RatesAtT<double>(gains, airframe, PointFrom<double>(u));
  if (f.eps1 == 0.0) return false;
  out[0] = f.alpha1_dot.norm();
  out[1] = f.alpha2_dot.norm();
  out[2] = f.psi;
  out[3] = std::max(f.y_phi, f.y_theta);
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(out[i])) return false;
  }
  return true;
}

EnclosureResult EncloseSuprema(const control::DobDscGains& gains,
                               const model::Airframe& airframe,
                               const CertifiedRegion& region,
                               double lower_beta_1,
                               double lower_beta_2,
                               double lower_psi_max,
                               double lower_y_max,
                               const EnclosureOptions& options) {
  const double r = RoundUp(std::sqrt(RoundUp(2.0 * region.mu_2)));
  Evaluator eval(gains, airframe, r);
  const std::array<double, kQ> lower = {lower_beta_1, lower_beta_2, lower_psi_max, lower_y_max};
  // Contributions are weighed by the size of each quantity, so that a dimension that widens
  // beta_2 by 1% counts as much as one that widens y_max by 1%.
  std::array<double, kQ> scale{};
  for (int q = 0; q < kQ; ++q)
    scale[static_cast<std::size_t>(q)] = std::max(lower[static_cast<std::size_t>(q)], 1e-12);
  eval.SetWeights(scale);
  Leaf root;
  for (int i = 0; i < 3; ++i) {
    root.box[static_cast<std::size_t>(i)] = Interval(-region.e_p_box[i], region.e_p_box[i]);
  }
  for (int i = 0; i < kExoDims; ++i) {
    const ValueRange& v = region.exo[static_cast<std::size_t>(i)];
    root.box[static_cast<std::size_t>(3 + i)] = Interval(v.lo, v.hi);
  }
  EnclosureResult res;
  std::vector<Leaf> leaves;
  eval.Evaluate(&root);
  res.boxes = 1;
  leaves.push_back(root);
  auto gap = [&](const Leaf& l) {
    double g = 0.0;
    for (int q = 0; q < kQ; ++q) {
      const auto s = static_cast<std::size_t>(q);
      g = std::max(g, (l.upper[s] - lower[s]) / scale[s]);
    }
    return g;
  };
  while (res.boxes + 2 <= options.max_boxes) {
    std::size_t worst = 0;
    double worst_gap = -1.0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
      const double g = gap(leaves[i]);
      if (g > worst_gap) {
        worst_gap = g;
        worst = i;
      }
    }
    if (!(worst_gap > options.rel_gap)) break;
    const Leaf parent = leaves[worst];
    int dim = -1;
    double best = -1.0;
    for (int j = 0; j < kY; ++j) {
      const auto s = static_cast<std::size_t>(j);
      if (!(parent.box[s].Width() > 0.0)) continue;
      if (parent.contribution[s] > best) {
        best = parent.contribution[s];
        dim = j;
      }
    }
    if (dim < 0) break;  // nothing left to split: the bound is what it is
    leaves.erase(leaves.begin() + static_cast<std::ptrdiff_t>(worst));
    const auto sd = static_cast<std::size_t>(dim);
    const double m = parent.box[sd].Mid();
    for (int side = 0; side < 2; ++side) {
      Leaf child;
      child.box = parent.box;
      child.box[sd] = side == 0 ? Interval(parent.box[sd].lo, m) : Interval(m, parent.box[sd].hi);
      eval.Evaluate(&child);
      // The child lies in the parent: the parent's bound holds on it too.
      for (int q = 0; q < kQ; ++q) {
        const auto s = static_cast<std::size_t>(q);
        child.upper[s] = std::min(child.upper[s], parent.upper[s]);
      }
      child.unbounded = child.unbounded && !std::isfinite(parent.upper[1]);
      ++res.boxes;
      leaves.push_back(child);
    }
  }
  std::array<double, kQ> upper{};
  for (const Leaf& l : leaves) {
    for (int q = 0; q < kQ; ++q) {
      const auto s = static_cast<std::size_t>(q);
      upper[s] = std::max(upper[s], l.upper[s]);
    }
    if (l.unbounded) ++res.unbounded_boxes;
  }
  res.beta_1 = {lower[0], upper[0]};
  res.beta_2 = {lower[1], upper[1]};
  res.psi_max = {lower[2], upper[2]};
  res.y_max = {lower[3], std::max(1.0, upper[3])};
  res.converged = true;
  for (int q = 0; q < kQ; ++q) {
    const auto s = static_cast<std::size_t>(q);
    if ((upper[s] - lower[s]) / scale[s] > options.rel_gap) res.converged = false;
  }
  return res;
}

}  // namespace quadtune::certify
