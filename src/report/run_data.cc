#include "report/run_data.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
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

/// Simulates scenario `index` of `p` with `spec` and returns its trace.
TraceTable SimulateTrace(const problem::Problem& p, const control::ControllerSpec& spec,
                         std::size_t index = 0) {
  const scenario::Scenario& s = p.scenarios.at(index);
  const auto controller = control::MakeController(spec, p.airframe);
  const std::int64_t decimation =
      std::max<std::int64_t>(1, std::llround(p.output.trace_period / p.simulation.sample_period));
  const cost::RunOutput run =
      cost::RunScenario(p.airframe, *controller, s, p.simulation, p.metrics, decimation);
  const model::Airframe plant = scenario::PlantAirframe(p.airframe, s);
  std::ostringstream csv;
  sim::WriteTraceCsv(run.trace, plant, csv);
  TraceTable t = ParseTraceCsv(csv.str(), "<simulated>");
  t.scenario = s.name;
  t.controller = spec.type;
  return t;
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

}  // namespace

std::vector<LyapunovRun> ParseLyapunovCsv(const std::string& text, const std::string& file) {
  std::vector<LyapunovRun> runs;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool header = false;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (!header) {
      if (line != "scenario,t_s,V_T,e_p_m") {
        throw InputError(file + ":" + std::to_string(line_no) +
                         ": expected the header 'scenario,t_s,V_T,e_p_m', got '" + line + "'");
      }
      header = true;
      continue;
    }
    const std::size_t c1 = line.rfind(',');
    const std::size_t c2 = c1 == std::string::npos || c1 == 0 ? std::string::npos : line.rfind(',', c1 - 1);
    const std::size_t c3 = c2 == std::string::npos || c2 == 0 ? std::string::npos : line.rfind(',', c2 - 1);
    if (c3 == std::string::npos) {
      throw InputError(file + ":" + std::to_string(line_no) +
                       ": expected 4 comma-separated fields (scenario,t_s,V_T,e_p_m)");
    }
    double v[3];
    const std::string fields[3] = {line.substr(c3 + 1, c2 - c3 - 1), line.substr(c2 + 1, c1 - c2 - 1),
                                   line.substr(c1 + 1)};
    for (int i = 0; i < 3; ++i) {
      char* end = nullptr;
      v[i] = std::strtod(fields[i].c_str(), &end);
      if (fields[i].empty() || end != fields[i].c_str() + fields[i].size()) {
        throw InputError(file + ":" + std::to_string(line_no) + ": expected a number, got '" +
                         fields[i] + "'");
      }
    }
    const std::string scenario = line.substr(0, c3);
    if (runs.empty() || runs.back().scenario != scenario) runs.push_back({scenario, {}, {}, {}});
    runs.back().t.push_back(v[0]);
    runs.back().V_T.push_back(v[1]);
    runs.back().e_p.push_back(v[2]);
  }
  if (!header) throw InputError(file + ": expected the header 'scenario,t_s,V_T,e_p_m'");
  return runs;
}

