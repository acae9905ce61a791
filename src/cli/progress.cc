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
    // The rate and ETA count computed evaluations only: replayed ones (--resume) cost nothing
    // and would make the rate absurd. The budget shown is never below what was done (a
    // stage's last generation or a restart may end a little past its share).
    const int computed = pr.evaluations - pr.replayed;
    const int budget = std::max(pr.budget, pr.evaluations);
    const double rate = computed / std::max(elapsed, 1e-9);
    const int tenth = budget > 0 ? 10 * pr.evaluations / budget : 0;
    if (!tty && tenth == *last_tenth) return;
    *last_tenth = tenth;
    char eta[48] = "ETA n/a";
    if (computed > 0) std::snprintf(eta, sizeof eta, "ETA %.0f s", std::max(0.0, (budget - pr.evaluations) / rate));
    char replayed[48] = "";
    if (pr.replayed > 0) std::snprintf(replayed, sizeof replayed, " (%d from the journal)", pr.replayed);
    std::fprintf(stderr, "%s[%s] evaluations %d/%d%s  %s %.6g  %.1f/s  %s%s", tty ? "\r" : "", pr.stage.c_str(),
                 pr.evaluations, budget, replayed, label, pr.best_cost, rate, eta, tty ? "   " : "\n");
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
