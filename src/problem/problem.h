// Problem: everything a problems/*.yaml file says, as plain value types of the modules. Loading
// is strict (unknown or missing keys, wrong types, lengths and ranges are errors naming file,
// line and key path, all reported together); saving writes the fully resolved problem.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "assure/uncertainty.h"
#include "certify/options.h"
#include "certify/verify.h"
#include "control/controller_spec.h"
#include "cost/metrics.h"
#include "cost/objective.h"
#include "model/airframe.h"
#include "scenario/scenario.h"
#include "sim/simulate.h"
#include "tune/search_space.h"
#include "tune/tuner.h"

namespace quadtune::problem {

inline constexpr int kSchemaVersion = 1;

using control::ControllerSpec;

struct OutputOptions {
  double trace_period = 0.05;  ///< trace.csv row spacing [s], a multiple of sample_period.
  bool operator==(const OutputOptions&) const = default;
};

/// `tuning.robust`: tune over sampled members of the uncertainty class, stress the result, add
/// the worst member found, tune again (app/robust_tune.h).
struct RobustSpec {
  int members = 4;          ///< Members drawn into the first round's tuning set, >= 0.
  int rounds = 3;           ///< Tune-then-stress rounds at most, >= 1.
  int stress_budget = 200;  ///< Members each stress search evaluates, > 1 + stages.
  std::uint64_t seed = 1;   ///< Seed of the drawn members (common random numbers per run).
  bool operator==(const RobustSpec&) const = default;
};

/// `tuning.certificate`: which certificate is a hard goal of the tuning.
struct CertificateGoalSpec {
  certify::Theorem theorem = certify::Theorem::kTheorem1;
  certify::Mode mode = certify::Mode::kStrict;  ///< Theorem 1: strict | paper.
  /// Quadratic: candidates of the Lyapunov search per evaluation (`certificate_search`); the
  /// search stops at the first that proves.
  int search = 300;
  bool operator==(const CertificateGoalSpec&) const = default;
};

/// The optional `tuning:` section: what `quadtune tune` searches, and how.
struct TuningSpec {
  bool present = false;
  std::vector<tune::Parameter> parameters;  ///< The search space.
  cost::ObjectiveOptions objective;         ///< Goals.
  tune::TunerOptions tuner;                 ///< Stages, starts, seed.
  /// `certificate: strict|paper|quadratic`: a hard goal, checked at every evaluation (DOB-DSC
  /// only) -- the certificate of Theorem 1 in that mode (the problem's certify: options
  /// otherwise), or the quadratic certificate (docs/quadratic-certificate.md).
  std::optional<CertificateGoalSpec> certificate;
  std::optional<RobustSpec> robust;  ///< Robust tuning over the uncertainty class.
  bool operator==(const TuningSpec&) const = default;
};

struct Problem {
  std::string name;
  std::string description;
  std::string source_file;  ///< Where it was loaded from (not saved).
  model::Airframe airframe;
  ControllerSpec controller;
  sim::SimulationOptions simulation;
  cost::MetricsOptions metrics;
  OutputOptions output;
  std::vector<scenario::Scenario> scenarios;
  TuningSpec tuning;  ///< The optional `tuning:` section (quadtune tune).
  certify::CertifyOptions certify;  ///< The optional `certify:` section (quadtune verify).
  /// The optional `uncertainty:` section (quadtune stress, quadtune guarantee).
  assure::UncertaintyClass uncertainty;

  bool operator==(const Problem& o) const {
    return name == o.name && description == o.description && airframe == o.airframe &&
           controller == o.controller && simulation == o.simulation && metrics == o.metrics &&
           output == o.output && scenarios == o.scenarios && tuning == o.tuning && certify == o.certify &&
           uncertainty == o.uncertainty;
  }
};

/// The shortest decimal text that reads back as exactly `v` (what the problem writer uses): for
/// tools that write problem files (quadtune init).
[[nodiscard]] std::string ShortestNumber(double v);

/// Loads and validates; throws InputError with every error found.
[[nodiscard]] Problem LoadProblemFile(const std::string& path);
/// Same, from text; `file_name` is used in messages.
[[nodiscard]] Problem LoadProblemString(const std::string& text,
                                        const std::string& file_name = "<string>");
/// The resolved problem as YAML (every default written out); loads back to an equal Problem.
[[nodiscard]] std::string SaveProblemString(const Problem& problem);

/// A gains file: `controller: {type: ..., gains: {...}}` as in a problem file.
[[nodiscard]] ControllerSpec LoadGainsFile(const std::string& path);
[[nodiscard]] ControllerSpec LoadGainsString(const std::string& text,
                                             const std::string& file_name = "<string>");
[[nodiscard]] std::string SaveGainsString(const ControllerSpec& controller);

/// What `quadtune verify` certifies for a problem: its airframe, DOB-DSC gains, simulation,
/// metrics, scenarios and certify options, on `threads` threads.
[[nodiscard]] certify::VerifyInput VerifyInputOf(const Problem& problem, int threads = 1);

}  // namespace quadtune::problem
