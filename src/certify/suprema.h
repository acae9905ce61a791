// The suprema of Theorem 1 that come from the closed loop -- beta_1 >= sup ||alpha_1'||,
// beta_2 >= sup ||alpha_2'||, Psi_max >= sup zeta^2 (1 + thetabar^2), y_max >= sup max(sec^2 phi,
// sec^2 theta) -- with their evidence:
//  - trajectory: along every simulated run of every scenario (runs as `quadtune simulate` flies
//    them, noise included; alpha' is the exact noise-free derivative along the flow at the true
//    state, alpha' = d alpha/dx x' + d alpha/dt, by forward-mode differentiation);
//  - set-sampled: at random points of Q1 x Q2 = {scenario reference at t} x {V_T <= mu_2} x
//    {|e_p,i| <= max(|e_p,i(0)|, sqrt(2 mu_2)/gamma_p,i)} (that box is invariant under
//    e_p' = -Gamma_p e_p + Phi e_1 while |e_1| <= sqrt(2 mu_2)), then NLopt BOBYQA local
//    maximisation from the worst points.
// The same simulation pass gives the refutation data (V_T along every run).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "certify/bounds.h"
#include "certify/lyapunov.h"
#include "certify/options.h"
#include "certify/region.h"
#include "control/dob_dsc_controller.h"
#include "cost/metrics.h"
#include "scenario/scenario.h"
#include "sim/closed_loop.h"
#include "sim/simulate.h"

namespace quadtune::certify {

/// alpha_1', alpha_2' and the state-dependent factors at one point of the loop.
struct PointRates {
  Eigen::Vector2d alpha1_dot = Eigen::Vector2d::Zero();  ///< [1/s]
  Eigen::Vector3d alpha2_dot = Eigen::Vector3d::Zero();  ///< [rad/s^2]
  double psi = 0.0;   ///< zeta^2 (1 + thetabar^2), the larger diagonal entry of Psi.
  double y = 1.0;     ///< max(sec^2 phi, sec^2 theta).
  double zeta = 0.0;  ///< (15).
  double V_T = 0.0;   ///< Lyapunov function with the true disturbances.
};

/// Evaluates PointRates at (t, x) of `loop`, whose controller must be a DobDscController with
/// `gains` and model `airframe`: x' = f(t, x) without noise, then one pass of the law in
/// ceres::Jet<double, 1> seeded with x + x' delta, t + delta (reference p_r + p_r' delta, ...).
[[nodiscard]] PointRates EvaluatePointRates(const control::DobDscGains& gains,
                                            const model::Airframe& airframe,
                                            const sim::ClosedLoop& loop, double t,
                                            const LoopState& x);

/// Where a supremum was found.
struct Supremum {
  double value = 0.0;
  std::string evidence;       ///< "trajectory" | "set-sampled".
  std::int64_t samples = 0;   ///< Points evaluated (run samples, or random + local evaluations).
  std::string scenario;       ///< Scenario of the arg-max.
  double t = 0.0;             ///< Time of the arg-max [s].
  std::string found_by;       ///< "run", "random_sample" or "local_max".
  ErrorCoordinates at;        ///< Error coordinates of the arg-max.
  std::vector<double> state;  ///< The 23-number state of the arg-max.
  /// Set-sampled only: the best local maximum started from the worst samples, and from the
  /// steepest directions (-1: none ran); converged when both ran and agree within
  /// kSampledAgreement.
  double route_samples = -1.0, route_directions = -1.0;
  bool converged = false;
  /// Keeps the larger value; ties keep the earlier.
  void Offer(double v, const std::string& sc, double time, const std::string& how,
             const ErrorCoordinates& c, const LoopState& x);
};

struct Suprema {
  Supremum beta_1, beta_2, psi_max, y_max;
};

/// Two local-maximisation routes (from the worst samples, from the steepest directions) whose
/// best values agree within this relative gap are taken as converged: half the safety margin of
/// a sampled certificate (kSampledSupremumMargin = 5%), so that the margin is not spent on a
/// search that has not settled.
inline constexpr double kSampledAgreement = 0.025;

/// One simulated run and what it says about V_T.
struct RunRecord {
  std::string scenario;
  std::string status;             ///< Simulation status ("ok", "tilt_limit", ...).
  std::string message;
  double V_T0 = 0.0;              ///< V_T at t = 0.
  double max_V_T = 0.0;           ///< max V_T over the samples.
  double t_max_V_T = 0.0;
  double steady_error_max = 0.0;  ///< max ||p - p_r|| over [t_ss, T] (metrics err_max_steady).
  double rmse_steady = 0.0;
  std::int64_t samples = 0;
  bool noisy = false;             ///< Measurement noise (not part of Theorem 1's model).
  std::vector<double> t, V_T, e_p;  ///< Per sample: time, V_T and ||p - p_r|| (refutation).
  Suprema suprema;                ///< Along this run (trajectory evidence).
};

/// Runs one scenario on `airframe` and hands every sample to `visit` with the full closed-loop
/// state of that sample (plant and the controller's states as the law saw them), the state the
/// error coordinates are computed from. Returns the simulation result.
sim::SimulationResult VisitRunStates(
    const control::DobDscGains& gains, const model::Airframe& airframe,
    const scenario::Scenario& scenario, const sim::SimulationOptions& simulation,
    const std::function<void(const sim::Sample&, const LoopState&)>& visit);

/// Runs every scenario (in parallel over scenarios with `threads`; results in scenario order;
/// split over the ranks of an MPI job where cluster::Splittable()).
[[nodiscard]] std::vector<RunRecord> RunScenarios(
    const control::DobDscGains& gains, const model::Airframe& airframe,
    const std::vector<scenario::Scenario>& scenarios, const sim::SimulationOptions& simulation,
    const cost::MetricsOptions& metrics, int threads);

/// A run's record as bytes and back, every field bit for bit (common/bytes.h): how a run made
/// on another rank of an MPI job reaches the certificate.
[[nodiscard]] std::string PackRunRecord(const RunRecord& r);
[[nodiscard]] RunRecord UnpackRunRecord(const std::string& bytes);

/// Combines the per-run suprema (fixed scenario order).
[[nodiscard]] Suprema TrajectorySuprema(const std::vector<RunRecord>& runs);

/// Set-sampled suprema at level mu_2 (see the file comment). Deterministic for any `threads`:
/// sample i draws from SplitSeed(seed, i); reductions run in index order. With a `region`,
/// every odd sample draws its reference and disturbance values uniformly from the region's
/// ranges (found_by "random_region_point") instead of a scenario at a time, so that the
/// sampled set is the region the certificate states, not only the scenarios' own curves.
[[nodiscard]] Suprema SetSampledSuprema(const control::DobDscGains& gains,
                                        const model::Airframe& airframe,
                                        const std::vector<scenario::Scenario>& scenarios,
                                        const ClassBounds& bounds, double mu_2,
                                        const CertifyOptions& options, int threads,
                                        const CertifiedRegion* region = nullptr);

/// Initial V_T of a scenario (from ClosedLoop::InitialState, no simulation).
[[nodiscard]] double InitialVT(const control::DobDscGains& gains, const model::Airframe& airframe,
                               const scenario::Scenario& scenario);

}  // namespace quadtune::certify
