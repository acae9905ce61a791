// ParallelFor(): body(i) for i in [0, n) on up to `threads` threads (0: all cores), OpenMP kept
// inside tune/. Each i must write only its own result slot, so results do not depend on the
// thread count. No exception escapes the parallel region: the exception of the smallest i that
// threw is rethrown after the loop (the others are dropped), so the caller sees the same error
// whatever the schedule.
#pragma once

#include <functional>

namespace quadtune::tune {

/// Threads ParallelFor uses for `threads` (0: all cores, else at most that many).
[[nodiscard]] int ResolveThreads(int threads);

void ParallelFor(int n, int threads, const std::function<void(int)>& body);

/// Bounds every OpenMP team the process starts from now on (scenario-level parallel loops
/// included) to `threads`; 0 leaves the default (all cores). The commands call it once with
/// --threads, so that --threads N bounds every thread they start.
void LimitThreads(int threads);

}  // namespace quadtune::tune
