// Internal to cli/: progress of a search on stderr (a rewritten line on a terminal, a plain
// line per tenth of the budget otherwise), and Ctrl-C as a request to stop.
#pragma once

#include <atomic>
#include <chrono>
#include <csignal>

#include "tune/tuner.h"

namespace quadtune::cli {

/// The printer of `label`'s progress; silent when `quiet`.
[[nodiscard]] tune::ProgressFn ConsoleProgress(bool quiet, const char* label);
/// Ends the progress line on a terminal.
void EndConsoleProgress(bool quiet);

/// While alive, SIGINT sets stop() instead of killing the process.
class StopOnSigint {
 public:
  StopOnSigint();
  ~StopOnSigint();
  StopOnSigint(const StopOnSigint&) = delete;
  StopOnSigint& operator=(const StopOnSigint&) = delete;
  [[nodiscard]] const std::atomic<bool>* stop() const;

 private:
  void (*previous_)(int);
};

}  // namespace quadtune::cli
