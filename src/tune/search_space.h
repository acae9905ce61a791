// SearchSpace: the tuned parameters as a vector. Each parameter sets one or more gain entries
// (ties: e.g. k11 = k12), has a box [min, max] and a linear or log scale. Optimisers work on
// u in [0, 1]^n: x = min + u (max - min), or x = min (max/min)^u on a log scale.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/errors.h"
#include "control/controller_spec.h"

namespace quadtune::tune {

struct Parameter {
  std::string name;            ///< e.g. "K1[0,1]" — block and the components it sets.
  std::string block;           ///< Gain block, e.g. "K1".
  std::vector<int> components; ///< Entries of the block set by this parameter.
  double min = 0.0, max = 1.0; ///< Box, min < max (min > 0 on a log scale).
  bool log = false;
  bool operator==(const Parameter&) const = default;
};

class SearchSpace {
 public:
  SearchSpace() = default;
  explicit SearchSpace(std::vector<Parameter> parameters) : parameters_(std::move(parameters)) {}

  [[nodiscard]] int size() const { return static_cast<int>(parameters_.size()); }
  [[nodiscard]] const std::vector<Parameter>& parameters() const { return parameters_; }

  /// u in [0,1]^n -> physical values, and back (clamped to the box).
  [[nodiscard]] Eigen::VectorXd ToPhysical(const Eigen::VectorXd& u) const;
  [[nodiscard]] Eigen::VectorXd ToUnit(const Eigen::VectorXd& x) const;

  /// Writes physical values x into the gains of `spec` (tied entries get the same value).
  void Apply(const Eigen::VectorXd& x, control::ControllerSpec* spec) const;
  /// Reads the parameters from `spec` (a tied parameter reads its first component).
  [[nodiscard]] Eigen::VectorXd Extract(const control::ControllerSpec& spec) const;

  /// Unknown blocks or components, empty boxes, non-positive log bounds.
  [[nodiscard]] std::vector<ValidationError> Validate(const control::ControllerSpec& spec,
                                                      const std::string& prefix) const;

  bool operator==(const SearchSpace&) const = default;

 private:
  std::vector<Parameter> parameters_;
};

}  // namespace quadtune::tune
