#include "tune/parallel.h"

#include <omp.h>

#include <exception>
#include <vector>

namespace quadtune::tune {

int ResolveThreads(int threads) { return threads > 0 ? threads : omp_get_max_threads(); }

void ParallelFor(int n, int threads, const std::function<void(int)>& body) {
  if (n <= 0) return;
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(n));
  const int t = ResolveThreads(threads);
#pragma omp parallel for schedule(dynamic, 1) num_threads(t) if (t > 1 && n > 1)
  for (int i = 0; i < n; ++i) {
    try {
      body(i);
    } catch (...) {
      errors[static_cast<std::size_t>(i)] = std::current_exception();
    }
  }
  for (const auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

void LimitThreads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);
}

}  // namespace quadtune::tune
