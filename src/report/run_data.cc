#include "report/run_data.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/errors.h"
#include "control/controller_spec.h"
#include "cost/run.h"
#include "sim/trace.h"

namespace quadtune::report {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p.string() + ": cannot read the file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

ordered_json ReadJson(const fs::path& p) {
  const std::string text = ReadText(p);
  try {
    return ordered_json::parse(text);
  } catch (const ordered_json::parse_error& e) {
    throw InputError(p.string() + ": not valid JSON: " + e.what());
  }
}

/// Simulates the first scenario of `p` with `spec` and returns its trace.
TraceTable SimulateTrace(const problem::Problem& p, const control::ControllerSpec& spec) {
  const scenario::Scenario& s = p.scenarios.front();
  const auto controller = control::MakeController(spec, p.airframe);
  const std::int64_t decimation =
      std::max<std::int64_t>(1, std::llround(p.output.trace_period / p.simulation.sample_period));
  const cost::RunOutput run =
      cost::RunScenario(p.airframe, *controller, s, p.simulation, p.metrics, decimation);
  model::Airframe plant = p.airframe;
  plant.m *= s.mass_scale;
  std::ostringstream csv;
  sim::WriteTraceCsv(run.trace, plant, csv);
  TraceTable t = ParseTraceCsv(csv.str(), "<simulated>");
  t.scenario = s.name;
  return t;
}

}  // namespace

const std::vector<double>* TraceTable::Column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (columns[i] == name) return &data[i];
  }
  return nullptr;
}

TraceTable ParseTraceCsv(const std::string& text, const std::string& file) {
  TraceTable t;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw InputError(file + ": empty trace (no header row)");
  {
    std::stringstream h(line);
    std::string name;
    while (std::getline(h, name, ',')) {
      if (!name.empty() && name.back() == '\r') name.pop_back();
      t.columns.push_back(name);
    }
  }
  t.data.assign(t.columns.size(), {});
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const char* p = line.c_str();
    for (std::size_t c = 0; c < t.columns.size(); ++c) {
      char* end = nullptr;
      const double v = std::strtod(p, &end);
      if (end == p) {
        throw InputError(file + ":" + std::to_string(row) + ": column " + t.columns[c] +
                         ": expected a number");
      }
      t.data[c].push_back(v);
      p = end;
      if (*p == ',') ++p;
    }
  }
  return t;
}

control::ControllerSpec GainsFromJson(const control::ControllerSpec& base,
                                      const ordered_json& gains) {
  control::ControllerSpec spec = base;
  for (const auto& b : control::GainBlocks(&spec)) {
    if (!gains.contains(b.name)) continue;
    const auto& v = gains[b.name];
    if (v.is_number() && b.size == 1) {
      b.data[0] = v.get<double>();
    } else if (v.is_array() && static_cast<int>(v.size()) == b.size) {
      for (int i = 0; i < b.size; ++i) {
        if (v[static_cast<std::size_t>(i)].is_number()) b.data[i] = v[static_cast<std::size_t>(i)].get<double>();
      }
    }
  }
  return spec;
}

RunData LoadRun(const std::string& dir, bool simulate) {
  RunData r;
  r.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a run directory (does not exist)");
  const fs::path d(dir);
  if (fs::exists(d / "problem.yaml")) {
    r.problem = problem::LoadProblemFile((d / "problem.yaml").string());
    r.inputs.push_back("problem.yaml");
  } else {
    r.notes.push_back("problem.yaml is missing: the problem, goals and figures cannot be shown");
  }
  for (const char* name : {"metrics.json", "tune.json", "certificate.json"}) {
    if (!fs::exists(d / name)) continue;
    ordered_json j = ReadJson(d / name);
    if (!j.is_object()) throw InputError((d / name).string() + ": expected a JSON object");
    r.inputs.push_back(name);
    if (std::string(name) == "metrics.json") r.metrics = std::move(j);
    if (std::string(name) == "tune.json") r.tune = std::move(j);
    if (std::string(name) == "certificate.json") r.certificate = std::move(j);
  }
  const bool tuned = !r.tune.is_null();
  if (fs::exists(d / "trace.csv")) {
    TraceTable t = ParseTraceCsv(ReadText(d / "trace.csv"), (d / "trace.csv").string());
    t.label = tuned ? "tuned" : "run";
    t.source = "trace.csv";
    if (r.problem && !r.problem->scenarios.empty()) t.scenario = r.problem->scenarios.front().name;
    if (!r.metrics.is_null() && r.metrics.contains("scenario") && r.metrics["scenario"].is_string()) {
      t.scenario = r.metrics["scenario"].get<std::string>();
    }
    r.traces.push_back(std::move(t));
    r.inputs.push_back("trace.csv");
  } else if (simulate && r.problem && !r.problem->scenarios.empty()) {
    TraceTable t = SimulateTrace(*r.problem, r.problem->controller);
    t.label = tuned ? "tuned" : "run";
    t.source = "re-simulated by the report from problem.yaml (the run wrote no trace.csv)";
    r.traces.push_back(std::move(t));
  }
  if (simulate && tuned && r.problem && !r.problem->scenarios.empty() &&
      r.tune.contains("initial_gains") && r.tune["initial_gains"].is_object()) {
    const control::ControllerSpec initial =
        GainsFromJson(r.problem->controller, r.tune["initial_gains"]);
    TraceTable t = SimulateTrace(*r.problem, initial);
    t.label = "initial";
    t.source = "simulated by the report from problem.yaml with tune.json initial_gains";
    r.traces.push_back(std::move(t));
  }
  if (r.traces.empty() && r.problem) {
    r.notes.push_back("no trace.csv in the run: the time-response figures are left out");
  }
  return r;
}

}  // namespace quadtune::report
