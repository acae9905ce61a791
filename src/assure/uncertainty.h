// An uncertainty class: the set of plants, disturbances, initial states and reference speeds a
// user declares the gains must cope with (the `uncertainty:` section of a problem file), its
// members, the requirements every member must meet and their margins.
//
// A member is a point x of the class's box, one value per uncertain parameter, in the
// parameter's own unit. Applying it to the problem's scenarios gives ordinary scenarios (plant
// scales, scaled and shifted disturbances, offset initial states, a faster or slower
// reference), so a member is written out as a problem that `quadtune simulate` replays bit for
// bit. See docs/assurance.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"
#include "cost/objective.h"
#include "scenario/scenario.h"
#include "tune/tuner.h"

namespace quadtune::assure {

enum class Distribution { kUniform, kNormal };

/// What an uncertain parameter sets in every scenario of the problem.
enum class Target {
  kMassScale,          ///< Plant mass / model mass [1].
  kInertiaScale,       ///< Plant inertia / model inertia, axis `index` (-1: all axes) [1].
  kLiftScale,          ///< Plant lift coefficient / model's [1].
  kDragScale,          ///< Plant drag coefficient / model's [1].
  kRotorSpeedScale,    ///< Plant rotor speed limit / model's [1].
  kAmplitudeScale,     ///< Every sinusoid amplitude of the disturbance family [1].
  kConstantScale,      ///< The constant part of the disturbance family [1].
  kStepScale,          ///< Every step (gust) value of the family [1].
  kFrequencyScale,     ///< Every sinusoid frequency of the family [1].
  kPhaseShift,         ///< Added to the phase of sinusoid `index` of the family [deg].
  kStepTimeShift,      ///< Added to the start of step `index` of the family [s].
  kInitialPosition,    ///< Added to p(0), axis `index` [m].
  kInitialVelocity,    ///< Added to p'(0), axis `index` [m/s].
  kInitialAttitude,    ///< Added to q(0), axis `index` [deg].
  kInitialRate,        ///< Added to q'(0), axis `index` [rad/s].
  kReferenceTimeScale, ///< The reference is flown at s times its speed: p_r(s t) [1].
};

/// Which disturbance a disturbance parameter acts on.
enum class Family { kNone, kForce, kTorque };

struct UncertainParameter {
  std::string name;  ///< Key path, e.g. "plant.mass_scale", "force_disturbance.phase_deg[1]".
  std::string unit;  ///< "1", "deg", "s", "m", "m/s", "rad/s".
  Target target = Target::kMassScale;
  Family family = Family::kNone;
  int index = -1;                ///< Axis, sinusoid term or step (see Target); -1: all.
  double min = 0.0, max = 0.0;   ///< The box, min < max, in `unit`.
  Distribution distribution = Distribution::kUniform;
  double mean = 0.0, sd = 0.0;   ///< Normal only: drawn N(mean, sd^2), clipped to [min, max].
  /// The value that leaves the problem as written (1 for a scale, 0 for a shift).
  [[nodiscard]] double Nominal() const;
  bool operator==(const UncertainParameter&) const = default;
};

/// An upper bound on a metric that every member must meet: value <= max.
struct Requirement {
  std::string metric;  ///< A name of cost::GoalMetricNames().
  double max = 1.0;    ///< > 0, in the metric's unit.
  bool operator==(const Requirement&) const = default;
};

struct StressOptions {
  /// Global then local NLopt stages (no ceres). The default: a controlled random search with
  /// local mutation, then BOBYQA from its best member (a falsifier must both cover the box and
  /// descend into a narrow failure region once it is near one).
  std::vector<tune::StageOptions> stages = {{.algorithm = "GN_CRS2_LM", .evaluations = 200},
                                            {.algorithm = "LN_BOBYQA", .evaluations = 100}};
  int starts = 1;
  std::uint64_t seed = 1;
  bool operator==(const StressOptions&) const = default;
};

struct GuaranteeOptions {
  double epsilon = 0.01;     ///< Violating share of the class to bound, in (0, 1).
  double beta = 1e-6;        ///< Probability that the statement is wrong (confidence 1 - beta), in (0, 1).
  int violations = 0;        ///< k: violations the statement allows, >= 0.
  std::uint64_t seed = 1;    ///< Seed of the i.i.d. draws.
  bool operator==(const GuaranteeOptions&) const = default;
};

struct UncertaintyClass {
  bool present = false;
  std::vector<UncertainParameter> parameters;
  /// Each drawn member gets its own measurement-noise seeds (guarantee draws only; the stress
  /// search keeps the scenarios' seeds so that its objective is a function of x).
  bool vary_noise_seeds = false;
  bool hard_goals = true;  ///< The problem's hard goals are requirements too.
  std::vector<Requirement> requirements;
  StressOptions stress;
  GuaranteeOptions guarantee;
  bool operator==(const UncertaintyClass&) const = default;

