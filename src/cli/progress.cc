#include "cli/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <memory>

namespace quadtune::cli {

namespace {
std::atomic<bool> g_stop{false};
extern "C" void OnSigint(int) { g_stop.store(true); }
}  // namespace

tune::ProgressFn ConsoleProgress(bool quiet, const char* label) {
  const bool tty = ::isatty(::fileno(stderr)) != 0;
  const auto t_start = std::chrono::steady_clock::now();
  auto last_tenth = std::make_shared<int>(-1);
  return [=](const tune::Progress& pr) {
    if (quiet) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    const double rate = pr.evaluations / std::max(elapsed, 1e-9);
    const double eta = (pr.budget - pr.evaluations) / std::max(rate, 1e-9);
    const int tenth = pr.budget > 0 ? 10 * pr.evaluations / pr.budget : 0;
    if (!tty && tenth == *last_tenth) return;
    *last_tenth = tenth;
    std::fprintf(stderr, "%s[%s] evaluations %d/%d  %s %.6g  %.1f/s  ETA %.0f s%s",
                 tty ? "\r" : "", pr.stage.c_str(), pr.evaluations, pr.budget, label,
                 pr.best_cost, rate, std::max(0.0, eta), tty ? "   " : "\n");
  };
}

void EndConsoleProgress(bool quiet) {
  if (!quiet && ::isatty(::fileno(stderr)) != 0) std::fprintf(stderr, "\n");
}

StopOnSigint::StopOnSigint() {
  g_stop.store(false);
  previous_ = std::signal(SIGINT, OnSigint);
}
StopOnSigint::~StopOnSigint() { std::signal(SIGINT, previous_); }
const std::atomic<bool>* StopOnSigint::stop() const { return &g_stop; }

}  // namespace quadtune::cli
