// quadtune stress: a worst-case search (falsification) over a problem's uncertainty class.
// The tuner's machinery (NLopt stages, seeded starts, journal, resume) minimises the smallest
// requirement margin over the class's box; the worst member found is a counterexample when its
// margin is negative. A search, not a proof: a positive worst margin says only that the search
// found no violation.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/member.h"
#include "tune/tuner.h"

namespace quadtune::app {

struct StressInput {
  problem::Problem problem;  ///< With the gains to stress as its controller.
  int threads = 0;           ///< 0: all cores. Results do not depend on it.
  std::optional<long long> budget;     ///< Evaluations in all (stages scaled); none: the file's.
  std::optional<std::uint64_t> seed;   ///< None: uncertainty.stress.seed.
};

struct StressResult {
  std::string problem_name;
  std::vector<assure::RequirementSpec> requirements;
  std::vector<assure::UncertainParameter> parameters;
  tune::TunerOptions options;   ///< The stages as run (after --budget).
  tune::TuneSummary summary;    ///< Every evaluation (cost = the member's margin).
  Eigen::VectorXd nominal_x;
  assure::MemberOutcome nominal;  ///< The problem as written.
  Eigen::VectorXd worst_x;
  assure::MemberOutcome worst;    ///< The smallest margin found (re-run).
  problem::Problem worst_problem; ///< worst_x as a problem (worst.yaml).
  double wall_seconds = 0.0;
  [[nodiscard]] bool violated() const { return !worst.ok(); }
};

/// Validates the request (InputError, nothing run) and runs the search.
[[nodiscard]] StressResult RunStress(const StressInput& in, tune::EvaluationLog* journal,
                                     const std::atomic<bool>* stop,
                                     const tune::ProgressFn& progress);

/// The tuner options the search runs with: the problem's stress stages, --budget applied.
[[nodiscard]] tune::TunerOptions StressOptionsOf(const StressInput& in);

/// The journal fingerprint of a stress request: problem, seed and stages.
[[nodiscard]] std::string StressFingerprint(const StressInput& in);

/// stress.json (schema_version 1): the worst member, its parameters and margins, the nominal
/// margins, the convergence of the worst margin, every evaluation's member and margins.
[[nodiscard]] std::string StressJson(const StressResult& r);

}  // namespace quadtune::app
