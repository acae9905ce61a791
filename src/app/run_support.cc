#include "app/run_support.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "common/errors.h"

namespace quadtune::app {

std::string Fingerprint(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void ScaleStagesToBudget(long long budget, const std::string& option, tune::TunerOptions* options) {
  // Stage budgets are int: a budget above that cannot be honoured and is refused, not clamped.
  constexpr long long kMaxBudget = 1'000'000'000;
  if (budget <= 0 || budget > kMaxBudget) {
    throw InputError(option + ": expected a number of evaluations in [1, " +
                     std::to_string(kMaxBudget) + "], got " + std::to_string(budget));
  }
  long long total = 0;
  for (const auto& s : options->stages) total += s.evaluations;
  const long long fixed = 1 + options->starts * static_cast<long long>(options->stages.size());
  if (budget <= fixed) {
    throw InputError(option + ": expected more than " + std::to_string(fixed) +
                     " evaluations (one per stage and start, plus the initial point)");
  }
  const double factor = static_cast<double>(budget - fixed) / static_cast<double>(total);
  for (auto& s : options->stages) {
    s.evaluations = std::max(1, static_cast<int>(std::floor(s.evaluations * factor)));
  }
}

}  // namespace quadtune::app
