#include "certify/quadratic.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <complex>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "certify/affine.h"
#include "certify/dual.h"
#include "certify/flow.h"
#include "certify/interval.h"
#include "certify/suprema.h"

namespace quadtune::certify {

static_assert(kQuadStates == kErrorStates);

namespace {

constexpr int kBoxDims = kExoDims + kRateDims;  // 25 box symbols
constexpr int kSymbols = kQuadStates + kBoxDims;  // 48
using Aff = Affine<kSymbols, kQuadStates>;
using ZVec = Eigen::Matrix<double, kQuadStates, 1>;
constexpr double kU = 0x1p-53;

[[maybe_unused]] std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

/// A region point from z (e_p first) and the 19 exogenous values (enclosure.cc's order).
template <typename T, typename Z, typename W>
RegionPointT<T> PointOf(const Z& z, const W& w) {
  RegionPointT<T> p;
  for (int i = 0; i < 3; ++i) p.e_p[i] = z[i];
  for (int i = 0; i < kPointErrorDims; ++i) p.c[static_cast<std::size_t>(i)] = z[3 + i];
  for (int i = 0; i < 3; ++i) {
    p.r.p[i] = T(0.0);
    p.r.v[i] = w[i];
    p.r.a[i] = w[3 + i];
    p.r.j[i] = w[6 + i];
    p.d[i] = w[13 + i];
    p.tau_d[i] = w[16 + i];
  }
  p.r.psi = w[9];
  p.r.psi_dot = w[10];
  p.r.psi_ddot = w[11];
  p.r.psi_dddot = w[12];
  return p;
}

/// sqrt(sum x_i^2) rounded up, from magnitudes.
double NormUp(const double* x, int n) {
  Interval s(0.0);
  for (int i = 0; i < n; ++i) s = s + Square(Interval(std::abs(x[i])));
  return RoundUp(std::sqrt(s.hi));
}

/// Interval product of two point matrices (every entry an enclosure of the exact sum).
using IMat = Eigen::Matrix<Interval, Eigen::Dynamic, Eigen::Dynamic>;
IMat Product(const IMat& X, const IMat& Y) {
  IMat R(X.rows(), Y.cols());
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    for (Eigen::Index j = 0; j < Y.cols(); ++j) {
      Interval s(0.0);
      for (Eigen::Index k = 0; k < X.cols(); ++k) s = s + X(i, k) * Y(k, j);
      R(i, j) = s;
    }
  }
  return R;
}
IMat Point(const Eigen::MatrixXd& X) { return X.cast<Interval>(); }

/// Upper bound of the Frobenius norm of every matrix in X.
double FrobeniusUp(const IMat& X) {
  Interval s(0.0);
  for (Eigen::Index i = 0; i < X.rows(); ++i)
    for (Eigen::Index j = 0; j < X.cols(); ++j) s = s + Square(Interval(X(i, j).Mag()));
  return RoundUp(std::sqrt(s.hi));
}

/// Gershgorin: every symmetric matrix in X is positive definite (all discs in (0, inf)).
bool DiagonallyDominantPositive(const IMat& X) {
  for (Eigen::Index i = 0; i < X.rows(); ++i) {
    Interval off(0.0);
    for (Eigen::Index j = 0; j < X.cols(); ++j) {
      if (j != i) off = off + Interval(X(i, j).Mag());
    }
    if (!(X(i, i).lo > off.hi)) return false;
  }
  return true;
}

}  // namespace

std::vector<ValidationError> QuadraticOptions::Validate(const std::string& prefix) const {
  std::vector<ValidationError> e;
  auto bad = [&](const char* key, const std::string& msg) {
    e.push_back({.key_path = prefix + key, .message = msg});
  };
  if (!(decay_fraction > 0.0 && decay_fraction < 1.0)) bad("decay_fraction", "expected in (0, 1)");
  if (!(level_min > 0.0 && level_max > level_min && std::isfinite(level_max))) {
    bad("levels", "expected 0 < level_min < level_max < inf");
  }
  if (level_grid < 2) bad("level_grid", "expected >= 2");
  if (level_refine < 0) bad("level_refine", "expected >= 0");
  if (!(kappa > 1.0 && std::isfinite(kappa))) bad("kappa", "expected > 1");
  if (max_shells < 1) bad("max_shells", "expected >= 1");
  if (max_boxes < 1) bad("max_boxes", "expected >= 1");
  return e;
}

