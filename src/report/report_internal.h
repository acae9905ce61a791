// The report built in memory, before it is written: for tests and for WriteRunReport.
// Internal to report/ (and its tests).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "report/report.h"

namespace quadtune::report {

struct BuiltReport {
  std::string html, markdown, json;
  std::vector<std::pair<std::string, std::string>> figures;  ///< (file name, SVG).
  std::string verdict;
  std::vector<std::string> notes;
};

/// Reads the run and builds the report; throws InputError like WriteRunReport. Writes nothing.
[[nodiscard]] BuiltReport BuildReport(const std::string& run_dir, const ReportContext& context);

}  // namespace quadtune::report
