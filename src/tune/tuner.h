// Tune(): minimises an objective over a SearchSpace with a chain of stages — NLopt global
// and local algorithms by name, then an optional Ceres least-squares refinement — from one or
// more seeded starts run in parallel. Results do not depend on the thread count: each start is
// sequential and seeded with SplitSeed(seed, start); reductions run in start order.
// NLopt, Ceres and OpenMP stay inside tune/*.cc.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"
#include "tune/search_space.h"

namespace quadtune::tune {

/// What the objective says about one point. Must never throw.
struct Evaluation {
  double cost = std::numeric_limits<double>::infinity();
  std::vector<double> constraints;  ///< <= 0 holds.
  bool feasible = false;            ///< Runs completed and every constraint holds.
  std::vector<double> residuals;    ///< For the Ceres stage (sum of squares = cost's core).
  std::vector<double> pareto;       ///< Objectives of the Pareto set (e.g. RMSE, input peak).
  /// When the cost is the largest of several smooth terms (aggregate: max), the terms; the
  /// minimax stage solves the epigraph form min t s.t. terms <= t. Empty otherwise.
  std::vector<double> terms;
  std::string detail;               ///< Opaque JSON object for the journal (goal values).
};

/// Thread-safe objective of physical parameter values. `parallel_ok` says whether the
/// objective may use threads itself (false when starts already run in parallel).
using ObjectiveFn = std::function<Evaluation(const Eigen::VectorXd& x, bool parallel_ok)>;

struct StageOptions {
  std::string algorithm;  ///< "cmaes", an NLopt name without "NLOPT_" (e.g. GN_DIRECT_L), or "ceres".
  int evaluations = 100;  ///< Budget of the stage over all starts, > 0.
  bool operator==(const StageOptions&) const = default;
};

struct TunerOptions {
  std::vector<StageOptions> stages;
  int starts = 1;          ///< Independent starts, > 0; run in parallel when > 1.
  int threads = 0;         ///< 0: all cores.
  std::uint64_t seed = 1;  ///< Start i uses SplitSeed(seed, i).
  double xtol_rel = 1e-4;  ///< NLopt relative tolerance on u.
  bool operator==(const TunerOptions&) const = default;

  [[nodiscard]] std::vector<ValidationError> Validate(const std::string& prefix) const;
};

/// Budget of the default search when a problem gives neither stages nor evaluations, and the
/// smallest it accepts (the global stage needs a few generations).
inline constexpr int kDefaultEvaluations = 500;
inline constexpr int kMinDefaultEvaluations = 50;

/// The default search for `evaluations` in total: IPOP-CMA-ES ("cmaes", ranked by the
/// feasibility rules, so the hard goals act in the global stage), then, for min(20%, 5 (n + 1))
/// evaluations with n `parameters`, COBYLA
/// on the epigraph of the max-aggregated cost ("minimax": min t s.t. terms <= t, hard goals;
/// COBYLA on the cost when it is a sum), restarted until its budget is spent, from the best
/// point for the rest.
/// Ceres is not in it: its least-squares objective is not the problem's cost in general.
[[nodiscard]] std::vector<StageOptions> DefaultStages(int evaluations, int parameters);

/// Every algorithm name quadtune accepts: "cmaes", the NLopt algorithms, "ceres".
[[nodiscard]] std::vector<std::string> SupportedAlgorithms();

struct StageResult {
  std::string algorithm;
  int evaluations = 0;
  std::string termination = "not_run";
  double best_cost = std::numeric_limits<double>::infinity();
};

struct EvaluationRecord {
  int start = 0;   ///< -1 for the initial point.
  int index = 0;   ///< Order within its start.
  int stage = 0;   ///< Stage index (-1 for the initial point).
  Eigen::VectorXd u;
  Evaluation evaluation;
};

/// Journal of evaluations: Replay() answers from a previous, interrupted run; Record() appends.
class EvaluationLog {
 public:
  virtual ~EvaluationLog() = default;
  /// The recorded evaluation of (start, index) if its point equals u; nullopt if not recorded.
  /// @throws InputError if a record exists with a different point (journal of another run).
  virtual std::optional<Evaluation> Replay(int start, int index, const Eigen::VectorXd& u) = 0;
  virtual void Record(const EvaluationRecord& record) = 0;  ///< Thread-safe.
};

struct StartResult {
  std::uint64_t seed = 0;
  std::vector<StageResult> stages;
  Eigen::VectorXd best_u;
  double best_cost = std::numeric_limits<double>::infinity();
  bool feasible = false;
  int evaluations = 0;
  int replayed = 0;  ///< Evaluations answered from the journal.
};

struct Progress {
  int evaluations = 0;  ///< Done so far, all starts.
  int budget = 0;
  int replayed = 0;     ///< Of `evaluations`, read back from the journal (no time spent).
  double best_cost = std::numeric_limits<double>::infinity();
  std::string stage;
};
using ProgressFn = std::function<void(const Progress&)>;

struct TuneSummary {
  std::vector<StartResult> starts;  ///< starts[i] is start i, whatever the thread count.
  std::vector<StageResult> stages;  ///< Per stage over all starts (evaluations summed).
  Eigen::VectorXd best_u, best_x;
  double best_cost = std::numeric_limits<double>::infinity();
  bool feasible = false;
  int evaluations = 0;
  int replayed = 0;
  bool interrupted = false;
  int threads = 1;
  std::vector<EvaluationRecord> history;  ///< Every evaluation, sorted by (start, index).
};

/// Runs the stages. `x0` (physical) seeds the local stages of every start and is evaluated
/// first. `stop` (may be null) interrupts: every start ends at its next evaluation and the
/// summary has the best so far, with interrupted = true.
[[nodiscard]] TuneSummary Tune(const ObjectiveFn& objective, const SearchSpace& space,
                               const Eigen::VectorXd& x0, const TunerOptions& options,
                               EvaluationLog* log, const std::atomic<bool>* stop,
                               const ProgressFn& progress);

/// Better-than order used everywhere: feasible before infeasible, then lower cost, then lower
/// total constraint violation.
[[nodiscard]] bool Better(const Evaluation& a, const Evaluation& b);

}  // namespace quadtune::tune