Eigen::MatrixXd LinearisedErrorDynamics(const control::DobDscGains& gains,
                                        const model::Airframe& airframe,
                                        const std::array<double, kExoDims>& w,
                                        const std::array<double, kRateDims>& w_rates) {
  using D = Dual<double, 1>;
  Eigen::MatrixXd A(kQuadStates, kQuadStates);
  std::array<D, kExoDims> wd;
  for (int i = 0; i < kExoDims; ++i) wd[static_cast<std::size_t>(i)] = D(w[static_cast<std::size_t>(i)]);
  const Vec3T<D> d_dot{D(w_rates[0]), D(w_rates[1]), D(w_rates[2])};
  const Vec3T<D> tau_dot{D(w_rates[3]), D(w_rates[4]), D(w_rates[5])};
  for (int j = 0; j < kQuadStates; ++j) {
    std::array<D, kQuadStates> z;
    for (int i = 0; i < kQuadStates; ++i) z[static_cast<std::size_t>(i)] = D(0.0);
    z[static_cast<std::size_t>(j)] = D::Variable(0.0, 0);
    const ErrorStateT<D> f =
        ErrorRatesAtT<D>(gains, airframe, PointOf<D>(z, wd), d_dot, tau_dot);
    for (int i = 0; i < kQuadStates; ++i) A(i, j) = f[i].v[0];
  }
  return A;
}

Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q) {
  // Bartels-Stewart on the complex Schur form A = U T U*: with X = U* P U and C = -U* Q U,
  // A'P + PA = -Q becomes T* X + X T = C. Column j of X T is sum_{k<=j} X_k T_kj, so
  //   (T* + T_jj I) X_j = C_j - sum_{k<j} X_k T_kj,
  // a lower-triangular solve per column (T* + T_jj I is nonsingular when A is Hurwitz:
  // conj(lambda_i) + lambda_j != 0). O(n^3) instead of the O(n^6) Kronecker form.
  using CMat = Eigen::MatrixXcd;
  const Eigen::Index n = A.rows();
  const Eigen::ComplexSchur<Eigen::MatrixXd> schur(A);
  if (schur.info() != Eigen::Success) {
    return Eigen::MatrixXd::Constant(n, n, std::numeric_limits<double>::quiet_NaN());
  }
  const CMat& U = schur.matrixU();
  const CMat& T = schur.matrixT();
  const CMat C = -(U.adjoint() * Q.cast<std::complex<double>>() * U);
  const CMat Tstar = T.adjoint();
  CMat X = CMat::Zero(n, n);
  for (Eigen::Index j = 0; j < n; ++j) {
    Eigen::VectorXcd rhs = C.col(j);
    for (Eigen::Index k = 0; k < j; ++k) rhs -= X.col(k) * T(k, j);
    CMat L = Tstar;
    L.diagonal().array() += T(j, j);
    X.col(j) = L.triangularView<Eigen::Lower>().solve(rhs);
  }
  const Eigen::MatrixXd P = (U * X * U.adjoint()).real();
  return (P + P.transpose()) / 2.0;
}

