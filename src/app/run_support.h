// Small pieces that every search command shares: the journal fingerprint and --budget.
#pragma once

#include <string>

#include "tune/tuner.h"

namespace quadtune::app {

/// 16 hex digits of FNV-1a over `text`: identifies a run in its journal.
[[nodiscard]] std::string Fingerprint(const std::string& text);

/// Scales the stages of `options` so that the whole run (the initial point, every stage of
/// every start) takes at most `budget` evaluations: each stage gets floor(its share), at least
/// 1. InputError (naming `option`) if `budget` cannot hold one evaluation per stage and start
/// plus the initial point.
void ScaleStagesToBudget(long long budget, const std::string& option, tune::TunerOptions* options);

}  // namespace quadtune::app
