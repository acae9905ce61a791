// Internal to problem/: the optional `tuning:` section of a problem file.
#pragma once

#include <ostream>

#include "problem/problem.h"
#include "problem/yaml_reader.h"

namespace quadtune::problem::internal {

/// Reads `tuning:`; `controller` is the already-read controller (gain names and sizes).
void ReadTuning(YamlReader& r, const YAML::Node& n, const std::string& path,
                const ControllerSpec& controller, TuningSpec* t);
void WriteTuning(std::ostream& o, const TuningSpec& t);

}  // namespace quadtune::problem::internal