double ProvedLambdaMax(const Eigen::MatrixXd& lo, const Eigen::MatrixXd& hi) {
  const Eigen::Index n = lo.rows();
  Eigen::MatrixXd mid(n, n);
  IMat rad(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!(lo(i, j) <= hi(i, j)) || !std::isfinite(lo(i, j)) || !std::isfinite(hi(i, j))) {
        return kInf;
      }
      mid(i, j) = lo(i, j) + (hi(i, j) - lo(i, j)) / 2.0;
      rad(i, j) = Interval(std::max(RoundUp(hi(i, j) - mid(i, j)), RoundUp(mid(i, j) - lo(i, j))));
    }
  }
  // Symmetrise the midpoint (the set is symmetric; the difference goes to the radius).
  const Eigen::MatrixXd S = (mid + mid.transpose()) / 2.0;
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      rad(i, j) = Interval(RoundUp(rad(i, j).hi + RoundUp(std::abs(S(i, j) - mid(i, j)) * (1 + 4 * kU))));
  // lambda_max(H) <= lambda_max(S) + |H - S|_2 <= lambda_max(S) + |rad|_F.
  const double rad_norm = FrobeniusUp(rad);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  if (es.info() != Eigen::Success) return kInf;
  const IMat Q = Point(es.eigenvectors());
  const IMat QT = Q.transpose();
  // Q nonsingular: Q'Q diagonally dominant with a positive diagonal.
  if (!DiagonallyDominantPositive(Product(QT, Q))) return kInf;
  const double top = es.eigenvalues().maxCoeff();
  const double scale = std::max(es.eigenvalues().cwiseAbs().maxCoeff(), 1e-300);
  for (double tau = 1e-12; tau <= 1e-1; tau *= 10.0) {
    const double theta = RoundUp(top + tau * scale);
    IMat T(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j < n; ++j) T(i, j) = (i == j ? Interval(theta) : Interval(0.0)) - Interval(S(i, j));
    // Q' T Q positive definite and Q nonsingular => T positive definite => lambda_max(S) < theta.
    if (DiagonallyDominantPositive(Product(QT, Product(T, Q)))) return RoundUp(theta + rad_norm);
  }
  return kInf;
}

void ProveLinearPart(QuadraticLyapunov* q) {
  q->rho = kInf;
  q->lambda = 0.0;
  const Eigen::Index n = q->A.rows();
  if (q->N.rows() != n || q->M.rows() != n || q->N.cols() != n || q->M.cols() != n) return;
  if (!q->A.allFinite() || !q->N.allFinite() || !q->M.allFinite()) return;
  const IMat N = Point(q->N), M = Point(q->M), A = Point(q->A);
  // Delta = I - N M; N^-1 = M (I - Delta)^-1, so |N^-1 - M| <= |M| delta / (1 - delta).
  IMat Delta = -Product(N, M);
  for (Eigen::Index i = 0; i < n; ++i) Delta(i, i) = Delta(i, i) + Interval(1.0);
  const double delta = FrobeniusUp(Delta);
  if (!(delta < 0.5)) return;
  const Interval factor = Interval(delta) / (Interval(1.0) - Interval(delta));
  q->rho = (Interval(FrobeniusUp(M)) * factor).hi;
  // C = N A N^-1 = B (I - Delta)^-1 = B + B Delta (I - Delta)^-1 with B = N A M:
  // y'Cy <= y' sym(B) y + |B| delta/(1 - delta) |y|^2.
  const IMat B = Product(Product(N, A), M);
  const double eta = (Interval(FrobeniusUp(B)) * factor).hi;
  Eigen::MatrixXd lo(n, n), hi(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) {
      const Interval h = (B(i, j) + B(j, i)) / Interval(2.0);
      lo(i, j) = h.lo;
      hi(i, j) = h.hi;
    }
  }
  const double theta = ProvedLambdaMax(lo, hi);
  if (!std::isfinite(theta)) return;
  // V = |y|^2, V'_lin = 2 y'Cy <= 2 (theta + eta) V: lambda = -2 (theta + eta), rounded down.
  const double up = (Interval(theta) + Interval(eta)).hi;
  q->lambda = RoundDown(-2.0 * up);
}