  /// The member that leaves the problem as written (each parameter's Nominal(), clamped to
  /// its box).
  [[nodiscard]] Eigen::VectorXd NominalMember() const;
  /// Member `index` of the i.i.d. stream `seed`: a pure function of (seed, index).
  [[nodiscard]] Eigen::VectorXd DrawMember(std::uint64_t seed, std::uint64_t index) const;
  /// The search box as tune::Parameters (linear scale), for the stress search.
  [[nodiscard]] std::vector<tune::Parameter> SearchParameters() const;
};

/// The scenarios of member `x` (one value per parameter of `u`): each of `base` with the
/// member's plant scales, disturbances, initial offsets and reference speed. With
/// `noise_stream` != 0 every noisy scenario j gets the seed SplitSeed(noise_stream, j).
[[nodiscard]] std::vector<scenario::Scenario> MemberScenarios(
    const std::vector<scenario::Scenario>& base, const UncertaintyClass& u,
    const Eigen::VectorXd& x, std::uint64_t noise_stream = 0);

/// What every member must meet, flattened: the runs completing, then the problem's hard goals
/// (if asked), then the class's own bounds.
struct RequirementSpec {
  std::string name;    ///< "every run completes (...)", "hard goal saturation_fraction <= 1e-06", ...
  std::string metric;  ///< Empty for "completes".
  double max = 0.0;
};
[[nodiscard]] std::vector<RequirementSpec> Requirements(const UncertaintyClass& u,
                                                        const cost::ObjectiveOptions& goals);

/// Margins of one member: per requirement, positive = met, normalised as goals are:
/// 1 - value / max with value the worst over the scenarios that completed, floored at
/// -kFailurePenalty. "completes" is 1 when every run completed and -kFailurePenalty
/// (2 - t_end / T) for the earliest failure otherwise (so at or below every graded margin, and
/// worse the earlier the run fails); a metric of a member whose runs all failed takes that
/// margin too.
struct MemberOutcome {
  std::vector<double> margins;  ///< In the order of Requirements().
  double margin = 0.0;          ///< The smallest.
  int worst_requirement = 0;    ///< Index of the smallest.
  std::vector<cost::ScenarioOutcome> scenarios;
  [[nodiscard]] bool ok() const { return margin > 0.0; }
};
[[nodiscard]] MemberOutcome Margins(const std::vector<RequirementSpec>& requirements,
                                    std::vector<cost::ScenarioOutcome> scenarios,
                                    double duration);

/// The scenario approach (Campi & Garatti 2008, binomial form): P[Bin(N, epsilon) <= k], the
/// probability that N i.i.d. members show at most k violations when the violating share is
/// epsilon. Computed in log space (lgamma), exact to rounding.
[[nodiscard]] double BinomialTail(long long n, int k, double epsilon);
/// The smallest N with BinomialTail(N, k, epsilon) <= beta: with confidence 1 - beta, a class
/// whose N draws show at most k violations has a violating share of at most epsilon.
/// (k = 0: N = ceil(ln beta / ln(1 - epsilon)); 1375 for epsilon = 1%, beta = 1e-6.)
[[nodiscard]] long long ScenarioSampleSize(double epsilon, double beta, int k);

/// Range errors of the class (named under "uncertainty.").
[[nodiscard]] std::vector<ValidationError> Validate(const UncertaintyClass& u);

}  // namespace quadtune::assure