namespace {

/// Reads a JSON object file if it is there (null otherwise); records it in r->inputs.
ordered_json ReadObjectIfThere(const fs::path& d, const std::string& name, RunData* r) {
  if (!fs::exists(d / name)) return nullptr;
  ordered_json j = ReadJson(d / name);
  if (!j.is_object()) throw InputError((d / name).string() + ": expected a JSON object");
  r->inputs.push_back(name);
  return j;
}

/// The scenario names of a metrics.json, in its order (empty when it has none).
std::vector<std::string> ScenarioNames(const ordered_json& metrics) {
  std::vector<std::string> names;
  if (!metrics.is_object()) return names;
  const auto it = metrics.find("scenarios");
  if (it == metrics.end() || !it->is_array()) return names;
  for (const auto& s : *it) {
    if (s.is_object() && s.contains("scenario") && s["scenario"].is_string()) {
      names.push_back(s["scenario"].get<std::string>());
    }
  }
  return names;
}

/// A reproduce directory (see the file comment of run_data.h).
void LoadReproduceRun(const fs::path& d, RunData* r) {
  r->reproduce = ReadJson(d / "reproduce.json");
  if (!r->reproduce.is_object()) throw InputError((d / "reproduce.json").string() + ": expected a JSON object");
  r->inputs.push_back("reproduce.json");
  if (fs::exists(d / "dob_dsc_problem.yaml")) {
    r->problem = problem::LoadProblemFile((d / "dob_dsc_problem.yaml").string());
    r->inputs.push_back("dob_dsc_problem.yaml");
  } else {
    r->notes.push_back("dob_dsc_problem.yaml is missing: the problem and DOB-DSC's gains cannot be shown");
  }
  if (fs::exists(d / "rb_smc_problem.yaml")) {
    r->rb_smc_problem = problem::LoadProblemFile((d / "rb_smc_problem.yaml").string());
    r->inputs.push_back("rb_smc_problem.yaml");
  } else {
    r->notes.push_back("rb_smc_problem.yaml is missing: RB-SMC's tuned gains cannot be shown "
                       "(rb_smc_gains.yaml holds them too)");
  }
  r->metrics = ReadObjectIfThere(d, "dob_dsc_metrics.json", r);
  if (r->metrics.is_null()) {
    r->notes.push_back("dob_dsc_metrics.json is missing: DOB-DSC's metrics are left out of the results table");
  }
  r->rb_smc_metrics = ReadObjectIfThere(d, "rb_smc_metrics.json", r);
  if (r->rb_smc_metrics.is_null()) {
    r->notes.push_back("rb_smc_metrics.json is missing: RB-SMC's metrics are left out of the results table");
  }
  struct Controller {
    std::string prefix, label, type;
    std::vector<std::string> scenarios;  // In the order of its metrics: [0] is <prefix>_trace.csv.
  };
  std::vector<Controller> controllers = {{"dob_dsc", "DOB-DSC", "dob_dsc", ScenarioNames(r->metrics)},
                                         {"rb_smc", "RB-SMC", "rb_smc", ScenarioNames(r->rb_smc_metrics)}};
  // Without metrics the file names say which scenarios there are: <prefix>_trace.csv is the
  // first ("nominal", as quadtune reproduce runs it), <prefix>_trace_<name>.csv the others.
  for (auto& c : controllers) {
    if (!c.scenarios.empty()) continue;
    c.scenarios.push_back("nominal");
    std::set<std::string> others;
    std::error_code ec;
    const std::string head = c.prefix + "_trace_";
    for (const auto& e : fs::directory_iterator(d, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > head.size() + 4 && name.rfind(head, 0) == 0 && e.path().extension() == ".csv") {
        others.insert(name.substr(head.size(), name.size() - head.size() - 4));
      }
    }
    c.scenarios.insert(c.scenarios.end(), others.begin(), others.end());
  }
  // Scenarios in DOB-DSC's order, then any only RB-SMC ran.
  std::vector<std::string> order;
  for (const auto& c : controllers) {
    for (const auto& s : c.scenarios) {
      if (std::find(order.begin(), order.end(), s) == order.end()) order.push_back(s);
    }
  }
  for (const auto& scenario : order) {
    std::vector<std::string> missing;
    for (const auto& c : controllers) {
      const auto at = std::find(c.scenarios.begin(), c.scenarios.end(), scenario);
      const std::string file = at == c.scenarios.begin() ? c.prefix + "_trace.csv"
                                                          : c.prefix + "_trace_" + scenario + ".csv";
      if (at == c.scenarios.end() || !fs::exists(d / file)) {
        missing.push_back(c.label + " (" + (at == c.scenarios.end() ? "did not run it" : file + " is missing") + ")");
        continue;
      }
      TraceTable t = ParseTraceCsv(ReadText(d / file), (d / file).string());
      t.label = c.label;
      t.source = file;
      t.scenario = scenario;
      t.controller = c.type;
      r->traces.push_back(std::move(t));
      r->inputs.push_back(file);
    }
    if (!missing.empty()) {
      r->notes.push_back("no trace of scenario " + scenario + " for " + Join(missing, ", ") +
                         (missing.size() == controllers.size()
                              ? ": it has no figures"
                              : ": its figures show the other controller alone"));
    }
  }
  if (r->traces.empty()) {
    r->notes.push_back("no trace in the run (dob_dsc_trace.csv, rb_smc_trace.csv): the time-response figures are left out");
  }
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

std::vector<Trial> ParseTrials(const std::string& text) {
  std::vector<Trial> trials;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const ordered_json j = ordered_json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("start") || !j.contains("u")) continue;
    try {
      // Integers in int's range only (a float or a huge number is not a record of this format).
      const auto integer = [&j](const char* key, int* out) {
        const auto& v = j.at(key);
        if (!v.is_number_integer()) return false;
        const long long x = v.get<long long>();
        if (x < -1'000'000'000LL || x > 1'000'000'000LL) return false;
        *out = static_cast<int>(x);
        return true;
      };
      Trial t;
      if (!integer("start", &t.start) || !integer("index", &t.index) || !integer("stage", &t.stage)) continue;
      t.u = j.at("u").get<std::vector<double>>();
      t.cost = j.at("cost").is_number() ? j.at("cost").get<double>() : std::nan("");
      t.feasible = j.at("feasible").get<bool>();
      if (j.contains("constraints") && j.at("constraints").is_array()) {
        for (const auto& c : j.at("constraints")) {
          // A null constraint is a non-finite one: a run that failed.
          t.violation = std::max(t.violation, c.is_number() ? c.get<double>() : INFINITY);
        }
      }
      trials.push_back(std::move(t));
    } catch (const ordered_json::exception&) {
      continue;  // not a record of this format
    }
  }
  // In (start, index) order, not the journal's: parallel starts append in the order they finish,
  // which depends on the thread count.
  std::stable_sort(trials.begin(), trials.end(), [](const Trial& a, const Trial& b) {
    return a.start != b.start ? a.start < b.start : a.index < b.index;
  });
  return trials;
}

