// The quadratic certificate (docs/quadratic-certificate.md): a second theorem for the DOB-DSC
// loop, proved with a quadratic Lyapunov function V(z) = |N z|^2 of the 23 error states
// z = (e_p, e_1, e_2, e_3, w_1, w_2, dtilde, tautilde) instead of Theorem 1's V_T:
//   (Q1) z' = f(z, w) = A z + g(z, w)   (certify/flow.h ErrorRatesAtT; A = df/dz at z = 0 and
//        the centre of the exogenous box, g the remainder);
//   (Q2) N from the Lyapunov equation (A + alpha I)' P + P (A + alpha I) = -I, P = N' N
//        (Cholesky); proved: y' N A N^-1 y <= -(lambda/2) |y|^2 (verified eigenvalue bound);
//   (Q3) G(s) >= sup |N g(z, w)| over {V <= s} x W, proved by affine arithmetic with branch and
//        bound over the exogenous box W (rounding included);
//   (Q4) V' <= -lambda V + 2 sqrt(V) G(s) on {V <= s}: if lambda sqrt(s') > 2 G(s) then V' < 0
//        on s' <= V <= s. A top level c with lambda sqrt(c) > 2 G(c) is invariant; the shells
//        c = s_0 > s_1 > ... > s_J with s_{j+1} = kappa^2 (2 G(s_j) / lambda)^2 are crossed
//        in a bounded time each, so every solution from {V <= c} enters {V <= s_J} and stays.
// From it: |e_p,i(t)| <= sqrt(s) (|M_i| + rho) on {V <= s} (M ~ N^-1, rho its proved error).
// The plant is the paper's ideal one (the controller's own model); the exogenous class is the
// box W of reference derivatives, disturbance values and their rates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "certify/lyapunov.h"
#include "certify/region.h"
#include "certify/verify.h"
#include "control/dob_dsc_controller.h"
#include "model/airframe.h"