namespace {

/// N and M for A, alpha and Q = diag(q) (no proof).
QuadraticLyapunov Factor(const Eigen::MatrixXd& A, double alpha, const Eigen::VectorXd& qdiag,
                         double abscissa) {
  QuadraticLyapunov q;
  q.A = A;
  q.alpha = alpha;
  q.spectral_abscissa = abscissa;
  const Eigen::Index n = A.rows();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd Q = qdiag.asDiagonal();
  const Eigen::MatrixXd Ab = A + alpha * I;
  const Eigen::MatrixXd P = SolveLyapunov(Ab, Q);
  const Eigen::LLT<Eigen::MatrixXd> llt(P);
  q.N = Eigen::MatrixXd::Zero(n, n);
  q.M = Eigen::MatrixXd::Zero(n, n);
  q.rho = kInf;
  if (llt.info() != Eigen::Success || !P.allFinite()) return q;
  q.N = llt.matrixU();
  q.M = q.N.triangularView<Eigen::Upper>().solve(I);
  const Eigen::MatrixXd Pn = q.N.transpose() * q.N;
  q.residual = (Ab.transpose() * Pn + Pn * Ab + Q).norm() / Q.norm();
  return q;
}

double Abscissa(const Eigen::MatrixXd& A) {
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.info() == Eigen::Success ? es.eigenvalues().real().maxCoeff() : kInf;
}

}  // namespace

QuadraticLyapunov BuildLyapunov(const Eigen::MatrixXd& A, double alpha) {
  QuadraticLyapunov q =
      Factor(A, alpha, Eigen::VectorXd::Ones(A.rows()), Abscissa(A));
  ProveLinearPart(&q);
  return q;
}

namespace {

struct Leaf {
  std::array<Interval, kBoxDims> box;
  double G = kInf;
  std::array<double, kBoxDims> contribution{};
  bool zeta_may_vanish = false;
};

/// (Q3) on one box of W times the whole level set.
void EvaluateLeaf(const control::DobDscGains& gains, const model::Airframe& airframe,
                  const QuadraticLyapunov& q, double r, Leaf* leaf) {
  std::array<Aff, kQuadStates> z;
  const double rr = RoundUp(q.rho * r);
  for (int i = 0; i < kQuadStates; ++i) {
    Aff x(0.0);
    double mag = 0.0;
    for (int j = 0; j < kQuadStates; ++j) {
      const double a = r * q.M(i, j);
      x.a[static_cast<std::size_t>(j)] = a;
      mag += std::abs(a);
    }
    // z = N^-1 y, |y| <= r: M y with coefficients rounded once each, plus |(N^-1 - M) y| <= rho r.
    x.e = Aff::Raise(Aff::Raise(mag) * kU + rr + 0x1p-1022);
    z[static_cast<std::size_t>(i)] = x;
  }
  std::array<Aff, kBoxDims> w;
  for (int k = 0; k < kBoxDims; ++k) {
    const Interval& b = leaf->box[static_cast<std::size_t>(k)];
    Aff x(b.lo);
    if (b.hi > b.lo) {
      const double m = b.Mid();
      x.c = m;
      x.a[static_cast<std::size_t>(kQuadStates + k)] = std::max(RoundUp(b.hi - m), RoundUp(m - b.lo));
    }
    w[static_cast<std::size_t>(k)] = x;
  }
  const Vec3T<Aff> d_dot(w[kExoDims + 0], w[kExoDims + 1], w[kExoDims + 2]);
  const Vec3T<Aff> tau_dot(w[kExoDims + 3], w[kExoDims + 4], w[kExoDims + 5]);
  Aff eps1;
  const ErrorStateT<Aff> f =
      ErrorRatesAtT<Aff>(gains, airframe, PointOf<Aff>(z, w), d_dot, tau_dot, &eps1);
  leaf->contribution.fill(0.0);
  const Interval e1 = eps1.Range();
  leaf->zeta_may_vanish = !e1.IsValid() || e1.ContainsZero();
  leaf->G = kInf;
  if (leaf->zeta_may_vanish) {
    for (int k = 0; k < kBoxDims; ++k)
      leaf->contribution[static_cast<std::size_t>(k)] = leaf->box[static_cast<std::size_t>(k)].Width();
    return;
  }
  // g = f - A z (Q1), h = N g.
  std::array<Aff, kQuadStates> g;
  for (int i = 0; i < kQuadStates; ++i) {
    Aff Az(0.0);
    for (int j = 0; j < kQuadStates; ++j) {
      if (q.A(i, j) != 0.0) Az += z[static_cast<std::size_t>(j)] * q.A(i, j);
    }
    g[static_cast<std::size_t>(i)] = f[i] - Az;
  }
  double centre[kQuadStates], box[kQuadStates], err[kQuadStates];
  Interval ball_sq(0.0);
  for (int i = 0; i < kQuadStates; ++i) {
    Aff h(0.0);
    for (int j = 0; j < kQuadStates; ++j) {  // every entry: N need not be triangular
      if (q.N(i, j) != 0.0) h += g[static_cast<std::size_t>(j)] * q.N(i, j);
    }
    if (!h.IsValid()) return;
    centre[i] = h.c;
    box[i] = h.BoxPart();
    err[i] = h.e;
    for (int j = 0; j < kQuadStates; ++j) ball_sq = ball_sq + Square(Interval(std::abs(h.a[static_cast<std::size_t>(j)])));
    for (int k = 0; k < kBoxDims; ++k)
      leaf->contribution[static_cast<std::size_t>(k)] += std::abs(h.a[static_cast<std::size_t>(kQuadStates + k)]);
  }
  // |c + H eps + box + e u| <= |c| + |H|_F + |box rows| + |e| over the ball and the box.
  const double G = (Interval(NormUp(centre, kQuadStates)) + Interval(RoundUp(std::sqrt(ball_sq.hi))) +
                    Interval(NormUp(box, kQuadStates)) + Interval(NormUp(err, kQuadStates))).hi;
  leaf->G = std::isfinite(G) ? G : kInf;
}

}  // namespace

