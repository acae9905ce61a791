// ControllerSpec: which closed-loop law and its gains, as a value (what a problem or gains file
// says), and the factory that builds the law from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/errors.h"
#include "control/controller.h"
#include "control/dob_dsc_controller.h"
#include "control/rb_smc_controller.h"
#include "model/airframe.h"

namespace quadtune::control {

struct ControllerSpec {
  std::string type = "dob_dsc";  ///< "dob_dsc" or "rb_smc".
  DobDscGains dob_dsc;           ///< Gains when type == "dob_dsc".
  RbSmcGains rb_smc;             ///< Gains and options when type == "rb_smc".
  bool operator==(const ControllerSpec&) const = default;
};

/// A named block of tunable gains inside a ControllerSpec (e.g. "K1", 3 numbers).
struct GainBlock {
  std::string name;
  double* data = nullptr;
  int size = 0;
};

/// The gain blocks of `spec`'s controller type, in a fixed order; pointers into `*spec`.
[[nodiscard]] std::vector<GainBlock> GainBlocks(ControllerSpec* spec);

/// Every invalid gain of `spec`, named under `prefix`.
[[nodiscard]] std::vector<ValidationError> ValidateGains(const ControllerSpec& spec,
                                                         const std::string& prefix);

/// The controller `spec` describes, with `airframe` as its model (m, J, g).
/// @throws InputError for an unknown type.
[[nodiscard]] std::unique_ptr<Controller> MakeController(const ControllerSpec& spec,
                                                         const model::Airframe& airframe);

}  // namespace quadtune::control
