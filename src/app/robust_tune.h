// Robust tuning (tuning.robust): systune's worst-case loop on an uncertainty class. Round 0
// tunes over the problem's scenarios plus those of K members drawn from the class (fixed for the
// run: common random numbers), the objective taking the worst scenario; the tuned gains are then
// stressed (app/stress.h); if the search finds a violating member, its scenarios join the tuning
// set and the next round tunes again from the current best, until a stress run finds no
// violation or R rounds are done. Each round's tuning has its own journal in the run directory,
// so --resume continues an interrupted run.
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "app/stress.h"
#include "certify/options.h"
#include "problem/problem.h"
#include "tune/tuner.h"

namespace quadtune::app {

struct RobustRound {
  int round = 0;
  int members = 0;          ///< Members in this round's tuning set (drawn and added).
  int scenarios = 0;        ///< Scenarios the objective runs per evaluation.
  int evaluations = 0;
  double cost = 0.0;        ///< Best cost of the round (over its tuning set).
  bool feasible = false;
  double worst_margin_before = 0.0;  ///< Stress of the gains the round started from.
  double worst_margin_after = 0.0;   ///< Stress of the gains it ended with.
  std::string binding_after;         ///< Requirement of the worst margin after.
  bool violated_after = false;
  Eigen::VectorXd worst_member;      ///< The member stress found after the round.
};

struct RobustTuneInput {
  const problem::Problem* problem = nullptr;  ///< With tuning.robust and uncertainty.
  tune::TunerOptions options;                 ///< Each round's stages (after --budget).
  std::string journal_dir;                    ///< Where the rounds' journals live.
  bool resume = false;
  std::string fingerprint;                    ///< Of the whole run (problem, seed, stages).
  const certify::CertificateGoal* certificate = nullptr;  ///< Certificate goal, if any.
};

struct RobustTuneResult {
  std::vector<RobustRound> rounds;
  std::vector<scenario::Scenario> scenarios;  ///< The final tuning set.
  tune::TuneSummary summary;   ///< The last round's (evaluations: all rounds').
  Eigen::VectorXd x0;          ///< The initial gains (physical).
  bool stopped_clean = false;  ///< The last stress run found no violation.
};

[[nodiscard]] RobustTuneResult RunRobustTune(const RobustTuneInput& in,
                                             const std::atomic<bool>* stop,
                                             const tune::ProgressFn& progress);

/// tune.json's "robust" entry.
[[nodiscard]] std::string RobustRoundsJson(const RobustTuneResult& r,
                                           const std::vector<assure::UncertainParameter>& params);

}  // namespace quadtune::app