RemainderBound BoundRemainder(const control::DobDscGains& gains, const model::Airframe& airframe,
                              const QuadraticLyapunov& lyap, const ExogenousBox& W, double s,
                              int max_boxes, double enough) {
  RemainderBound out;
  const double r = RoundUp(std::sqrt(RoundUp(s)));
  Leaf root;
  for (int k = 0; k < kExoDims; ++k)
    root.box[static_cast<std::size_t>(k)] = Interval(W.values[static_cast<std::size_t>(k)].lo, W.values[static_cast<std::size_t>(k)].hi);
  for (int k = 0; k < kRateDims; ++k)
    root.box[static_cast<std::size_t>(kExoDims + k)] = Interval(W.rates[static_cast<std::size_t>(k)].lo, W.rates[static_cast<std::size_t>(k)].hi);
  for (const Interval& b : root.box) {
    if (!b.IsValid() || !std::isfinite(b.lo) || !std::isfinite(b.hi)) {
      out.G = kInf;
      return out;
    }
  }
  EvaluateLeaf(gains, airframe, lyap, r, &root);
  out.boxes = 1;
  std::vector<Leaf> leaves{root};
  while (out.boxes + 2 <= max_boxes) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < leaves.size(); ++i)
      if (leaves[i].G > leaves[worst].G) worst = i;
    if (leaves[worst].G <= enough) break;
    const Leaf parent = leaves[worst];
    int dim = -1;
    double best = 0.0;
    for (int k = 0; k < kBoxDims; ++k) {
      const auto u = static_cast<std::size_t>(k);
      if (parent.box[u].Width() > 0.0 && parent.contribution[u] > best) {
        best = parent.contribution[u];
        dim = k;
      }
    }
    if (dim < 0) break;
    leaves.erase(leaves.begin() + static_cast<std::ptrdiff_t>(worst));
    const auto u = static_cast<std::size_t>(dim);
    const double m = parent.box[u].Mid();
    for (int side = 0; side < 2; ++side) {
      Leaf child;
      child.box = parent.box;
      child.box[u] = side == 0 ? Interval(parent.box[u].lo, m) : Interval(m, parent.box[u].hi);
      EvaluateLeaf(gains, airframe, lyap, r, &child);
      child.G = std::min(child.G, parent.G);  // the child lies in the parent
      ++out.boxes;
      leaves.push_back(child);
    }
  }
  out.G = 0.0;
  for (const Leaf& l : leaves) {
    out.G = std::max(out.G, l.G);
    out.zeta_may_vanish = out.zeta_may_vanish || (l.zeta_may_vanish && !std::isfinite(l.G));
  }
  return out;
}

