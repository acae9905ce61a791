#include "app/pareto.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "problem/problem.h"

namespace quadtune::app {
namespace {

using nlohmann::json;

/// tune.json is a few MB at most (history is not stored in it); a larger file is not ours.
constexpr std::uintmax_t kMaxTuneJsonBytes = 256u << 20;

double NumberAt(const json& point, const std::string& key, const std::string& where) {
  const auto it = point.find(key);
  if (it == point.end() || !it->is_number()) throw InputError(where + "." + key + ": expected a number");
  return it->get<double>();
}

std::optional<double> OptionalNumberAt(const json& point, const std::string& key, const std::string& where) {
  const auto it = point.find(key);
  if (it == point.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) throw InputError(where + "." + key + ": expected a number or null");
  return it->get<double>();
}

}  // namespace

std::vector<ParetoPoint> ReadParetoFront(const std::string& run_dir) {
  const std::filesystem::path file = std::filesystem::path(run_dir) / "tune.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw InputError(file.string() + ": no tune.json: '" + run_dir + "' is not a tune run directory");
  }
  if (std::filesystem::file_size(file, ec) > kMaxTuneJsonBytes) {
    throw InputError(file.string() + ": larger than a tune.json can be");
  }
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  const json j = json::parse(text.str(), nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) throw InputError(file.string() + ": not JSON");
  const auto type = j.find("controller");
  const auto front = j.find("pareto");
  if (type == j.end() || !type->is_string() || front == j.end() || !front->is_array()) {
    throw InputError(file.string() + ": expected the keys controller (a string) and pareto (a list): not a tune.json");
  }
  std::vector<ParetoPoint> out;
  for (std::size_t k = 0; k < front->size(); ++k) {
    const json& point = (*front)[k];
    const std::string where = file.string() + ": pareto[" + std::to_string(k) + "]";
    if (!point.is_object()) throw InputError(where + ": expected an object");
    ParetoPoint p;
    p.rmse_steady = NumberAt(point, "rmse_steady", where);
    p.torque_abs_max = NumberAt(point, "torque_abs_max", where);
    p.thrust_max = NumberAt(point, "thrust_max", where);
    p.mu_0 = OptionalNumberAt(point, "mu_0", where);
    p.cost = OptionalNumberAt(point, "cost", where);
    const auto gains = point.find("gains");
    if (gains == point.end() || !gains->is_object()) throw InputError(where + ".gains: expected a map");
    // A gains file is YAML and JSON is YAML: the gains go through the gains-file loader, so
    // they are checked exactly as a hand-written file would be.
    const std::string yaml = "controller: {\"type\": " + json(*type).dump() + ", \"gains\": " + gains->dump() + "}\n";
    p.gains = problem::LoadGainsString(yaml, where + ".gains");
    out.push_back(std::move(p));
  }
  return out;
}

int LeastCostPoint(const std::vector<ParetoPoint>& front) {
  int best = -1;
  for (std::size_t k = 0; k < front.size(); ++k) {
    if (front[k].cost && (best < 0 || *front[k].cost < *front[static_cast<std::size_t>(best)].cost)) {
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace quadtune::app