namespace quadtune::certify {

/// z has 23 entries (flow.h kErrorStates); d' and tau_d' are 6 more exogenous dimensions.
inline constexpr int kQuadStates = 23;
inline constexpr int kRateDims = 6;

// QuadraticOptions is in certify/options.h (a tuning goal carries it).

/// The Lyapunov function and what is proved about its linear part.
struct QuadraticLyapunov {
  Eigen::MatrixXd A;  ///< df/dz at z = 0 and the centre of W (23 x 23).
  Eigen::MatrixXd N;  ///< V(z) = |N z|^2; upper triangular (N = L', P = L L').
  Eigen::MatrixXd M;  ///< The floating inverse of N.
  double alpha = 0.0;               ///< Shift of the Lyapunov equation [1/s].
  double spectral_abscissa = 0.0;   ///< max Re eig(A) [1/s] (estimate).
  double residual = 0.0;            ///< |(A+aI)'P + P(A+aI) + I|_F (floating, P = N'N).
  double rho = 0.0;                 ///< Proved |N^-1 - M|_2 <= rho (+inf: not proved).
  double lambda = 0.0;              ///< Proved: linear part of V' <= -lambda V (<= 0: none).
};

/// A linearisation: (Q1) differentiated at z = 0, the exogenous point `w` (19 values) and the
/// rates `w_rates` (d', tau_d'), by forward mode (exact to rounding).
[[nodiscard]] Eigen::MatrixXd LinearisedErrorDynamics(const control::DobDscGains& gains,
                                                      const model::Airframe& airframe,
                                                      const std::array<double, kExoDims>& w,
                                                      const std::array<double, kRateDims>& w_rates);

/// P with A' P + P A = -Q (Kronecker form, LU); A Hurwitz. Symmetrised.
[[nodiscard]] Eigen::MatrixXd SolveLyapunov(const Eigen::MatrixXd& A, const Eigen::MatrixXd& Q);

/// N, M and the proved rho and lambda for A and a shift alpha (Q = I). A non-positive lambda or
/// an infinite rho means nothing is proved with this N.
[[nodiscard]] QuadraticLyapunov BuildLyapunov(const Eigen::MatrixXd& A, double alpha);

/// The proofs of (Q2) for a given A, N, M: rho and lambda (and nothing else) are recomputed.
void ProveLinearPart(QuadraticLyapunov* q);

/// A proved upper bound of lambda_max over a symmetric interval matrix given by its lower and
/// upper ends (Gershgorin discs of Q'(theta I - H)Q with Q the floating eigenvectors of the
/// midpoint, Q proved nonsingular). +inf when it cannot be proved.
[[nodiscard]] double ProvedLambdaMax(const Eigen::MatrixXd& lo, const Eigen::MatrixXd& hi);

/// The exogenous box W.
struct ExogenousBox {
  std::array<ValueRange, kExoDims> values{};
  std::array<ValueRange, kRateDims> rates{};  ///< d' (3), tau_d' (3).
};

struct RemainderBound {
  double G = 0.0;                ///< Proved sup |N g| over {V <= s} x W (+inf: unbounded).
  std::int64_t boxes = 0;        ///< Boxes evaluated.
  bool zeta_may_vanish = false;  ///< Some box has zeta (eps_1) containing 0.
};

/// (Q3) at level s: branch and bound over W (bisecting the box dimension that widens the bound
/// most) until `max_boxes` are evaluated or every leaf's bound is <= `enough`.
[[nodiscard]] RemainderBound BoundRemainder(const control::DobDscGains& gains,
                                            const model::Airframe& airframe,
                                            const QuadraticLyapunov& lyap,
                                            const ExogenousBox& box,
                                            double s,
                                            int max_boxes,
                                            double enough = 0.0);

/// The figure of merit of a Lyapunov function on W, for the search of N (one box per level of
/// the grid of `o`). While no grid level >= V0 has lambda sqrt(s) > 2 G(s): 1 + the smallest
/// 2 G(s) / (lambda sqrt(s)) over the levels >= V0 (>= 1). Once one has: log of the ultimate
/// bound on |e_p|_inf that ShellDescent reaches from the largest such level, minus 1000 (below
/// every unproved merit). `level` gets that largest level.
[[nodiscard]] double QuadraticMerit(const control::DobDscGains& gains,
                                    const model::Airframe& airframe, const QuadraticLyapunov& q,
                                    const ExogenousBox& W, double lambda,
                                    const QuadraticOptions& o, double V0,
                                    double* level = nullptr);

/// The shells of (Q4) from level c on a grid of G values (G at s taken at the next grid level
/// at or above s): the level where s_{j+1} = max(kappa^2 (2 G(s_j)/lambda)^2, 1e-6 s_j) stops
/// falling by 1%.
[[nodiscard]] double ShellDescent(const std::vector<double>& levels, const std::vector<double>& G,
                                  double lambda, double kappa, double c, int max_shells);

/// Searches Q = diag(exp(x)) (one weight per group of z, or per state) and the decay fraction
/// of the Lyapunov equation by pattern search on QuadraticMerit (floating estimates of lambda
/// and rho = 0), then proves (Q2) for the result. `starts` are the initial error states that
/// the level must hold. Deterministic. `evaluations` gets the number of candidates tried.
[[nodiscard]] QuadraticLyapunov SearchLyapunov(
    const control::DobDscGains& gains, const model::Airframe& airframe, const Eigen::MatrixXd& A,
    const ExogenousBox& W, const std::vector<Eigen::Matrix<double, kQuadStates, 1>>& starts,
    const QuadraticOptions& o, int* evaluations = nullptr);

/// |N g(z, w)| at one point (double; the tests compare it with the proved bound).
[[nodiscard]] double RemainderAt(const control::DobDscGains& gains,
                                 const model::Airframe& airframe,
                                 const QuadraticLyapunov& lyap,
                                 const Eigen::Matrix<double, kQuadStates, 1>& z,
                                 const std::array<double, kExoDims>& w,
                                 const std::array<double, kRateDims>& w_rates);

/// The error states of a closed-loop state (e_p first, then Packed coordinates).
[[nodiscard]] Eigen::Matrix<double, kQuadStates, 1> ErrorStateOf(
    const control::DobDscGains& gains, const model::Airframe& airframe, const LoopState& x,
    const scenario::ReferenceSample& r, const Eigen::Vector3d& d,
    const Eigen::Vector3d& tau_d);

struct ShellStep {
  double level = 0.0;  ///< s_j.
  double G = 0.0;      ///< G(s_j).
  double next = 0.0;   ///< s_{j+1} (lambda sqrt(s_{j+1}) > 2 G(s_j)).
  double time = 0.0;   ///< Proved bound on the time to go from s_j to s_{j+1} [s].
};

struct QuadraticRun {
  std::string scenario, status, message;
  bool ok = false;            ///< The run completed.
  bool start_inside = false;  ///< V(z(0)) <= c: the claim speaks about this run.
  bool non_finite = false;    ///< Some sample's z or V is not finite (a violation when claimed).
  double V0 = 0.0;            ///< V(z(0)).
  double max_V = 0.0;         ///< max V over the samples.
  double tail_max_V = 0.0;    ///< max V over t >= time_to_ultimate (-1: no such sample).
  double max_e_p = 0.0;       ///< max |e_p|_inf.
  double tail_max_e_p = 0.0;  ///< max |e_p|_inf over t >= time_to_ultimate.
  Eigen::Vector3d max_e_p_axis = Eigen::Vector3d::Zero();   ///< max |e_p,i| [m].
  Eigen::Vector3d tail_e_p_axis = Eigen::Vector3d::Zero();  ///< max |e_p,i| after the time.
  std::int64_t samples = 0;
};

struct QuadraticCertificate {
  std::string verdict = "not_certified";  ///< "certified", "not_certified" or "unknown" (as Theorem 1's).
  std::string strength = "none";          ///< "proved" when certified.
  std::string problem, version;
  control::DobDscGains gains;
  QuadraticOptions options;
  QuadraticLyapunov lyap;
  ExogenousBox box;
  double level = 0.0;    ///< c: the invariant level (0: none found).
  double G_level = 0.0;  ///< G(c).
  std::vector<ShellStep> shells;
  double ultimate_level = 0.0;     ///< s_J.
  double time_to_ultimate = 0.0;   ///< Sum of the shell times [s].
  Eigen::Vector3d e_p_bound = Eigen::Vector3d::Zero();           ///< On {V <= c} [m].
  Eigen::Vector3d e_p_ultimate_bound = Eigen::Vector3d::Zero();  ///< On {V <= s_J} [m].
  /// Scenario, V(z(0)) (rounded up and raised by 1e-9 relative for the rounding of z(0)).
  std::vector<std::pair<std::string, double>> starts;
  std::vector<Eigen::Matrix<double, kQuadStates, 1>> start_states;  ///< z(0) of each scenario.
  std::vector<QuadraticRun> runs;
  std::int64_t boxes = 0;            ///< Remainder boxes evaluated (all levels).
  int search_evaluations = 0;        ///< Candidates of SearchLyapunov.
  std::vector<std::string> uncovered;  ///< Scenarios the claim does not cover (then not certified).
  std::vector<std::string> violations, notes;
  /// Smallest 2 G(s) / (lambda sqrt(s)) over the levels s >= V(z(0)) tried (< 1 at c; +inf
  /// when no level had a finite G or nothing was proved of the linear part). Feeds
  /// QuadraticMargin.
  double best_ratio = 0.0;
  std::string explanation;  ///< Why not certified, in plain words.
  std::string statement;    ///< The claim in words (certified only).
};

/// Builds N, searches c and the shells, checks each scenario's start and region membership,
/// and refutes by simulation. Throws InputError for bad gains, options or no scenarios.
[[nodiscard]] QuadraticCertificate VerifyQuadratic(const VerifyInput& input,
                                                   const QuadraticOptions& options);

/// How far the certificate is from holding, finite and graded, for a search (a tuning hard
/// goal, constraint -margin <= 0): >= 0 exactly when certified. By the first hypothesis that
/// fails:
///   - certified: -log of the ratio 2 G(c) / (lambda sqrt(c)) at c, in [0, kQuadRatioCap];
///   - a level was tried with a finite G: -log of the best ratio (<= 0; capped at
///     -kQuadRatioCap), strictly negative;
///   - a start above the largest level tried: -kQuadRatioCap - 5 - min(log(V0 / level_max), 4);
///   - G unbounded on every level (zeta may vanish): -kQuadRatioCap - 10;
///   - linear part Hurwitz but its decay not proved: -kQuadRatioCap - 20;
///   - not Hurwitz: -kQuadRatioCap - 30 - min(max Re eig A [1/s], 1e3);
///   - no finite linearisation or an unbounded rate box: -kQuadRatioCap - 2000.
inline constexpr double kQuadRatioCap = 50.0;
[[nodiscard]] double QuadraticMargin(const QuadraticCertificate& c);
/// certificate_quadratic.json ("theorem": "quadratic"; A, N and M in full, so a reader can
/// re-prove (Q2)). Non-finite numbers as null.
[[nodiscard]] std::string QuadraticCertificateJson(const QuadraticCertificate& c);
/// A few lines for the terminal.
[[nodiscard]] std::string QuadraticSummary(const QuadraticCertificate& c);

/// Re-checks a certificate_quadratic.json: (Q2) re-proved from its A, N, M; every shell's
/// inequality, the invariance of c, the time, the e_p bounds and the verdict from the recorded
/// G values. Throws InputError when the text is not such a certificate.
[[nodiscard]] CheckResult CheckQuadraticCertificateJson(const std::string& text);

}  // namespace quadtune::certify