double RemainderAt(const control::DobDscGains& gains, const model::Airframe& airframe,
                   const QuadraticLyapunov& lyap, const Eigen::Matrix<double, kQuadStates, 1>& z,
                   const std::array<double, kExoDims>& w,
                   const std::array<double, kRateDims>& w_rates) {
  const Eigen::Vector3d d_dot(w_rates[0], w_rates[1], w_rates[2]);
  const Eigen::Vector3d tau_dot(w_rates[3], w_rates[4], w_rates[5]);
  const ErrorStateT<double> f = ErrorRatesAtT<double>(gains, airframe, PointOf<double>(z, w), d_dot, tau_dot);
  const ZVec g = f - lyap.A * z;
  return (lyap.N * g).norm();
}

Eigen::Matrix<double, kQuadStates, 1> ErrorStateOf(const control::DobDscGains& gains,
                                                   const model::Airframe& airframe,
                                                   const LoopState& x,
                                                   const scenario::ReferenceSample& r,
                                                   const Eigen::Vector3d& d,
                                                   const Eigen::Vector3d& tau_d) {
  const ErrorCoordinates c = ErrorsOf(gains, airframe, x, r, d, tau_d);
  ZVec z;
  z.segment<3>(0) = c.e_p;
  z.segment<kErrorDims>(3) = c.Packed();
  return z;
}

namespace {

/// The group of each error state for the weights of Q: e_p, e_1, e_2, e_3, w_1, w_2, dtilde,
/// tautilde.
int GroupOf(int i) {
  if (i < 12) return i / 3;
  if (i < 14) return 4;
  return 5 + (i - 14) / 3;
}

/// -2 lambda_max(sym(N A M)): the floating estimate of lambda (the search's; BuildLyapunov and
/// ProveLinearPart prove it).
double LambdaEstimate(const QuadraticLyapunov& q) {
  const Eigen::MatrixXd B = q.N * q.A * q.M;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es((B + B.transpose()) / 2.0,
                                                          Eigen::EigenvaluesOnly);
  return es.info() == Eigen::Success ? -2.0 * es.eigenvalues().maxCoeff() : 0.0;
}

}  // namespace

double ShellDescent(const std::vector<double>& levels, const std::vector<double>& G, double lambda,
                    double kappa, double c, int max_shells) {
  // G at s is at most G at the next grid level at or above s (G grows with s).
  auto G_at = [&](double v) {
    for (std::size_t k = 0; k < levels.size(); ++k)
      if (levels[k] >= v) return G[k];
    return kInf;
  };
  double level = c;
  for (int j = 0; j < max_shells; ++j) {
    const double g = G_at(level);
    const double next = std::max(kappa * kappa * std::pow(2.0 * g / lambda, 2.0), level * 1e-6);
    if (!(next < level * 0.99)) break;
    level = next;
  }
  return level;
}

namespace {
/// QuadraticMerit is below this exactly when it proves a level (it is then log(bound) - 1000,
/// and a bound on |e_p| is far above e^-500 m; unproved merits are >= 1).
constexpr double kProvedMerit = -500.0;
}  // namespace

