// quadtune guarantee: a probabilistic statement about a problem's uncertainty class by the
// scenario approach. N members are drawn i.i.d. from the declared distribution (N the smallest
// with P[Bin(N, epsilon) <= k] <= beta, assure::ScenarioSampleSize) and run; if at most k
// violate a requirement, then with confidence 1 - beta at most a share epsilon of the class
// violates one. Its assumptions are part of the statement: the draws are i.i.d. from the
// declared distribution, nothing outside the class is covered, and the plant is the model's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "app/member.h"

namespace quadtune::app {

struct GuaranteeInput {
  problem::Problem problem;  ///< With the gains to judge as its controller.
  int threads = 0;           ///< 0: all cores. Results do not depend on it.
  std::optional<double> epsilon, beta;
  std::optional<int> violations;
  std::optional<std::uint64_t> seed;
};

struct GuaranteeMember {
  long long index = 0;
  Eigen::VectorXd x;
  std::uint64_t noise_stream = 0;  ///< 0: the scenarios' own seeds.
  std::vector<double> margins;
  double margin = 0.0;
  int binding = 0;                 ///< Requirement of the smallest margin.
};

struct GuaranteeResult {
  std::string problem_name;
  control::ControllerSpec controller;  ///< The gains judged.
  std::vector<assure::RequirementSpec> requirements;
  std::vector<assure::UncertainParameter> parameters;
  assure::GuaranteeOptions options;  ///< As run.
  long long n = 0;                   ///< Members drawn.
  std::vector<GuaranteeMember> members;  ///< All, by index.
  std::vector<long long> violating;      ///< Indices with margin <= 0.
  long long worst = 0;                   ///< Index of the smallest margin.
  bool holds = false;                    ///< violating.size() <= k.
  std::string statement;
  std::vector<std::string> assumptions;
  int threads = 1;
  double wall_seconds = 0.0;
  /// In an MPI job (else 0), wall-clock seconds on this rank: its block of members, the wait
  /// for the slowest rank, and the gather of every rank's outcomes (one MPI_Allgatherv of
  /// gather_bytes). Printed, not written (they are timings).
  double block_seconds = 0.0, wait_seconds = 0.0, gather_seconds = 0.0;
  long long gather_bytes = 0;
};

/// The request validated (InputError naming the option or key, nothing run): the options as
/// they will run and N, in a result whose members are still empty.
[[nodiscard]] GuaranteeResult PlanGuarantee(const GuaranteeInput& in);
/// Refuses (InputError, nothing run) a class without parameters, options out of range, or an
/// N above kMaxGuaranteeMembers.
[[nodiscard]] GuaranteeResult RunGuarantee(const GuaranteeInput& in);

/// Largest N a guarantee runs (epsilon = 1e-4 at beta = 1e-9 needs 207,223).
inline constexpr long long kMaxGuaranteeMembers = 1'000'000;

/// guarantee.json (schema_version 1).
[[nodiscard]] std::string GuaranteeJson(const GuaranteeResult& r);

/// Member `m` as a problem (what `quadtune simulate` replays).
[[nodiscard]] problem::Problem GuaranteeMemberProblem(const problem::Problem& p,
                                                      const GuaranteeMember& m);

}  // namespace quadtune::app