RunData LoadRun(const std::string& dir, bool simulate) {
  RunData r;
  r.dir = dir;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(dir + ": not a run directory (does not exist)");
  const fs::path d(dir);
  if (fs::exists(d / "reproduce.json")) {
    LoadReproduceRun(d, &r);
    return r;
  }
  if (fs::exists(d / "problem.yaml")) {
    r.problem = problem::LoadProblemFile((d / "problem.yaml").string());
    r.inputs.push_back("problem.yaml");
  } else {
    r.notes.push_back("problem.yaml is missing: the problem, goals and figures cannot be shown");
  }
  for (const char* name :
       {"metrics.json", "tune.json", "certificate.json", "certificate_quadratic.json",
        "certify_map.json"}) {
    if (!fs::exists(d / name)) continue;
    ordered_json j = ReadJson(d / name);
    if (!j.is_object()) throw InputError((d / name).string() + ": expected a JSON object");
    r.inputs.push_back(name);
    if (std::string(name) == "metrics.json") r.metrics = std::move(j);
    if (std::string(name) == "tune.json") r.tune = std::move(j);
    if (std::string(name) == "certificate.json") r.certificate = std::move(j);
    if (std::string(name) == "certificate_quadratic.json") r.quadratic_certificate = std::move(j);
    if (std::string(name) == "certify_map.json") r.certify_map = std::move(j);
  }
  for (const char* kind : {"stress", "guarantee"}) {
    const std::string file = std::string(kind) + ".json";
    for (const fs::path& f : {d / file, d / kind / file}) {
      if (!fs::exists(f)) continue;
      ordered_json j = ReadJson(f);
      if (!j.is_object()) throw InputError(f.string() + ": expected a JSON object");
      const std::string rel = fs::relative(f, d).string();
      r.inputs.push_back(rel);
      (std::string(kind) == "stress" ? r.stress : r.guarantee) = std::move(j);
      (std::string(kind) == "stress" ? r.stress_file : r.guarantee_file) = rel;
      break;
    }
  }
  if (r.inputs.empty()) {
    throw InputError(dir + ": not a run directory: it holds none of problem.yaml, metrics.json, "
                           "tune.json, certificate.json, certificate_quadratic.json, "
                           "certify_map.json, stress.json, guarantee.json, reproduce.json");
  }
  if (!r.certificate.is_null() && fs::exists(d / "lyapunov.csv")) {
    r.lyapunov = ParseLyapunovCsv(ReadText(d / "lyapunov.csv"), (d / "lyapunov.csv").string());
    r.inputs.push_back("lyapunov.csv");
  }
  const bool tuned = !r.tune.is_null();
  if (tuned && fs::exists(d / "journal.jsonl")) {
    r.trials = ParseTrials(ReadText(d / "journal.jsonl"));
    r.inputs.push_back("journal.jsonl");
  }
  // Every scenario's trace: trace.csv is the first scenario's, trace_<name>.csv the others'
  // (simulate and tune write them all). A scenario without its file is re-simulated when
  // `simulate` allows, so that a run of an older quadtune still shows every scenario.
  // The run's scenarios in the order of its metrics.json (a simulate --scenario run holds one),
  // else the problem's.
  std::vector<std::string> names;
  if (r.metrics.contains("scenarios") && r.metrics["scenarios"].is_array()) {
    for (const auto& m : r.metrics["scenarios"]) {
      if (m.is_object() && m.contains("scenario") && m["scenario"].is_string()) names.push_back(m["scenario"].get<std::string>());
    }
  }
  if (names.empty() && r.problem) {
    for (const auto& sc : r.problem->scenarios) names.push_back(sc.name);
  }
  if (names.empty()) names.emplace_back();
  const auto index_in_problem = [&r](const std::string& name) -> std::optional<std::size_t> {
    if (!r.problem) return std::nullopt;
    for (std::size_t k = 0; k < r.problem->scenarios.size(); ++k) {
      if (r.problem->scenarios[k].name == name) return k;
    }
    return std::nullopt;
  };
  const bool assurance_run = fs::exists(d / "stress.json") || fs::exists(d / "guarantee.json");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string file = i == 0 ? "trace.csv" : "trace_" + names[i] + ".csv";
    const std::optional<std::size_t> k = index_in_problem(names[i]);
    if (fs::exists(d / file)) {
      TraceTable t = ParseTraceCsv(ReadText(d / file), (d / file).string());
      t.label = tuned ? "tuned" : "run";
      t.source = file;
      if (r.problem) t.controller = r.problem->controller.type;
      t.scenario = names[i];
      r.traces.push_back(std::move(t));
      r.inputs.push_back(file);
    } else if (simulate && k) {
      TraceTable t = SimulateTrace(*r.problem, r.problem->controller, *k);
      t.label = tuned ? "tuned" : "run";
      t.source = "re-simulated by the report from problem.yaml (the run wrote no " + file + ")";
      r.traces.push_back(std::move(t));
    }
  }
  if (simulate && tuned && r.problem && r.tune.contains("initial_gains") && r.tune["initial_gains"].is_object()) {
    const control::ControllerSpec initial =
        GainsFromJson(r.problem->controller, r.tune["initial_gains"]);
    for (const std::string& name : names) {
      const std::optional<std::size_t> k = index_in_problem(name);
      if (!k) continue;
      TraceTable t = SimulateTrace(*r.problem, initial, *k);
      t.label = "initial";
      t.source = "simulated by the report from problem.yaml with tune.json initial_gains";
      r.traces.push_back(std::move(t));
    }
  }
  // A stress or guarantee run: its problem.yaml and trace.csv are the worst member's; the
  // nominal member (nominal.yaml: the problem as written, same gains) is overlaid.
  if (assurance_run) {
    for (TraceTable& t : r.traces) t.label = "worst member";
  }
  if (assurance_run && simulate && fs::exists(d / "nominal.yaml")) {
    const problem::Problem nominal = problem::LoadProblemFile((d / "nominal.yaml").string());
    if (!nominal.scenarios.empty()) {
      TraceTable t = SimulateTrace(nominal, nominal.controller);
      t.label = "nominal member";
      t.source = "simulated by the report from nominal.yaml (the problem as written)";
      r.traces.push_back(std::move(t));
      r.inputs.push_back("nominal.yaml");
    }
  }
  if (r.traces.empty() && r.problem) {
    r.notes.push_back("no trace.csv in the run: the time-response figures are left out");
  }
  return r;
}

}  // namespace quadtune::report
