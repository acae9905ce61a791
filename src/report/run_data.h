// RunData: what a run directory holds, read for the report: the resolved problem
// (problem.yaml), metrics.json, tune.json, certificate.json and the traces (trace.csv, or
// runs re-simulated from problem.yaml when the run wrote none, as `quadtune tune` does).
// Internal to report/ (and its tests).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "problem/problem.h"

namespace quadtune::report {

/// One trace: the columns of trace.csv (sim::TraceColumns()).
struct TraceTable {
  std::string label;   ///< Legend name: "run", "tuned", "initial".
  std::string source;  ///< Where it came from, for the reader.
  std::string scenario;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;  ///< data[c][row].

  /// The column named `name`, or nullptr.
  [[nodiscard]] const std::vector<double>* Column(const std::string& name) const;
  [[nodiscard]] std::size_t rows() const { return data.empty() ? 0 : data.front().size(); }
};

/// Parses trace.csv text; throws InputError naming `file` on a malformed file.
[[nodiscard]] TraceTable ParseTraceCsv(const std::string& text, const std::string& file);

struct RunData {
  std::string dir;
  std::vector<std::string> inputs;  ///< Files of the run the report read.
  std::optional<problem::Problem> problem;
  nlohmann::ordered_json metrics;      ///< null when absent.
  nlohmann::ordered_json tune;         ///< null when absent.
  nlohmann::ordered_json certificate;  ///< null when absent.
  std::vector<TraceTable> traces;      ///< Primary first (the run's gains), then "initial".
  std::vector<std::string> notes;      ///< What the report could not use, and why.
};

/// Reads `dir`. A missing file leaves its part empty; a malformed one throws InputError.
/// With `simulate`, a run without trace.csv (tune) is re-simulated from problem.yaml, and a
/// tuned run's initial gains too, so that both can be plotted.
[[nodiscard]] RunData LoadRun(const std::string& dir, bool simulate);

/// The problem's gains replaced by a JSON gains object ({"K1": [..], ..., "eps2": x}).
[[nodiscard]] control::ControllerSpec GainsFromJson(const control::ControllerSpec& base,
                                                    const nlohmann::ordered_json& gains);

}  // namespace quadtune::report
