// Internal to problem/: the optional `uncertainty:` section of a problem file (an uncertainty
// class, assure/uncertainty.h; the schema is in docs/assurance.md).
#pragma once

#include <ostream>

#include "assure/uncertainty.h"
#include "problem/yaml_reader.h"

namespace quadtune::problem::internal {

/// Reads `uncertainty:`; `scenarios` are the problem's (already read) scenarios, which decide
/// how many per-sinusoid phase and per-step time parameters there are.
void ReadUncertainty(YamlReader& r, const YAML::Node& n, const std::string& path,
                     const std::vector<scenario::Scenario>& scenarios,
                     assure::UncertaintyClass* u);
void WriteUncertainty(std::ostream& o, const assure::UncertaintyClass& u);

}  // namespace quadtune::problem::internal
