// What a problem asks of its airframe, before anything is simulated: the derived quantities a
// user needs to judge a new set-up (hover margin, thrust-to-weight, torque authority, the
// reference's start state against the initial state, the thrust and tilt the mission needs
// against what the rotors give) and the pitfalls visible from them, each with what to change.
// `quadtune check` prints it; `quadtune init` prints the warnings of the problem it writes
// (none for the defaults; a thrust-to-weight near its limits can draw one).
//
// Everything here is algebra on the problem and samples of the reference and disturbances; no
// closed loop is flown, so a clean diagnosis is necessary for a good tune, not sufficient.
#pragma once

#include <string>
#include <vector>

#include "problem/problem.h"

namespace quadtune::app {

/// One derived number, with its unit and how it was obtained.
struct Quantity {
  std::string name;
  double value = 0.0;
  std::string unit;
  std::string note;
};

/// A pitfall: where it is (a key path of the problem file), what is wrong and what would fix it.
struct Warning {
  std::string key_path;
  std::string message;
};

struct ScenarioDiagnosis {
  std::string name;
  std::vector<Quantity> quantities;
};

struct Diagnosis {
  std::vector<Quantity> airframe;            ///< The controller's model of the vehicle.
  std::vector<ScenarioDiagnosis> scenarios;  ///< Per scenario, on the plant it flies.
  std::vector<Warning> warnings;
};

// Thresholds of the warnings, each a rule of thumb of multirotor design rather than a limit of
// the theory (the report and the tuner judge the closed loop itself).
/// Thrust-to-weight below this leaves too little collective thrust to reject a gust and climb.
inline constexpr double kMinThrustToWeight = 1.4;
/// Hover above this share of w_max leaves too little rotor speed for attitude control.
inline constexpr double kMaxHoverSpeedShare = 0.8;
/// The mission's peak specific thrust above this share of what the rotors give will saturate
/// them once the tracking and attitude transients are added.
inline constexpr double kMaxThrustShare = 0.8;
/// A start velocity off the reference's by more than this [m/s] makes the first second a
/// catch-up manoeuvre (the figure-eight pitfall: the reference at speed, the vehicle at rest).
inline constexpr double kMaxStartSpeedOffset = 0.5;
/// A start position off the reference's by more than this [m] is a large first step.
inline constexpr double kMaxStartPositionOffset = 1.0;
/// Tilt the mission needs, within this of the tilt limit [deg], stops the run on any overshoot.
inline constexpr double kTiltLimitMarginDeg = 15.0;
/// A disturbance torque above this share of the rotors' torque authority about hover leaves
/// little to fly with.
inline constexpr double kMaxDisturbanceTorqueShare = 0.5;
/// Reference and disturbances are sampled at the problem's sample period, but at most this many
/// points per scenario (the bounds are then of a subsample; a note says so).
inline constexpr int kMaxDiagnosisSamples = 200001;

/// @pre `problem` loaded and validated (LoadProblemFile).
[[nodiscard]] Diagnosis Diagnose(const problem::Problem& problem);

/// Why the tuned gains `tuned` (an evaluation of the problem's objective) are not feasible: one
/// line per hard goal not met and per scenario where it fails (its value against the target,
/// and when, for a saturation goal: the first and last saturated sample), one per run that
/// stopped early, then what would change it (the diagnosis's warnings, or the levers a user
/// has). `certificate_failure`, when not empty, is why a certificate hard goal fails (it is not
/// part of `tuned`); it gets its own line. Empty when `tuned.feasible` and no certificate fails;
/// never empty otherwise (a last line says so when nothing else explains it).
[[nodiscard]] std::vector<std::string> ExplainInfeasible(const problem::Problem& problem,
                                                         const cost::ObjectiveResult& tuned,
                                                         const std::string& certificate_failure = "");

/// The diagnosis as YAML comments (every line starts with '#'), so that `quadtune check`'s output
/// still loads as the resolved problem.
[[nodiscard]] std::string FormatDiagnosis(const Diagnosis& diagnosis);

}  // namespace quadtune::app