double QuadraticMerit(const control::DobDscGains& gains, const model::Airframe& airframe,
                      const QuadraticLyapunov& q, const ExogenousBox& W, double lambda,
                      const QuadraticOptions& o, double V0, double* level) {
  if (!(lambda > 0.0)) return kInf;
  const int n = o.level_grid;
  std::vector<double> levels, G;
  double best_ratio = kInf, top = -1.0;
  std::vector<double> grid;
  for (int k = 0; k < n; ++k) {
    const double s =
        o.level_min * std::pow(o.level_max / o.level_min, static_cast<double>(k) / (n - 1));
    if (V0 > 0.0 && s > V0 && (grid.empty() || grid.back() < V0)) grid.push_back(V0);
    grid.push_back(s);
  }
  for (const double s : grid) {
    const RemainderBound b = BoundRemainder(gains, airframe, q, W, s, 1);
    if (!std::isfinite(b.G)) break;  // G grows with s: the larger levels are unbounded too
    levels.push_back(s);
    G.push_back(b.G);
    if (s < V0) continue;
    const double ratio = 2.0 * b.G / (lambda * std::sqrt(s));
    best_ratio = std::min(best_ratio, ratio);
    if (ratio < 1.0) top = s;
  }
  if (!(top > 0.0)) {
    return 1.0 + (std::isfinite(best_ratio) ? best_ratio : 1e300);  // >= 1: nothing proved yet
  }
  if (level != nullptr) *level = top;
  // Proved somewhere: minimise the ultimate bound on |e_p|_inf (below every unproved merit).
  const double ult = ShellDescent(levels, G, lambda, o.kappa, top, o.max_shells);
  double row = 0.0;
  for (int i = 0; i < 3; ++i) row = std::max(row, q.M.row(i).norm());
  return std::log(std::sqrt(ult) * row) - 1e3;
}

QuadraticLyapunov SearchLyapunov(const control::DobDscGains& gains, const model::Airframe& airframe,
                                 const Eigen::MatrixXd& A, const ExogenousBox& W,
                                 const std::vector<Eigen::Matrix<double, kQuadStates, 1>>& starts,
                                 const QuadraticOptions& o, int* evaluations) {
  const double abscissa = Abscissa(A);
  const int groups = o.search_per_state ? kQuadStates : 8;
  // x = (log weights, logit of the decay fraction).
  Eigen::VectorXd x = Eigen::VectorXd::Zero(groups + 1);
  x[groups] = std::log(o.decay_fraction / (1.0 - o.decay_fraction));
  auto build = [&](const Eigen::VectorXd& v) {
    Eigen::VectorXd qd(kQuadStates);
    for (int i = 0; i < kQuadStates; ++i) qd[i] = std::exp(v[o.search_per_state ? i : GroupOf(i)]);
    const double frac = 1.0 / (1.0 + std::exp(-v[groups]));
    return Factor(A, -frac * abscissa, qd, abscissa);
  };
  int used = 0;
  auto merit = [&](const Eigen::VectorXd& v) {
    ++used;
    QuadraticLyapunov q = build(v);
    if (!q.N.allFinite() || q.N.isZero()) return kInf;
    q.rho = 0.0;  // an estimate for the search; the result is proved below
    double V0 = 0.0;
    for (const auto& z : starts) V0 = std::max(V0, (q.N * z).squaredNorm());
    return QuadraticMerit(gains, airframe, q, W, LambdaEstimate(q), o, V0, nullptr);
  };
  double fx = merit(x);
  // Proved (stop_when_proved): the search ends at the first proving candidate.
  bool done = o.stop_when_proved && fx < kProvedMerit;
  double step = 1.0;
  while (!done && step >= 0.125 && used < o.search_evaluations) {
    bool improved = false;
    for (int j = 0; j <= groups && used < o.search_evaluations && !done; ++j) {
      for (double sign : {1.0, -1.0}) {
        Eigen::VectorXd y = x;
        y[j] += sign * step;
        const double fy = merit(y);
        if (fy < fx) {
          x = y;
          fx = fy;
          improved = true;
          done = o.stop_when_proved && fx < kProvedMerit;
          break;
        }
      }
    }
    if (!improved) step /= 2.0;
  }
  if (evaluations != nullptr) *evaluations = used;
  QuadraticLyapunov q = build(x);
  ProveLinearPart(&q);
  return q;
}

}  // namespace quadtune::certify
