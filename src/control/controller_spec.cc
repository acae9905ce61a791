#include "control/controller_spec.h"

namespace quadtune::control {

std::vector<GainBlock> GainBlocks(ControllerSpec* spec) {
  if (spec->type == "dob_dsc") {
    DobDscGains& g = spec->dob_dsc;
    return {{"K1", g.K1.data(), 3},           {"K2", g.K2.data(), 3},
            {"K3", g.K3.data(), 3},           {"L1", g.L1.data(), 3},
            {"L2", g.L2.data(), 3},           {"Gamma_p", g.Gamma_p.data(), 3},
            {"Gamma1", g.Gamma1.data(), 2},   {"Gamma2", g.Gamma2.data(), 3},
            {"eps2", &g.eps2, 1}};
  }
  if (spec->type == "rb_smc") {
    RbSmcGains& g = spec->rb_smc;
    return {{"l1", g.l1.data(), 3},         {"l2", g.l2.data(), 3},
            {"eta", g.eta.data(), 3},       {"delta_p", &g.delta_p, 1},
            {"c", g.c.data(), 3},           {"eps", g.eps.data(), 3},
            {"k", g.k.data(), 3},           {"delta_a", &g.delta_a, 1},
            {"omega_n", &g.omega_n, 1},     {"zeta", &g.zeta, 1}};
  }
  return {};
}

std::vector<ValidationError> ValidateGains(const ControllerSpec& spec, const std::string& prefix) {
  if (spec.type == "dob_dsc") return spec.dob_dsc.Validate(prefix);
  if (spec.type == "rb_smc") return spec.rb_smc.Validate(prefix);
  return {{.key_path = prefix, .message = "unknown controller type '" + spec.type + "'"}};
}

std::unique_ptr<Controller> MakeController(const ControllerSpec& spec,
                                           const model::Airframe& airframe) {
  if (spec.type == "dob_dsc") return std::make_unique<DobDscController>(spec.dob_dsc, airframe);
  if (spec.type == "rb_smc") return std::make_unique<RbSmcController>(spec.rb_smc, airframe);
  throw InputError("controller.type: unknown controller '" + spec.type + "'");
}

}  // namespace quadtune::control
