#include "tune/search_space.h"

#include <algorithm>
#include <cmath>

namespace quadtune::tune {

Eigen::VectorXd SearchSpace::ToPhysical(const Eigen::VectorXd& u) const {
  Eigen::VectorXd x(size());
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = parameters_[i];
    const double ui = std::clamp(u[i], 0.0, 1.0);
    x[i] = p.log ? p.min * std::pow(p.max / p.min, ui) : p.min + ui * (p.max - p.min);
    x[i] = std::clamp(x[i], p.min, p.max);  // exp/log rounding at the ends
  }
  return x;
}

Eigen::VectorXd SearchSpace::ToUnit(const Eigen::VectorXd& x) const {
  Eigen::VectorXd u(size());
  for (int i = 0; i < size(); ++i) {
    const Parameter& p = parameters_[i];
    const double xi = std::clamp(x[i], p.min, p.max);
    u[i] = p.log ? std::log(xi / p.min) / std::log(p.max / p.min) : (xi - p.min) / (p.max - p.min);
    u[i] = std::clamp(u[i], 0.0, 1.0);
  }
  return u;
}

namespace {
const control::GainBlock* Find(const std::vector<control::GainBlock>& blocks,
                               const std::string& name) {
  for (const auto& b : blocks)
    if (b.name == name) return &b;
  return nullptr;
}
}  // namespace

void SearchSpace::Apply(const Eigen::VectorXd& x, control::ControllerSpec* spec) const {
  const auto blocks = control::GainBlocks(spec);
  for (int i = 0; i < size(); ++i) {
    const control::GainBlock* b = Find(blocks, parameters_[i].block);
    QUADTUNE_DEMAND(b != nullptr);
    for (int c : parameters_[i].components) b->data[c] = x[i];
  }
}

Eigen::VectorXd SearchSpace::Extract(const control::ControllerSpec& spec) const {
  control::ControllerSpec copy = spec;
  const auto blocks = control::GainBlocks(&copy);
  Eigen::VectorXd x(size());
  for (int i = 0; i < size(); ++i) {
    const control::GainBlock* b = Find(blocks, parameters_[i].block);
    QUADTUNE_DEMAND(b != nullptr);
    x[i] = b->data[parameters_[i].components.front()];
  }
  return x;
}

std::vector<ValidationError> SearchSpace::Validate(const control::ControllerSpec& spec,
                                                   const std::string& prefix) const {
  std::vector<ValidationError> errors;
  control::ControllerSpec copy = spec;
  const auto blocks = control::GainBlocks(&copy);
  std::vector<std::pair<std::string, int>> used;
  for (const Parameter& p : parameters_) {
    const std::string path = prefix + p.block;
    const control::GainBlock* b = Find(blocks, p.block);
    if (b == nullptr) {
      std::string valid;
      for (const auto& bb : blocks) valid += (valid.empty() ? "" : ", ") + bb.name;
      errors.push_back({.key_path = path, .message = "no gain '" + p.block + "' in controller '" +
                                                     spec.type + "'; valid choices are: " + valid});
      continue;
    }
    if (p.components.empty()) {
      errors.push_back({.key_path = path, .message = "a parameter must set at least one entry"});
    }
    for (int c : p.components) {
      if (c < 0 || c >= b->size) {
        errors.push_back({.key_path = path, .message = "entry " + std::to_string(c) +
                                                       " out of range for a gain of size " +
                                                       std::to_string(b->size)});
      } else if (std::find(used.begin(), used.end(), std::make_pair(p.block, c)) != used.end()) {
        errors.push_back({.key_path = path, .message = "entry " + std::to_string(c) +
                                                       " is tuned by two parameters"});
      } else {
        used.emplace_back(p.block, c);
      }
    }
    if (!(std::isfinite(p.min) && std::isfinite(p.max) && p.min < p.max)) {
      errors.push_back({.key_path = path, .message = "expected finite bounds with min < max"});
    } else if (p.log && !(p.min > 0.0)) {
      errors.push_back({.key_path = path + ".min", .message = "a log scale needs min > 0"});
    }
  }
  return errors;
}

}  // namespace quadtune::tune
