#include "control/controller_spec.h"

namespace quadtune::control {

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec,
                                           const model::Airframe& airframe) {
  if (spec.type == "dob_dsc") return std::make_unique<DobDscController>(spec.dob_dsc, airframe);
  throw InputError("controller.type: unknown controller '" + spec.type + "'");
}

}  // namespace quadtune::control
