// ControllerSpec: which closed-loop law and its gains, as a value (what a problem or gains file
// says), and the factory that builds the law from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/errors.h"
#include "control/controller.h"
#include "control/dob_dsc_controller.h"
#include "model/airframe.h"

namespace quadtune::control {

struct ControllerSpec {
  std::string type = "dob_dsc";  ///< "dob_dsc".
  DobDscGains dob_dsc;           ///< Gains when type == "dob_dsc".
  bool operator==(const ControllerSpec&) const = default;
};

/// The controller `spec` describes, with `airframe` as its model (m, J, g).
/// @throws InputError for an unknown type.
[[nodiscard]] std::unique_ptr<Controller> MakeController(const ControllerSpec& spec,
                                                         const model::Airframe& airframe);

}  // namespace quadtune::control
