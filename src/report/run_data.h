// RunData: what a run directory holds, read for the report: the resolved problem
// (problem.yaml), metrics.json, tune.json, certificate.json and the traces (trace.csv, or
// runs re-simulated from problem.yaml when the run wrote none, as `quadtune tune` does).
// A `quadtune reproduce` directory (it has reproduce.json) is read differently: the problem
// from dob_dsc_problem.yaml, the metrics from dob_dsc_metrics.json (RB-SMC's from
// rb_smc_metrics.json), and the traces of both controllers for every scenario they ran
// (dob_dsc_trace.csv, rb_smc_trace.csv for the first; <prefix>_trace_<scenario>.csv for the
// others). Internal to report/ (and its tests).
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
  std::string controller;  ///< Controller type ("dob_dsc", "rb_smc"), "" when unknown.
  std::vector<std::string> columns;
  std::vector<std::vector<double>> data;  ///< data[c][row].

  /// The column named `name`, or nullptr.
  [[nodiscard]] const std::vector<double>* Column(const std::string& name) const;
  [[nodiscard]] std::size_t rows() const { return data.empty() ? 0 : data.front().size(); }
};

/// Parses trace.csv text; throws InputError naming `file` on a malformed file.
[[nodiscard]] TraceTable ParseTraceCsv(const std::string& text, const std::string& file);

/// V_T(t) and ||p - p_r||(t) of one refutation run of verify (lyapunov.csv).
struct LyapunovRun {
  std::string scenario;
  std::vector<double> t, V_T, e_p;
};

/// Parses lyapunov.csv text (comment lines start with '#'; header scenario,t_s,V_T,e_p_m);
/// throws InputError naming `file` and the line on a malformed file.
[[nodiscard]] std::vector<LyapunovRun> ParseLyapunovCsv(const std::string& text,
                                                        const std::string& file);

/// One evaluation of a tune, as its journal (journal.jsonl) records it.
struct Trial {
  int start = 0, index = 0, stage = 0;  ///< start -1: the initial point.
  std::vector<double> u;                ///< The point in the unit box of the search space.
  double cost = 0.0;                    ///< NaN when not finite (a failed run).
  bool feasible = false;
  double violation = 0.0;               ///< max(0, largest constraint): how far from feasible.
};

/// The records of journal text (tune/journal.h's format), in (start, index) order, the same for
/// any thread count; header, resume markers, torn lines and records with out-of-range fields
/// are skipped: the report shows what a journal holds, and tune itself refuses a bad one.
[[nodiscard]] std::vector<Trial> ParseTrials(const std::string& text);

struct RunData {
  std::string dir;
  std::vector<std::string> inputs;  ///< Files of the run the report read.
  std::optional<problem::Problem> problem;
  nlohmann::ordered_json metrics;      ///< null when absent.
  nlohmann::ordered_json tune;         ///< null when absent.
  nlohmann::ordered_json certificate;  ///< null when absent.
  /// certificate_quadratic.json (verify --theorem quadratic); null when absent.
  nlohmann::ordered_json quadratic_certificate;
  nlohmann::ordered_json certify_map;  ///< certify_map.json (quadtune certify-map); null when absent.
  /// quadtune stress / guarantee results: the run's own stress.json / guarantee.json, else
  /// those of its stress/ and guarantee/ subdirectories (`quadtune stress P --gains
  /// RUN/gains.yaml --out RUN/stress`); null when absent. `*_file` is where each was read.
  nlohmann::ordered_json stress, guarantee;
  std::string stress_file, guarantee_file;
  std::vector<LyapunovRun> lyapunov;   ///< lyapunov.csv of verify (empty when absent).
  /// A reproduce run: reproduce.json (null for other runs), RB-SMC's metrics
  /// (rb_smc_metrics.json) and resolved problem with its tuned gains (rb_smc_problem.yaml).
  /// `problem` and `metrics` are DOB-DSC's then.
  nlohmann::ordered_json reproduce;
  nlohmann::ordered_json rb_smc_metrics;
  std::optional<problem::Problem> rb_smc_problem;
  /// Primary first (the run's gains), then "initial". A reproduce run: per scenario (the
  /// order of dob_dsc_metrics.json), "DOB-DSC" then "RB-SMC".
  std::vector<TraceTable> traces;
  std::vector<Trial> trials;           ///< A tune's journal.jsonl (empty when absent).
  std::vector<std::string> notes;      ///< What the report could not use, and why.
};

/// Reads `dir`. A missing file leaves its part empty (with a note where the report misses
/// it); a malformed one throws InputError. With `simulate`, a run without trace.csv (tune) is
/// re-simulated from problem.yaml, and a tuned run's initial gains too, so that both can be
/// plotted. A reproduce run is never re-simulated: it wrote every trace it has.
[[nodiscard]] RunData LoadRun(const std::string& dir, bool simulate);

/// The problem's gains replaced by a JSON gains object ({"K1": [..], ..., "eps2": x}).
[[nodiscard]] control::ControllerSpec GainsFromJson(const control::ControllerSpec& base,
                                                    const nlohmann::ordered_json& gains);

}  // namespace quadtune::report
