// `quadtune evaluate`: the tuning objective of a problem as a line protocol, so that another
// optimiser (the peer benchmark's CMA-ES and TPE, or a user's own) minimises exactly what
// `quadtune tune` minimises.
//
// Protocol. The first line written describes the search space:
//   {"parameters": [{"name", "min", "max", "scale"}...], "u0": [...], "n": N}
// u is the unit box [0, 1]^N of the tuner (x = min + u (max - min), or min (max/min)^u on a
// log scale), u0 the problem's gains. Then each input line holds N numbers (spaces or commas);
// blank lines and lines starting with '#' are skipped. For each point one line is written and
// flushed: {"index", "cost", "feasible", "violation", "x"}: cost null when not finite,
// violation the total positive part of the hard-goal constraints (0 when feasible).
#pragma once

#include <istream>
#include <ostream>
#include <string>

#include "app/tuning_setup.h"

namespace quadtune::app {

/// Answers points from `in` until its end. `source` names the input in messages ("stdin").
/// Returns the number of points evaluated. @throws InputError (with source:line) for a line
/// that is not N numbers in [0, 1]; the points before it have been answered.
int EvaluateStream(const TuningSetup& setup, std::istream& in, std::ostream& out,
                   const std::string& source, bool parallel);

}  // namespace quadtune::app
