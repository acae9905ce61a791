// Internal to app/ (and cli/): JSON pieces that several run files share. nlohmann/json stays
// behind this header; no public header of app/ includes it.
#pragma once

#include <cmath>

#include <nlohmann/json.hpp>

#include "control/controller_spec.h"

namespace quadtune::app::internal {

/// A finite number, or null (JSON has no NaN or infinity).
inline nlohmann::ordered_json Num(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}

/// {"K1": [..], ..., "eps2": x}: every gain block of `spec` (a scalar block as a number); the
/// form report::GainsFromJson reads back.
inline nlohmann::ordered_json GainsJson(const control::ControllerSpec& spec) {
  control::ControllerSpec copy = spec;
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (const auto& b : control::GainBlocks(&copy)) {
    if (b.size == 1) {
      j[b.name] = b.data[0];
    } else {
      j[b.name] = std::vector<double>(b.data, b.data + b.size);
    }
  }
  return j;
}

}  // namespace quadtune::app::internal
