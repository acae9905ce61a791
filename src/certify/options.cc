#include "certify/options.h"

#include <cmath>

namespace quadtune::certify {

std::string_view ToString(Mode mode) { return mode == Mode::kStrict ? "strict" : "paper"; }

std::string_view ToString(Evidence evidence) {
  switch (evidence) {
    case Evidence::kTrajectory: return "trajectory";
    case Evidence::kSetSampled: return "set-sampled";
    case Evidence::kInterval: return "interval";
  }
  return "set-sampled";
}

std::optional<Mode> ParseMode(std::string_view s) {
  if (s == "strict") return Mode::kStrict;
  if (s == "paper") return Mode::kPaper;
  return std::nullopt;
}

std::optional<Evidence> ParseEvidence(std::string_view s) {
  if (s == "trajectory") return Evidence::kTrajectory;
  if (s == "set-sampled") return Evidence::kSetSampled;
  if (s == "interval") return Evidence::kInterval;
  return std::nullopt;
}

std::vector<ValidationError> CertifyOptions::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  auto bad = [&](const std::string& key, const std::string& message) {
    errors.push_back({.key_path = prefix + key, .message = message});
  };
  if (!(std::isfinite(mu2_min) && mu2_min > 0.0 && std::isfinite(mu2_max) && mu2_max > mu2_min)) {
    bad("mu2_range", "expected 0 < min < max, both finite, got [" + std::to_string(mu2_min) +
                         ", " + std::to_string(mu2_max) + "]");
  }
  if (mu2_grid < 2) bad("mu2_grid", "expected an integer >= 2");
  if (mu2_refine < 0) bad("mu2_refine", "expected an integer >= 0");
  if (samples < 1) bad("samples", "expected an integer >= 1");
  if (local_starts < 0) bad("local_starts", "expected an integer >= 0");
  if (local_evaluations < 1) bad("local_evaluations", "expected an integer >= 1");
  if (interval_boxes < 1 || interval_boxes > kMaxIntervalBoxes) {
    bad("interval_boxes", "expected an integer in [1, " + std::to_string(kMaxIntervalBoxes) +
                              "], got " + std::to_string(interval_boxes));
  }
  if (!(std::isfinite(interval_gap) && interval_gap > 0.0)) {
    bad("interval_gap", "expected a finite number > 0");
  }
  auto bound = [&](const char* key, const std::optional<double>& v) {
    if (v && !(std::isfinite(*v) && *v >= 0.0)) {
      bad(std::string("declared.") + key, "expected a finite bound >= 0");
    }
  };
  bound("delta_d", delta_d);
  bound("delta_tau", delta_tau);
  bound("mu_1", mu_1);
  return errors;
}

}  // namespace quadtune::certify
