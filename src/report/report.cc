#include "report/report.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/errors.h"
#include "control/controller_spec.h"
#include "control/rb_smc_controller.h"
#include "report/document.h"
#include "report/format.h"
#include "report/output_dir.h"
#include "report/plots.h"
#include "report/report_internal.h"
#include "report/step_response.h"
#include "cost/frequency_response.h"
#include "report/run_data.h"

namespace quadtune::report {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

/// A tuned goal value more than this (relative) above the initial gains' is "worse than
/// initial": above the integrators' relative tolerance (1e-5) by far, below any change a user
/// would care about.
constexpr double kWorseThanInitial = 0.01;

// ---------------------------------------------------------------------------------------------
// JSON access that never throws on a missing or null value.

const ordered_json& Null() {
  static const ordered_json n = nullptr;
  return n;
}

const ordered_json& At(const ordered_json& j, const std::string& key) {
  if (!j.is_object()) return Null();
  const auto it = j.find(key);
  return it == j.end() ? Null() : *it;
}

std::optional<double> NumAt(const ordered_json& j, const std::string& key) {
  const ordered_json& v = At(j, key);
  if (v.is_number()) return v.get<double>();
  return std::nullopt;
}

std::string StrAt(const ordered_json& j, const std::string& key, const std::string& def = "") {
  const ordered_json& v = At(j, key);
  return v.is_string() ? v.get<std::string>() : def;
}

bool BoolAt(const ordered_json& j, const std::string& key, bool def = false) {
  const ordered_json& v = At(j, key);
  return v.is_boolean() ? v.get<bool>() : def;
}

/// Formats an optional number, or "n/a (why)".
std::string Opt(const std::optional<double>& v, const std::string& why, int sig = 4) {
  if (v && std::isfinite(*v)) return Fmt(*v, sig);
  return why.empty() ? "n/a" : "n/a (" + why + ")";
}

/// "a, b, c" of a JSON array of numbers (null entries "n/a").
std::string VecText(const ordered_json& v, int sig = 4) {
  if (v.is_number()) return Fmt(v.get<double>(), sig);
  if (!v.is_array()) return "n/a";
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) {
    s += (i ? ", " : "") + (v[i].is_number() ? Fmt(v[i].get<double>(), sig) : std::string("n/a"));
  }
  return s;
}

/// The max over a number or an array of numbers; nullopt when none is a number.
std::optional<double> MaxOf(const ordered_json& v) {
  if (v.is_number()) return v.get<double>();
  if (!v.is_array()) return std::nullopt;
  std::optional<double> m;
  for (const auto& e : v) {
    if (e.is_number()) m = m ? std::max(*m, e.get<double>()) : e.get<double>();
  }
  return m;
}

std::string Join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string MetricUnit(const std::string& metric) {
  static const std::map<std::string, std::string> units = {
      {"rmse_steady", "m"},         {"err_max_steady", "m"},
      {"thrust_max", "N"},          {"thrust_min", "N"},
      {"thrust_rms", "N"},          {"torque_abs_max", "N m"},
      {"torque_rms", "N m"},        {"settling_time_attitude", "s"},
      {"tilt_max_deg", "deg"},      {"attitude_error_max", "rad"},
      {"sim_seconds", "s"},         {"dtilde_max_steady", "m/s^2"},
      {"tautilde_max_steady", "rad/s^2"}};
  const auto it = units.find(metric);
  return it == units.end() ? "" : it->second;
}

std::string WithUnit(const std::string& value, const std::string& metric) {
  const std::string u = MetricUnit(metric);
  if (u.empty() || value.rfind("n/a", 0) == 0) return value;
  return value + " " + u;
}

/// A goal metric of one scenario's metrics object (per-axis metrics: the max over axes), as
/// cost::GoalMetricValue computes it; nullopt if the run did not complete.
std::optional<double> GoalMetric(const ordered_json& m, const std::string& metric) {
  if (StrAt(m, "status") != "ok") return std::nullopt;
  return MaxOf(At(m, metric));
}

/// The first command token replaced by "quadtune" (argv[0] is the binary's path).
std::string CleanCommandLine(const std::string& line) {
  if (line.empty()) return line;
  const std::size_t space = line.find(' ');
  const std::string first = line.substr(0, space);
  if (fs::path(first).filename() == "quadtune") {
    return "quadtune" + (space == std::string::npos ? "" : line.substr(space));
  }
  return line;
}

Cell C(std::string text, Mark mark = Mark::kNone) { return {std::move(text), mark}; }

std::string Capitalised(std::string s) {
  if (!s.empty() && s[0] >= 'a' && s[0] <= 'z') s[0] = static_cast<char>(s[0] - 'a' + 'A');
  if (!s.empty() && s.back() != '.') s += '.';
  return s;
}

// ---------------------------------------------------------------------------------------------

struct Builder {
  const RunData& run;
  const ReportContext& ctx;
  std::string gnuplot;
  Document doc;
  ordered_json json;  // report.json
  std::vector<std::string> notes;
  std::vector<Figure> figures;  // Written beside the Markdown.

  // Convenience views.
  const problem::Problem* p = nullptr;
  std::vector<const ordered_json*> scenario_metrics;  // DOB-DSC's in a reproduce run.
  std::vector<const ordered_json*> rb_metrics;        // RB-SMC's in a reproduce run.
  bool tuned = false;
  bool certified_present = false;
  bool quadratic_present = false;  // certificate_quadratic.json
  bool reproduce_run = false;

  Builder(const RunData& r, const ReportContext& c, std::string gp)
      : run(r), ctx(c), gnuplot(std::move(gp)) {
    p = run.problem ? &*run.problem : nullptr;
    const ordered_json& list = At(run.metrics, "scenarios");
    if (list.is_array()) {
      for (const auto& s : list) scenario_metrics.push_back(&s);
    }
    const ordered_json& rb_list = At(run.rb_smc_metrics, "scenarios");
    if (rb_list.is_array()) {
      for (const auto& s : rb_list) rb_metrics.push_back(&s);
    }
    tuned = !run.tune.is_null();
    certified_present = !run.certificate.is_null();
    quadratic_present = !run.quadratic_certificate.is_null();
    reproduce_run = !run.reproduce.is_null();
  }

  std::string Kind() const {
    if (reproduce_run) return "reproduce";
    if (tuned) return "tune";
    if (!run.metrics.is_null()) return "simulate";
    if (certified_present || quadratic_present) return "verify";
    if (!run.certify_map.is_null()) return "certify-map";
    return "run";
  }

  std::string ProblemName() const {
    if (p) return p->name;
    for (const auto* j : {&run.tune, &run.metrics, &run.certificate}) {
      const std::string n = StrAt(*j, "problem");
      if (!n.empty()) return n;
    }
    return fs::path(run.dir).filename().string();
  }

  /// Why a metric of scenario `m` is missing.
  static std::string WhyMissing(const ordered_json& m) {
    const std::string status = StrAt(m, "status");
    if (status.empty()) return "not recorded";
    if (status != "ok") return "run stopped: " + status;
    return "undefined";
  }

  // -- Goals (from tune.json, else from the problem's tuning section and metrics.json) -------

  struct GoalRow {
    std::string metric;
    bool hard = false;
    double target = 1.0;
    std::optional<double> initial, value;  // value: the run's gains (tuned for tune runs)
    std::vector<std::optional<double>> per_scenario;
    std::optional<bool> met;
  };

  std::vector<GoalRow> Goals() const {
    std::vector<GoalRow> rows;
    const ordered_json& tg = At(run.tune, "goals");
    if (tg.is_array()) {
      for (const auto& g : tg) {
        GoalRow r;
        r.metric = StrAt(g, "metric");
        r.hard = BoolAt(g, "hard");
        r.target = NumAt(g, "target").value_or(1.0);
        r.initial = NumAt(g, "initial");
        r.value = NumAt(g, "tuned");
        r.met = BoolAt(g, "met");
        rows.push_back(r);
      }
    } else if (p && p->tuning.present) {
      const bool worst = p->tuning.objective.over_scenarios == cost::OverScenarios::kWorst;
      for (const auto& g : p->tuning.objective.goals) {
        GoalRow r;
        r.metric = g.metric;
        r.hard = g.hard;
        r.target = g.target;
        if (!scenario_metrics.empty()) {
          double acc = worst ? -INFINITY : 0.0;
          bool all = true;
          for (const auto* m : scenario_metrics) {
            const auto v = GoalMetric(*m, g.metric);
            if (!v) {
              all = false;
              break;
            }
            acc = worst ? std::max(acc, *v) : acc + *v / static_cast<double>(scenario_metrics.size());
          }
          if (all) {
            r.value = acc;
            r.met = acc / g.target <= 1.0;
          }
        }
        rows.push_back(r);
      }
    }
    for (auto& r : rows) {
      for (const auto* m : scenario_metrics) r.per_scenario.push_back(GoalMetric(*m, r.metric));
    }
    return rows;
  }

  // -- The verdict box ------------------------------------------------------------------------

  struct Finding {
    VerdictItem item;
    std::string brief;  // For the one-line answer.
  };

  void BuildVerdict() {
    std::vector<Finding> f;
    const std::vector<GoalRow> goals = Goals();
    auto goal = [&](const std::string& metric) -> const GoalRow* {
      for (const auto& g : goals) {
        if (g.metric == metric) return &g;
      }
      return nullptr;
    };
    // Simulation status.
    if (!scenario_metrics.empty()) {
      std::vector<std::string> stopped;
      for (const auto* m : scenario_metrics) {
        if (StrAt(*m, "status") != "ok") {
          stopped.push_back(StrAt(*m, "scenario") + " stopped at t = " +
                            Opt(NumAt(*m, "sim_seconds"), "") + " s (" + StrAt(*m, "status") +
                            (StrAt(*m, "message").empty() ? "" : ": " + StrAt(*m, "message")) + ")");
        }
      }
      const std::size_t n = scenario_metrics.size();
      if (stopped.empty()) {
        f.push_back({{"Simulation", Mark::kGood,
                      std::to_string(n) + (n == 1 ? " scenario" : " scenarios") +
                          " ran to the end (" + Opt(NumAt(*scenario_metrics.front(), "sim_seconds"), "") +
                          " s)"},
                     ""});
      } else {
        f.push_back({{"Simulation", Mark::kBad, Join(stopped, "; ")}, "a simulation stopped early"});
      }
      // Steady tracking error: the worst scenario.
      const ordered_json* worst = nullptr;
      for (const auto* m : scenario_metrics) {
        const auto v = NumAt(*m, "rmse_steady");
        if (v && (!worst || *v > *NumAt(*worst, "rmse_steady"))) worst = m;
      }
      if (worst) {
        std::string text = "RMSE of ||p - p_r|| " + Fmt(*NumAt(*worst, "rmse_steady")) +
                           " m, max " + Opt(NumAt(*worst, "err_max_steady"), "") + " m" +
                           (n > 1 ? " (worst scenario: " + StrAt(*worst, "scenario") + ")" : "");
        Mark mk = Mark::kInfo;
        std::string brief;
        if (const GoalRow* g = goal("rmse_steady"); g && g->value) {
          const bool met = *g->value <= g->target;
          mk = met ? Mark::kGood : (g->hard ? Mark::kBad : Mark::kWarn);
          text += met ? "; meets its goal of " + Fmt(g->target) + " m"
                      : "; above its goal of " + Fmt(g->target) + " m";
          if (!met) brief = "the tracking error is above its goal";
        } else {
          text += "; no goal set";
        }
        f.push_back({{"Steady tracking", mk, text}, brief});
      } else {
        f.push_back({{"Steady tracking", Mark::kBad,
                      "n/a (" + WhyMissing(*scenario_metrics.front()) + ")"},
                     "no steady tracking error"});
      }
      // Saturation.
      std::optional<double> sat;
      std::string sat_scenario;
      for (const auto* m : scenario_metrics) {
        const auto v = NumAt(*m, "saturation_fraction");
        if (v && (!sat || *v > *sat)) {
          sat = *v;
          sat_scenario = StrAt(*m, "scenario");
        }
      }
      if (sat) {
        Mark mk = *sat == 0.0 ? Mark::kGood : (*sat <= 0.01 ? Mark::kWarn : Mark::kBad);
        std::string text =
            *sat == 0.0
                ? "every commanded (F, tau) is flyable: F > 0 and 0 <= w_i^2 <= w_max^2 at every sample"
                : Percent(*sat) + " of the samples ask for F <= 0 or a rotor speed outside [0, w_max]" +
                      (n > 1 ? " (worst scenario: " + sat_scenario + ")" : "") +
                      "; the controller and Theorem 1 do not model rotor saturation";
        f.push_back({{"Rotor saturation", mk, text},
                     mk == Mark::kGood ? ""
                                       : Percent(*sat) + " of the commands are not flyable by the rotors"});
      }
    } else {
      f.push_back({{"Simulation", Mark::kInfo, "no metrics.json in the run: not simulated"}, ""});
    }
    // Certificate.
    if (certified_present) {
      const ordered_json& c = run.certificate;
      const std::string v = StrAt(c, "verdict", "unknown");
      const std::string how = "(" + StrAt(c, "mode") + " mode, " + StrAt(c, "evidence") + " evidence)";
      if (v == "certified") {
        const std::string strength = StrAt(At(c, "claim"), "strength", "");
        const std::string what = strength == "proved"    ? "proved "
                                 : strength == "sampled" ? "certified on sampled evidence, not proved "
                                 : strength == "trajectory"
                                     ? "certified on trajectory evidence only, not proved "
                                 : strength == "paper_conditions"
                                     ? "the paper's conditions hold (paper mode), not a proof "
                                     : "certified ";
        f.push_back({{"Theorem 1", Mark::kGood,
                      what + how + ": ||p - p_r|| is ultimately below " +
                          Opt(NumAt(c, "position_bound"), "") + " m in the certificate's region"},
                     ""});
      } else if (v == "not_certified") {
        std::string first;
        for (const auto& k : At(c, "conditions")) {
          if (!BoolAt(k, "holds", true)) {
            first = StrAt(k, "name");
            break;
          }
        }
        // Where the quadratic certificate proves the gains, Theorem 1's failure stays explained
        // but is not the headline (Theorem 1 cannot reach practical filter constants).
        const std::string text =
            "not certified " + how + (first.empty() ? "" : ": first failing condition " + first);
        if (QuadraticProved()) {
          f.push_back({{"Theorem 1", Mark::kInfo, text + " (the quadratic certificate proves the gains)"}, ""});
        } else {
          f.push_back({{"Theorem 1", Mark::kBad, text}, "Theorem 1 does not certify them"});
        }
      } else {
        f.push_back({{"Theorem 1", Mark::kWarn, "verdict unknown " + how}, "the certificate is inconclusive"});
      }
      if (!CertificateGainsMatch()) {
        f.push_back({{"Certificate gains", Mark::kWarn,
                      "certificate.json is for other gains than problem.yaml's: it does not speak "
                      "for this run"},
                     "the certificate is for other gains"});
      }
      const ordered_json& viol = At(At(c, "refutation"), "violations");
      if (viol.is_array() && !viol.empty()) {
        f.push_back({{"Refutation", Mark::kBad,
                      std::to_string(viol.size()) + " simulation(s) contradict the certificate"},
                     "simulation contradicts the certificate"});
      }
    } else {
      f.push_back({{"Theorem 1", Mark::kInfo,
                    "not checked: run quadtune verify " + (fs::path(run.dir) / "problem.yaml").string() +
                        " --out " + run.dir + ", then quadtune report " + run.dir},
                   ""});
    }
    EnvelopeFindings(&f);
    // Tuning.
    if (tuned) {
      const auto c0 = NumAt(run.tune, "initial_cost"), c1 = NumAt(run.tune, "best_cost");
      const bool feasible = BoolAt(run.tune, "feasible");
      const bool interrupted = BoolAt(run.tune, "interrupted");
      std::string text = "cost " + Opt(c0, "") + " (initial gains) -> " + Opt(c1, "") + " (tuned)";
      if (c0 && c1 && *c0 != 0.0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, " (%+.1f%%)", 100.0 * (*c1 - *c0) / std::fabs(*c0));
        text += buf;
      }
      text += std::string(feasible ? ", feasible" : ", NOT feasible") + ", " +
              std::to_string(At(run.tune, "evaluations").is_number() ? At(run.tune, "evaluations").get<long long>() : 0) +
              " evaluations" + (interrupted ? ", interrupted" : "");
      Mark mk = !feasible ? Mark::kBad
                : (interrupted || !(c0 && c1 && *c1 < *c0)) ? Mark::kWarn
                                                             : Mark::kGood;
      std::string why;
      if (mk == Mark::kBad) {
        why = "the tuned gains are not feasible";
        const ordered_json& lines = At(run.tune, "infeasibility");
        int shown = 0;
        for (const auto& line : lines.is_array() ? lines : ordered_json::array()) {
          if (!line.is_string() || shown == 2) break;
          why += std::string(shown++ == 0 ? ": " : "; ") + line.get<std::string>();
        }
      } else if (interrupted) {
        // The cost may well have fallen: what the warning says is that the budget was not spent.
        why = "interrupted before the budget was spent (quadtune tune --resume continues it)";
      } else if (mk == Mark::kWarn) {
        why = "tuning did not improve on the initial gains";
      }
      f.push_back({{"Tuning", mk, text}, why});
    }
    // Goals.
    if (!goals.empty()) {
      int met = 0, hard_unmet = 0, unknown = 0;
      std::vector<std::string> unmet;
      for (const auto& g : goals) {
        if (!g.met) {
          ++unknown;
        } else if (*g.met) {
          ++met;
        } else {
          unmet.push_back(g.metric);
          if (g.hard) ++hard_unmet;
        }
      }
      // A goal that meets its target can still have got worse than with the initial gains:
      // `aggregate: max` trades every goal for the worst one. Said, so that "meets its goal"
      // does not hide it.
      std::vector<std::string> worse;
      if (tuned) {
        for (const auto& g : goals) {
          if (g.met && *g.met && g.initial && g.value && *g.value > *g.initial * (1.0 + kWorseThanInitial) &&
              *g.value > 0.0) {
            worse.push_back(g.metric + " " + WithUnit(Fmt(*g.initial), g.metric) + " -> " +
                            WithUnit(Fmt(*g.value), g.metric));
          }
        }
      }
      const Mark mk = hard_unmet > 0 ? Mark::kBad
                      : (!unmet.empty() || unknown > 0 || !worse.empty()) ? Mark::kWarn
                                                                          : Mark::kGood;
      std::string text = std::to_string(met) + " of " + std::to_string(goals.size()) + " goals met";
      if (!unmet.empty()) text += "; not met: " + Join(unmet, ", ");
      if (unknown > 0) text += "; " + std::to_string(unknown) + " not evaluated (a run stopped)";
      if (!worse.empty()) text += "; worse than with the initial gains: " + Join(worse, ", ");
      f.push_back({{"Goals", mk, text},
                   mk == Mark::kGood ? ""
                   : hard_unmet > 0 ? "a hard goal is not met"
                   : unmet.empty() && unknown == 0
                       ? "met, but " + std::to_string(worse.size()) +
                             " got worse than with the initial gains (the tuner traded it for the worst "
                             "goal; `quadtune pareto " + run.dir + "` lists other trade-offs)"
                       : "goals not met: " + std::to_string(unmet.size() + unknown) + " of " +
                             std::to_string(goals.size())});
    }
    // The answer.
    Verdict& v = doc.verdict;
    std::vector<std::string> bad, warn;
    for (const auto& x : f) {
      v.items.push_back(x.item);
      if (x.item.mark == Mark::kBad && !x.brief.empty()) bad.push_back(x.brief);
      if (x.item.mark == Mark::kWarn && !x.brief.empty()) warn.push_back(x.brief);
    }
    const bool certified = certified_present && StrAt(run.certificate, "verdict") == "certified" &&
                           CertificateGainsMatch();
    const bool quad_certified = QuadraticProved();
    if (quadratic_present) {
      const std::string qv = StrAt(run.quadratic_certificate, "verdict", "unknown");
      v.items.push_back({"Quadratic certificate",
                         qv == "certified" ? Mark::kGood : qv == "unknown" ? Mark::kBad : Mark::kInfo,
                         qv == "certified" ? StrAt(run.quadratic_certificate, "statement")
                                           : qv + ": " + StrAt(run.quadratic_certificate, "explanation")});
      if (qv == "unknown") bad.push_back("a run contradicts the quadratic certificate");
    }
    const bool class_holds = GuaranteeHolds();
    if (!run.stress.is_null() || !run.guarantee.is_null()) {
      v.question = "Can I fly these gains in the declared envelope?";
    }
    if (bad.empty() && warn.empty() && class_holds && !certified) {
      v.mark = Mark::kGood;
      v.answer = "Yes, with a probabilistic guarantee (not a proof): " +
                 StrAt(run.guarantee, "statement") +
                 ". Evidence level: class guarantee over the declared envelope" +
                 (StressClean() ? ", and the worst-case search found no violation" : "") + ".";
    } else if (!bad.empty()) {
      v.mark = Mark::kBad;
      v.answer = "No: " + Join(bad, "; ") + (warn.empty() ? "" : "; also " + Join(warn, "; ")) +
                 (certified_present || quadratic_present ? "" : "; and no Theorem 1 certificate") + ".";
    } else if (!warn.empty()) {
      v.mark = Mark::kWarn;
      v.answer = "Not yet: " + Join(warn, "; ") + (certified || quad_certified ? "" : "; and no certificate") + ".";
    } else if (scenario_metrics.empty() && !certified && !quad_certified && !run.certify_map.is_null()) {
      int n1 = 0, nq = 0, total = 0;
      std::string own;
      for (const auto& pt : At(run.certify_map, "points")) {
        const bool a = StrAt(pt, "theorem1") == "certified" && StrAt(pt, "theorem1_strength") == "proved";
        const bool b = StrAt(pt, "quadratic") == "certified";
        if (BoolAt(pt, "problem_gains")) {
          own = std::string(a ? "Theorem 1 proves them" : "Theorem 1 does not prove them") +
                (b ? ", the quadratic certificate does" : ", nor does the quadratic certificate");
          continue;
        }
        n1 += a ? 1 : 0;
        nq += b ? 1 : 0;
        ++total;
      }
      v.mark = own.find("certificate does") != std::string::npos || own.find("1 proves") != std::string::npos
                   ? Mark::kGood : Mark::kInfo;
      v.answer = "Of " + std::to_string(total) + " grid points Theorem 1 proves " + std::to_string(n1) +
                 " and the quadratic certificate " + std::to_string(nq) + "; for the problem's own gains " +
                 own + ".";
    } else if (scenario_metrics.empty() && !certified && !quad_certified) {
      v.mark = Mark::kInfo;
      v.answer = quadratic_present
                     ? "Not proved: the quadratic certificate does not certify these gains (" +
                           StrAt(run.quadratic_certificate, "explanation") + ")"
                     : "Unknown: the run has neither simulation results nor a certificate.";
    } else if (quad_certified && !certified) {
      v.mark = Mark::kGood;
      v.answer = std::string(scenario_metrics.empty() ? "" : "Yes: good in simulation. ") +
                 StrAt(run.quadratic_certificate, "statement");
    } else if (certified) {
      v.mark = Mark::kGood;
      v.answer = scenario_metrics.empty()
                     ? (StrAt(At(run.certificate, "claim"), "strength", "") == "proved"
                            ? "Safe by Theorem 1 (proved on interval evidence, in the "
                              "certificate's region); no simulation results in this run."
                            : "Theorem 1 certifies the gains on " +
                                  StrAt(run.certificate, "evidence") +
                                  " evidence (not a proof); no simulation results in this run.")
                     : StrAt(At(run.certificate, "claim"), "strength", "") == "proved"
                         ? "Yes: good in simulation, and Theorem 1 is proved for the gains "
                           "(interval evidence)."
                         : "Yes: good in simulation, and Theorem 1 certifies the gains on " +
                               StrAt(run.certificate, "evidence") + " evidence (not a proof).";
    } else {
      v.mark = Mark::kWarn;
      v.answer = "Good in simulation, safety not shown: no Theorem 1 certificate for these gains.";
    }
    ordered_json items = ordered_json::array();
    for (const auto& it : v.items) {
      items.push_back({{"check", it.check}, {"mark", MarkName(it.mark)}, {"finding", it.finding}});
    }
    json["verdict"] = {{"mark", MarkName(v.mark)}, {"answer", v.answer}, {"items", items}};
  }

  /// The class guarantee of this run's gains holds (guarantee.json, gains matching).
  bool GuaranteeHolds() const {
    return !run.guarantee.is_null() && BoolAt(run.guarantee, "holds") &&
           GainsMatch(At(run.guarantee, "gains"));
  }
  /// The worst-case search of this run's gains found no violation.
  bool StressClean() const {
    return !run.stress.is_null() && !BoolAt(run.stress, "violated", true) &&
           GainsMatch(At(run.stress, "gains"));
  }

  /// Verdict items of the assurance over the declared envelope (stress.json, guarantee.json).
  /// Where a class guarantee holds, a Theorem 1 failure stays explained but is not the
  /// headline: its item becomes information.
  void EnvelopeFindings(std::vector<Finding>* f) {
    if (!run.guarantee.is_null()) {
      const ordered_json& g = run.guarantee;
      if (!GainsMatch(At(g, "gains"))) {
        f->push_back({{"Class guarantee", Mark::kWarn,
                       run.guarantee_file + " is for other gains than problem.yaml's"},
                      "the class guarantee is for other gains"});
      } else if (BoolAt(g, "holds")) {
        f->push_back({{"Class guarantee", Mark::kGood,
                       StrAt(g, "statement") + " (probabilistic: i.i.d. draws from the declared "
                       "distribution; " + run.guarantee_file + " lists the assumptions)"},
                      ""});
      } else {
        const std::size_t v = At(g, "violating").size();
        const std::string n = At(g, "n").is_number() ? std::to_string(At(g, "n").get<long long>()) : "?";
        f->push_back({{"Class guarantee", Mark::kBad,
                       std::to_string(v) + " of " + n + " members drawn from the declared envelope "
                       "violate a requirement (smallest margin " +
                           Opt(NumAt(At(g, "smallest_margin"), "margin"), "") + ", " +
                           StrAt(At(g, "smallest_margin"), "binding") + "); each replays as a problem file"},
                      std::to_string(v) + " of " + n + " members of the envelope violate a requirement"});
      }
    }
    if (!run.stress.is_null()) {
      const ordered_json& st = run.stress;
      const ordered_json& w = At(At(st, "worst"), "outcome");
      const std::string evals = At(st, "evaluations").is_number()
                                    ? std::to_string(At(st, "evaluations").get<long long>())
                                    : "?";
      if (!GainsMatch(At(st, "gains"))) {
        f->push_back({{"Worst case found", Mark::kWarn, run.stress_file + " is for other gains than problem.yaml's"},
                      "the worst-case search is for other gains"});
      } else if (BoolAt(st, "violated", true)) {
        f->push_back({{"Worst case found", Mark::kBad,
                       "a member of the envelope violates " + StrAt(w, "binding") + " (margin " +
                           Opt(NumAt(w, "margin"), "") + ", found in " + evals +
                           " evaluations); worst.yaml beside " + run.stress_file + " replays it"},
                      "the worst-case search found a member of the envelope that violates " +
                          StrAt(w, "binding")});
      } else {
        f->push_back({{"Worst case found", Mark::kGood,
                       "no violation in " + evals + " evaluations; smallest margin " +
                           Opt(NumAt(w, "margin"), "") + " (" + StrAt(w, "binding") +
                           "): falsification, a search and not a proof"},
                      ""});
      }
    }
    if (GuaranteeHolds()) {
      for (auto& x : *f) {
        if (x.item.check == "Theorem 1" && x.item.mark == Mark::kBad) {
          x.item.mark = Mark::kInfo;
          x.item.finding += " (Theorem 1 reaches no practical filter constants; the class "
                            "guarantee is the evidence for flying these gains)";
          x.brief.clear();
        }
      }
    }
  }

  static std::string MarkName(Mark m) {
    switch (m) {
      case Mark::kGood: return "pass";
      case Mark::kWarn: return "caution";
      case Mark::kBad: return "fail";
      case Mark::kInfo: return "info";
      case Mark::kNone: return "";
    }
    return "";
  }

  bool CertificateGainsMatch() const { return GainsMatch(At(run.certificate, "gains")); }
  bool QuadraticProved() const {
    return quadratic_present && StrAt(run.quadratic_certificate, "verdict") == "certified" &&
           GainsMatch(At(run.quadratic_certificate, "gains"));
  }

  /// Whether a run file's recorded gains ({"K1": [..], ...}) are problem.yaml's (true when
  /// either is missing: nothing to contradict).
  bool GainsMatch(const ordered_json& g) const {
    if (!p) return true;
    if (!g.is_object()) return true;
    control::ControllerSpec spec = p->controller;
    for (const auto& b : control::GainBlocks(&spec)) {
      const ordered_json& v = At(g, b.name);
      for (int i = 0; i < b.size; ++i) {
        const ordered_json& e = v.is_array() && static_cast<int>(v.size()) == b.size
                                    ? v[static_cast<std::size_t>(i)]
                                    : v;
        if (!e.is_number()) continue;
        const double a = e.get<double>(), x = b.data[i];
        if (std::fabs(a - x) > 1e-9 * std::max(1.0, std::fabs(x))) return false;
      }
    }
    return true;
  }

  // -- Sections -------------------------------------------------------------------------------

  void Reproduce() {
    Section s{"reproduce", "How to reproduce", {}};
    std::string line = CleanCommandLine(ctx.command_line);
    std::string source = "recorded";
    if (line.empty()) {
      // A previous report of this run may have recorded it.
      const fs::path prev = fs::path(run.dir) / "report.json";
      std::error_code ec;
      if (fs::exists(prev, ec)) {
        try {
          std::ifstream in(prev);
          const ordered_json j = ordered_json::parse(in);
          if (StrAt(j, "command_line_source") == "recorded") line = StrAt(j, "command_line");
        } catch (const std::exception&) {
          // An unreadable previous report records nothing.
        }
      }
    }
    if (line.empty()) {
      source = "reconstructed";
      const std::string prob = (fs::path(run.dir) / "problem.yaml").string();
      if (reproduce_run) {
        line = "quadtune reproduce --out " + run.dir;
      } else if (Kind() == "verify") {
        line = "quadtune verify PROBLEM --out " + run.dir;
      } else if (p) {
        line = "quadtune simulate " + prob + " --out " + run.dir;
      }
    }
    json["command_line"] = line;
    json["command_line_source"] = source;
    if (!line.empty()) {
      s.Paragraph(source == "recorded" ? "The command that made this run:"
                  : reproduce_run
                      ? "The original command line was not recorded, nor the --budget of the "
                        "RB-SMC tuning (default 600; the evaluations it ran are listed below): "
                        "this command remakes the run with the default budget:"
                      : "The original command line was not recorded; this command remakes the "
                        "run's simulation from its resolved problem:");
      s.Code(line);
    }
    if (reproduce_run) {
      ReproduceRunItems(s);
      doc.sections.push_back(std::move(s));
      return;
    }
    std::vector<std::string> items;
    std::set<std::string> versions;
    for (const auto* j : {&run.metrics, &run.tune, &run.certificate}) {
      const std::string ver = StrAt(*j, "version");
      if (!ver.empty()) versions.insert(ver);
    }
    items.push_back("quadtune version of the run: " +
                    (versions.empty() ? std::string("not recorded") : Join({versions.begin(), versions.end()}, ", ")) +
                    "; of this report: " QUADTUNE_VERSION);
    if (tuned) {
      const ordered_json& seed = At(run.tune, "seed");
      items.push_back("tuning seed: " + (seed.is_number() ? seed.dump() : std::string("not recorded")) +
                      " (results do not depend on the thread count)");
    }
    if (p) {
      std::vector<std::string> noise;
      for (const auto& sc : p->scenarios) {
        if (sc.noise.enabled()) noise.push_back(sc.name + " " + std::to_string(sc.noise.seed));
      }
      items.push_back(noise.empty() ? "measurement noise: none (the runs are deterministic)"
                                    : "measurement-noise seeds: " + Join(noise, ", "));
      if (certified_present) items.push_back("certificate sample seed: " + std::to_string(p->certify.seed));
      items.push_back("problem.yaml in the run directory is the resolved problem (every default "
                      "written out" + std::string(tuned ? ", with the tuned gains" : "") +
                      "): quadtune simulate " + (fs::path(run.dir) / "problem.yaml").string() +
                      " remakes the simulation");
    }
    if (certified_present) {
      items.push_back("the certificate: quadtune verify PROBLEM --mode " + StrAt(run.certificate, "mode") +
                      " --evidence " + StrAt(run.certificate, "evidence") +
                      "; quadtune check-certificate re-checks its algebra");
    }
    items.push_back("inputs read by this report: " + Join(run.inputs, ", "));
    s.List(items);
    doc.sections.push_back(std::move(s));
  }

  /// How RB-SMC's problem (rb_smc_problem.yaml) stands to DOB-DSC's, shown below.
  std::string ReproduceProblemNote() const {
    std::string text = "DOB-DSC's resolved problem (dob_dsc_problem.yaml) is shown below. ";
    if (!run.rb_smc_problem) return text + "RB-SMC's (rb_smc_problem.yaml) is missing from the run.";
    const problem::Problem& rb = *run.rb_smc_problem;
    std::vector<std::string> differ;
    if (rb.airframe.m != p->airframe.m || rb.airframe.g != p->airframe.g || rb.airframe.J != p->airframe.J || rb.airframe.b != p->airframe.b ||
        rb.airframe.c != p->airframe.c || rb.airframe.l != p->airframe.l || rb.airframe.w_max != p->airframe.w_max) {
      differ.push_back("airframe");
    }
    std::vector<std::string> a, b;
    for (const auto& x : p->scenarios) a.push_back(x.name);
    for (const auto& x : rb.scenarios) b.push_back(x.name);
    if (a != b) differ.push_back("scenarios (" + Join(b, ", ") + ")");
    if (rb.simulation.duration != p->simulation.duration || rb.simulation.integrator != p->simulation.integrator ||
        rb.simulation.step != p->simulation.step || rb.metrics.t_ss != p->metrics.t_ss) {
      differ.push_back("simulation or metrics settings");
    }
    return text + (differ.empty()
                       ? "RB-SMC's (rb_smc_problem.yaml) has the same airframe, scenario names, simulation "
                         "length, integrator and steady-state window; only the controller differs."
                       : "RB-SMC's (rb_smc_problem.yaml) differs in: " + Join(differ, "; ") + ".");
  }

  void Problem() {
    if (!p) return;
    Section s{"problem", "The problem", {}};
    if (!p->description.empty()) s.Paragraph(p->description);
    if (reproduce_run) s.Paragraph(ReproduceProblemNote());
    const model::Airframe& a = p->airframe;
    Table t{"airframe", "Airframe", {"Quantity", "Value"}, {}, ""};
    t.rows.push_back({C("mass m"), C(Fmt(a.m) + " kg")});
    t.rows.push_back({C("inertia Jxx, Jyy, Jzz"),
                      C(Fmt(a.J[0]) + ", " + Fmt(a.J[1]) + ", " + Fmt(a.J[2]) + " kg m^2")});
    t.rows.push_back({C("gravity g"), C(Fmt(a.g) + " m/s^2")});
    if (a.layout != model::RotorLayout::kCustom) {
      t.rows.push_back({C("arm length l"), C(Fmt(a.l) + " m")});
      t.rows.push_back({C("lift coefficient b"), C(Fmt(a.b) + " N s^2")});
      t.rows.push_back({C("drag coefficient c"), C(Fmt(a.c) + " N m s^2")});
      t.rows.push_back({C("rotor speed limit w_max"), C(Fmt(a.w_max) + " rad/s")});
    }
    // The rows of the rotor chain appear only when they differ from the paper's plant.
    if (a.layout != model::RotorLayout::kQuadPlus) {
      t.rows.push_back({C("rotor layout"), C(std::string(model::ToString(a.layout)) + ", " +
                                             std::to_string(a.Rotors().size()) + " rotors")});
    }
    if (a.w_min != 0.0) t.rows.push_back({C("idle rotor speed w_min"), C(Fmt(a.w_min) + " rad/s")});
    if (a.motor_time_constant != 0.0) {
      t.rows.push_back({C("motor time constant"), C(Fmt(a.motor_time_constant) + " s")});
    }
    if (!a.actuation.ideal()) {
      t.rows.push_back({C("actuation"), C("rotors: allocated, desaturated" +
                                          std::string(a.actuation.delay > 0.0 ? ", delayed by " + Fmt(a.actuation.delay) + " s" : "") +
                                          " (docs/actuation.md)")});
    }
    t.rows.push_back({C(a.layout == model::RotorLayout::kQuadPlus ? "hover thrust m g / max thrust 4 b w_max^2"
                                                                  : "hover thrust m g / max thrust sum b w_max^2"),
                      C(Fmt(a.HoverThrust()) + " N / " + Fmt(a.MaxThrust()) + " N (thrust-to-weight " +
                        Fmt(a.MaxThrust() / a.HoverThrust(), 3) + ")")});
    s.AddTable(std::move(t));
    const sim::SimulationOptions& o = p->simulation;
    std::string sim = std::string(sim::ToString(o.loop)) + " loop, " +
                      std::string(sim::ToString(o.integrator)) + ", " + Fmt(o.duration) + " s";
    if (o.integrator == sim::IntegratorType::kRk4) {
      sim += ", step " + Fmt(o.step) + " s";
    } else {
      sim += ", rtol " + Fmt(o.rtol) + ", atol " + Fmt(o.atol);
    }
    if (o.loop == sim::LoopType::kSampled) sim += ", control every " + Fmt(o.control_period) + " s (zero-order hold)";
    s.Paragraph("Controller " + p->controller.type + "; simulation: " + sim + "; metrics every " +
                Fmt(o.sample_period) + " s, steady-state window from t = " + Fmt(p->metrics.t_ss) +
                " s; stops at a tilt of " + Fmt(o.tilt_limit * 180.0 / M_PI, 3) + " deg or an error of " +
                Fmt(o.position_error_limit) + " m.");
    Table sc{"scenarios", "Scenarios, with the bounds of Assumptions 1 and 2 their formulas give",
             {"Scenario", "Reference", "Force disturbance d", "Torque disturbance tau_d", "Noise",
              "Mass scale", "delta_d >= sup||d'|| [m/s^3]", "delta_tau >= sup||tau_d'|| [rad/s^3]",
              "mu_1 (Assumption 2)"},
             {},
             "A jump (a step with rise_time 0) has no derivative bound: Assumption 1 fails for it."};
    for (const auto& x : p->scenarios) {
      auto dist = [](const scenario::Disturbance& d) {
        if (d.IsZero()) return std::string("none");
        std::vector<std::string> parts;
        bool constant = false;
        int sines = 0;
        for (const auto& ax : d.axes) {
          constant = constant || ax.offset != 0.0;
          sines += static_cast<int>(ax.terms.size());
        }
        if (constant) {
          parts.push_back("constant [" + Fmt(d.axes[0].offset) + ", " + Fmt(d.axes[1].offset) + ", " +
                          Fmt(d.axes[2].offset) + "]");
        }
        if (sines > 0) parts.push_back(std::to_string(sines) + " sinusoid(s)");
        if (!d.steps.empty()) parts.push_back(std::to_string(d.steps.size()) + " step(s)");
        return Join(parts, " + ");
      };
      auto bound = [](double b) {
        return std::isfinite(b) ? Fmt(b) : std::string("unbounded (a jump)");
      };
      sc.rows.push_back(
          {C(x.name), C(x.reference.kind()), C(dist(x.d)), C(dist(x.tau_d)),
           C(x.noise.enabled() ? "q " + Fmt(std::sqrt(x.noise.q_variance) * 180.0 / M_PI) + " deg rms, q' " +
                                     Fmt(std::sqrt(x.noise.q_dot_variance) * 180.0 / M_PI) + " deg/s rms"
                               : "none"),
           C(Fmt(x.mass_scale)), C(bound(x.d.DerivativeBound())), C(bound(x.tau_d.DerivativeBound())),
           C(Fmt(x.reference.Bounds().mu1()))});
    }
    s.AddTable(std::move(sc));
    if (p->tuning.present) {
      const auto& ob = p->tuning.objective;
      Table g{"problem-goals", "Tuning goals (normalised value = value / target; <= 1 meets the goal)",
              {"Goal", "Target", "Kind", "Weight"}, {}, ""};
      for (const auto& x : ob.goals) {
        g.rows.push_back({C(x.metric), C(WithUnit(Fmt(x.target), x.metric)), C(x.hard ? "hard" : "soft"),
                          C(x.hard ? "-" : Fmt(x.weight))});
      }
      g.note = std::string("Soft goals are combined by their ") +
               (ob.aggregate == cost::Aggregate::kMax ? "weighted maximum" : "weighted sum") +
               "; over scenarios each goal takes the " +
               (ob.over_scenarios == cost::OverScenarios::kWorst ? "worst" : "mean") +
               " value. Hard goals are constraints.";
      s.AddTable(std::move(g));
      Table b{"problem-bounds", "Search box of the tuned gains", {"Parameter", "Min", "Max", "Scale", "Sets"}, {}, ""};
      for (const auto& q : p->tuning.parameters) {
        std::vector<std::string> comps;
        for (int c : q.components) comps.push_back(std::to_string(c));
        b.rows.push_back({C(q.name), C(Fmt(q.min)), C(Fmt(q.max)), C(q.log ? "log" : "linear"),
                          C(q.block + "[" + Join(comps, ",") + "]")});
      }
      s.AddTable(std::move(b));
    }
    doc.sections.push_back(std::move(s));
  }

  void Results() {
    // One column per scenario; a reproduce run: per controller and scenario.
    std::vector<std::pair<std::string, const ordered_json*>> columns;
    if (reproduce_run) {
      for (const auto& [name, m] : BothRuns()) columns.emplace_back(name + " " + StrAt(*m, "scenario"), m);
    } else {
      for (const auto* m : scenario_metrics) columns.emplace_back(StrAt(*m, "scenario"), m);
    }
    if (columns.empty()) return;
    Section s{"results", reproduce_run ? "Results per controller and scenario" : "Results per scenario", {}};
    s.Paragraph(std::string(reproduce_run ? "Metrics of dob_dsc_metrics.json (DOB-DSC, the paper's gains) and "
                                            "rb_smc_metrics.json (RB-SMC, tuned)"
                                          : "Metrics of metrics.json") +
                (tuned ? " (tuned gains)" : "") +
                ", defined in README.md, section Metrics. The steady-state window is t >= " +
                (p ? Fmt(p->metrics.t_ss) : std::string("t_ss")) + " s.");
    std::vector<std::string> header = {"Metric"};
    for (const auto& col : columns) header.push_back(col.first);
    Table t{"metrics", "", header, {}, ""};
    struct Row {
      const char* key;
      const char* label;
      bool percent;
    };
    const Row rows[] = {
        {"status", "status", false},
        {"sim_seconds", "simulated time [s]", false},
        {"rmse_steady", "steady RMSE ||p - p_r|| [m]", false},
        {"rmse_steady_axis", "steady RMSE per axis x, y, z [m]", false},
        {"err_max_steady", "steady max ||p - p_r|| [m]", false},
        {"dtilde_max_steady", "steady max |d_i - dhat_i| [m/s^2]", false},
        {"tautilde_max_steady", "steady max |tau_d,i - tauhat_d,i| [rad/s^2]", false},
        {"thrust_min", "thrust min F [N]", false},
        {"thrust_max", "thrust max F [N]", false},
        {"torque_abs_max", "peak |tau_i| [N m]", false},
        {"tilt_max_deg", "max tilt [deg]", false},
        {"attitude_error_max", "max ||q - q_d|| [rad]", false},
        {"settling_time_attitude", "attitude settling time [s]", false},
        {"input_overshoot_thrust", "thrust overshoot (transient / steady peak - 1)", false},
        {"saturation_fraction", "samples not flyable (F <= 0 or w_i outside [0, w_max])", true},
        {"thrust_nonpositive_fraction", "samples with F <= 0", true},
    };
    for (const Row& r : rows) {
      std::vector<Cell> row = {C(r.label)};
      for (const auto& col : columns) {
        const ordered_json* m = col.second;
        const ordered_json& v = At(*m, r.key);
        std::string text;
        Mark mark = Mark::kNone;
        if (std::string(r.key) == "status") {
          text = StrAt(*m, "status");
          mark = text == "ok" ? Mark::kGood : Mark::kBad;
          if (text != "ok" && !StrAt(*m, "message").empty()) text += " (" + StrAt(*m, "message") + ")";
        } else if (reproduce_run && col.first.rfind("RB-SMC", 0) == 0 &&
                   (std::string(r.key) == "dtilde_max_steady" || std::string(r.key) == "tautilde_max_steady")) {
          text = "n/a (no disturbance observer)";
        } else if (v.is_null()) {
          text = "n/a (" + WhyMissing(*m) + ")";
        } else if (r.percent && v.is_number()) {
          text = Percent(v.get<double>());
        } else {
          text = VecText(v);
        }
        if (std::string(r.key) == "settling_time_attitude" && v.is_number() &&
            !BoolAt(*m, "attitude_settled", true)) {
          text += " (not settled by the end)";
        }
        row.push_back(C(text, mark));
      }
      t.rows.push_back(row);
    }
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void Gains() {
    if (!p && !tuned) return;
    Section s{"gains", "Gains", {}};
    const ordered_json& params = At(run.tune, "parameters");
    if (params.is_array() && !params.empty()) {
      Table t{"gains-tuned", "Tuned parameters: initial, tuned and the search box",
              {"Parameter", "Initial", "Tuned", "Change", "Min", "Max", "Scale", "At a bound"}, {}, ""};
      int at = 0;
      for (const auto& q : params) {
        const auto x0 = NumAt(q, "initial"), x = NumAt(q, "tuned"), lo = NumAt(q, "min"), hi = NumAt(q, "max");
        std::string change = "n/a";
        if (x0 && x && *x0 != 0.0) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%+.0f%%", 100.0 * (*x - *x0) / std::fabs(*x0));
          change = buf;
        }
        Cell bound = C("no");
        if (BoolAt(q, "at_bound")) {
          ++at;
          const bool at_min = x && lo && hi && std::fabs(*x - *lo) <= std::fabs(*x - *hi);
          bound = C(at_min ? "at min" : "at max", Mark::kWarn);
        }
        t.rows.push_back({C(StrAt(q, "name")), C(Opt(x0, "")), C(Opt(x, "")), C(change), C(Opt(lo, "")),
                          C(Opt(hi, "")), C(StrAt(q, "scale")), bound});
      }
      t.note = at == 0 ? "No tuned parameter ends at a bound of its box."
                       : std::to_string(at) +
                             " parameter(s) end at a bound: the optimum may lie outside the box; "
                             "widen it and tune again.";
      s.AddTable(std::move(t));
    }
    if (p) {
      control::ControllerSpec spec = p->controller;
      std::vector<std::string> header = {"Gain block", tuned ? "Tuned values" : "Values"};
      if (tuned) header.push_back("Initial values");
      Table t{"gains-all", "Every gain of the " + spec.type + " controller" + (tuned ? " (problem.yaml holds the tuned ones)" : "") +
                               (reproduce_run ? " (the paper's gains; RB-SMC's are in the RB-SMC section)" : ""),
              header, {}, ""};
      for (const auto& b : control::GainBlocks(&spec)) {
        std::vector<std::string> vals;
        for (int i = 0; i < b.size; ++i) vals.push_back(Fmt(b.data[i]));
        std::vector<Cell> row = {C(b.name), C(Join(vals, ", "))};
        if (tuned) row.push_back(C(VecText(At(At(run.tune, "initial_gains"), b.name))));
        t.rows.push_back(row);
      }
      s.AddTable(std::move(t));
    }
    const ordered_json& structural = At(run.tune, "theorem_structural_conditions");
    if (structural.is_array() && !structural.empty()) {
      int holds = 0;
      std::vector<std::string> failing;
      for (const auto& c : structural) {
        if (BoolAt(c, "holds")) {
          ++holds;
        } else {
          failing.push_back(StrAt(c, "name"));
        }
      }
      s.Paragraph("Structural conditions of Theorem 1 on the gains (imposed on the search): " +
                  std::to_string(holds) + " of " + std::to_string(structural.size()) + " hold" +
                  (failing.empty() ? "." : "; failing: " + Join(failing, ", ") + "."));
    }
    doc.sections.push_back(std::move(s));
  }

  void GoalsSection() {
    const std::vector<GoalRow> goals = Goals();
    if (goals.empty()) return;
    Section s{"goals", "Goals", {}};
    std::vector<std::string> header = {"Goal", "Kind", "Target"};
    if (tuned) header.push_back("Initial");
    header.push_back(tuned ? "Tuned" : "Value");
    header.push_back("Normalised");
    header.push_back("Margin");
    header.push_back("Met");
    const bool per_scenario = scenario_metrics.size() > 1;
    if (per_scenario) {
      for (const auto* m : scenario_metrics) header.push_back(StrAt(*m, "scenario"));
    }
    Table t{"goals-table", "", header, {}, ""};
    for (const auto& g : goals) {
      std::vector<Cell> row = {C(g.metric), C(g.hard ? "hard" : "soft"), C(WithUnit(Fmt(g.target), g.metric))};
      if (tuned) row.push_back(C(WithUnit(Opt(g.initial, "run failed"), g.metric)));
      row.push_back(C(WithUnit(Opt(g.value, "run failed"), g.metric)));
      if (g.value) {
        const double nv = *g.value / g.target;
        char buf[32];
        std::snprintf(buf, sizeof buf, "%+.3g", 1.0 - nv);
        row.push_back(C(Fmt(nv, 3)));
        row.push_back(C(buf));
      } else {
        row.push_back(C("n/a (run failed)"));
        row.push_back(C("n/a (run failed)"));
      }
      const bool got_worse = tuned && g.met && *g.met && g.initial && g.value && *g.value > 0.0 &&
                             *g.value > *g.initial * (1.0 + kWorseThanInitial);
      if (got_worse) {
        row.push_back(C("yes, but worse than initial", Mark::kWarn));
      } else if (g.met) {
        row.push_back(C(*g.met ? "yes" : "no", *g.met ? Mark::kGood : (g.hard ? Mark::kBad : Mark::kWarn)));
      } else {
        row.push_back(C("n/a", Mark::kBad));
      }
      if (per_scenario) {
        for (std::size_t k = 0; k < g.per_scenario.size(); ++k) {
          row.push_back(C(WithUnit(Opt(g.per_scenario[k], WhyMissing(*scenario_metrics[k])), g.metric)));
        }
      }
      t.rows.push_back(row);
    }
    t.note = "Normalised value = value / target (<= 1 meets the goal); margin = 1 - normalised "
             "(> 0 met, < 0 missed by that share of the target)." +
             std::string(per_scenario ? " The scenario columns are the run's gains per scenario; the "
                                        "value column combines them as the objective does."
                                      : "");
    s.AddTable(std::move(t));
    GoalChart(s, goals);
    doc.sections.push_back(std::move(s));
  }

  /// Each goal's value / target, initial and tuned side by side, against the line 1 that
  /// meets it (as systune's viewGoal): one look shows which goals bind and which got worse.
  void GoalChart(Section& s, const std::vector<GoalRow>& goals) {
    Panel pn{"goals: value / target (<= 1 meets the goal)", "", "value / target", {}, false, false, false, {}, {}};
    Series initial{"initial gains", {}, {}, SeriesKind::kPoints, 1, {}};
    Series value{tuned ? "tuned gains" : "this run's gains", {}, {}, SeriesKind::kPoints, 0, {}};
    double lo = INFINITY, hi = -INFINITY;
    for (std::size_t i = 0; i < goals.size(); ++i) {
      const GoalRow& g = goals[i];
      pn.xtics.push_back(g.metric + (g.hard ? " (hard)" : ""));
      auto add = [&](Series& sr, const std::optional<double>& v, double dx) {
        if (!v || !(g.target > 0.0) || !std::isfinite(*v)) return;
        // A goal met exactly (0, e.g. no saturation) sits at the bottom of the log axis.
        const double r = std::max(*v / g.target, 1e-4);
        sr.x.push_back(static_cast<double>(i) + dx);
        sr.y.push_back(r);
        lo = std::min(lo, r);
        hi = std::max(hi, r);
      };
      if (tuned) add(initial, g.initial, -0.12);
      add(value, g.value, tuned ? 0.12 : 0.0);
    }
    if (value.x.empty() && initial.x.empty()) return;
    pn.series.push_back(HLine(-0.5, static_cast<double>(goals.size()) - 0.5, 1.0, "target (value = target)"));
    if (!initial.x.empty()) pn.series.push_back(initial);
    pn.series.push_back(value);
    pn.xmin = -0.5;
    pn.xmax = static_cast<double>(goals.size()) - 0.5;
    pn.log_y = hi / std::min(lo, 1.0) > 20.0;
    pn.ymin = pn.log_y ? std::min(lo, 1.0) / 2.0 : 0.0;
    pn.ymax = pn.log_y ? std::max(hi, 1.0) * 2.0 : std::max(hi, 1.0) * 1.15;
    FigureSpec f{"goal_chart", "Goals at a glance", "", 1, 1, 900, 420, {pn}};
    f.caption = std::string("Each goal's value divided by its target") + (tuned ? ", for the initial and the tuned gains" : "") +
                "; at or below the dash-dotted line the goal is met. A value of 0 (a goal met exactly, such as no "
                "saturation) is drawn at 1e-4." + (pn.log_y ? " Logarithmic axis." : "");
    AddFigure(s, f);
  }

  void Tuning() {
    if (!tuned) return;
    Section s{"tuning", "Tuning", {}};
    const ordered_json& stages = At(run.tune, "stages");
    Table t{"tuning-stages", "Stages (over all starts)", {"Stage", "Algorithm", "Evaluations", "Best cost", "Termination"}, {}, ""};
    int k = 0;
    for (const auto& st : stages) {
      const ordered_json& ev = At(st, "evaluations");
      t.rows.push_back({C(std::to_string(k++)), C(StrAt(st, "algorithm")),
                        C(ev.is_number() ? ev.dump() : "n/a"),
                        C(Opt(NumAt(st, "best_cost"), "no feasible point")), C(StrAt(st, "termination"))});
    }
    const ordered_json& ev = At(run.tune, "evaluations");
    const ordered_json& rep = At(run.tune, "replayed_from_journal");
    t.note = "Evaluations in all: " + (ev.is_number() ? ev.dump() : std::string("n/a")) +
             (rep.is_number() && rep.get<long long>() > 0 ? " (" + rep.dump() + " replayed from the journal)" : "") +
             "; starts: " + std::to_string(At(run.tune, "starts").size()) + ".";
    s.AddTable(std::move(t));
    if (auto f = ConvergenceFigure()) s.AddFigure(*f);
    TrialsFigure(s);
    ParallelFigure(s);
    if (auto f = ParetoFigure()) s.AddFigure(*f);
    SensitivityTable(s);
    const ordered_json& pareto = At(run.tune, "pareto");
    if (pareto.is_array() && !pareto.empty()) {
      Table pt{"pareto-table", "Pareto set (feasible and non-dominated evaluations), by steady RMSE",
               {"#", "Steady RMSE [m]", "Peak |tau| [N m]", "Peak thrust [N]", "Cost"}, {}, ""};
      const std::size_t shown = std::min<std::size_t>(pareto.size(), 12);
      for (std::size_t i = 0; i < shown; ++i) {
        const auto& e = pareto[i];
        pt.rows.push_back({C(std::to_string(i + 1)), C(Opt(NumAt(e, "rmse_steady"), "")),
                           C(Opt(NumAt(e, "torque_abs_max"), "")), C(Opt(NumAt(e, "thrust_max"), "")),
                           C(Opt(NumAt(e, "cost"), "not finite"))});
      }
      if (shown < pareto.size()) {
        pt.note = std::to_string(shown) + " of " + std::to_string(pareto.size()) +
                  " points shown; tune.json lists all, with their gains.";
      } else {
        pt.note = "tune.json lists their gains.";
      }
      s.AddTable(std::move(pt));
    }
    doc.sections.push_back(std::move(s));
  }

  /// tune.json "sensitivity": each goal's normalised value against each tuned gain.
  void SensitivityTable(Section& s) {
    const ordered_json& rows = At(run.tune, "sensitivity");
    if (!rows.is_array() || rows.empty()) return;
    std::vector<std::string> metrics;
    for (const auto& r : rows) {
      for (const auto& g : At(r, "goals")) {
        const std::string m = StrAt(g, "metric");
        if (std::find(metrics.begin(), metrics.end(), m) == metrics.end()) metrics.push_back(m);
      }
    }
    if (metrics.empty()) return;
    const auto step = NumAt(rows.front(), "step");
    Table t{"tuning-sensitivity", "Sensitivity of each goal to each gain at the tuned point",
            {"Gain", "Tuned value"}, {}, ""};
    for (const auto& m : metrics) t.header.push_back(m);
    for (const auto& r : rows) {
      std::vector<Cell> row = {C(StrAt(r, "parameter")), C(Opt(NumAt(r, "value"), ""))};
      for (const auto& m : metrics) {
        std::string cell = "-";
        for (const auto& g : At(r, "goals")) {
          if (StrAt(g, "metric") == m) cell = Opt(NumAt(g, "per_step"), "not finite", 3);
        }
        row.push_back(C(cell));
      }
      t.rows.push_back(std::move(row));
    }
    t.note = "Change of each goal's normalised value (value/target; 1 = at its target) when the gain grows by " +
             (step ? Fmt(100.0 * *step, 2) : std::string("1")) +
             "% (central difference, one-sided at a bound; '-': the gain has no room in its box). "
             "Large entries are the gains the result is sensitive to; near 0 ones could be fixed.";
    s.AddTable(std::move(t));
  }

  std::string ConditionValue(const ordered_json& c, const std::string& key) const {
    const auto v = NumAt(c, key);
    if (v) return Fmt(*v);
    bool unbounded = false;
    for (const char* k : {"beta_1", "beta_2", "psi_max", "y_max"}) {
      unbounded = unbounded || BoolAt(At(At(run.certificate, "constants"), k), "unbounded");
    }
    return unbounded ? "n/a (not finite: the suprema are unbounded)" : "n/a (not finite)";
  }

  /// Stress and class-guarantee results (stress.json, guarantee.json): the assurance levels
  /// side by side, and the figures of each.
  void AssuranceSection() {
    if (run.stress.is_null() && run.guarantee.is_null()) return;
    Section s{"assurance", "Assurance over the declared envelope", {}};
    s.Paragraph("What each level shows, strongest first: a Theorem 1 certificate (a proof for the "
                "paper's plant, in its region); a class guarantee (probabilistic: with confidence "
                "1 - beta at most a share epsilon of the declared class violates a requirement, "
                "from N i.i.d. runs); a worst-case search (falsification: a counterexample when it "
                "finds one, otherwise only a margin); nominal runs only.");
    Table t{"assurance-table", "Assurance levels of these gains", {"Level", "Result", "Evidence"}, {}, ""};
    if (certified_present) {
      const std::string v = StrAt(run.certificate, "verdict", "unknown");
      t.rows.push_back({C("Theorem 1 certificate"),
                        C(v, v == "certified" ? Mark::kGood : v == "not_certified" ? Mark::kBad : Mark::kWarn),
                        C(StrAt(At(run.certificate, "claim"), "strength", "-") + " (certificate.json)")});
    }
    if (!run.guarantee.is_null()) {
      const ordered_json& g = run.guarantee;
      const bool holds = BoolAt(g, "holds");
      t.rows.push_back({C("Class guarantee"), C(holds ? "holds" : "not established", holds ? Mark::kGood : Mark::kBad),
                        C(StrAt(g, "statement"))});
    }
    if (!run.stress.is_null()) {
      const ordered_json& st = run.stress;
      const bool violated = BoolAt(st, "violated", true);
      const ordered_json& w = At(At(st, "worst"), "outcome");
      t.rows.push_back({C("Worst case found"),
                        C(violated ? "violation found" : "none found", violated ? Mark::kBad : Mark::kGood),
                        C("smallest margin " + Opt(NumAt(w, "margin"), "") + " (" + StrAt(w, "binding") + ") in " +
                          (At(st, "evaluations").is_number() ? std::to_string(At(st, "evaluations").get<long long>()) : "?") +
                          " evaluations, seed " + (At(st, "seed").is_number() ? std::to_string(At(st, "seed").get<long long>()) : "?"))});
    }
    s.AddTable(t);
    if (!run.guarantee.is_null()) {
      std::vector<std::string> a;
      for (const auto& x : At(run.guarantee, "assumptions")) {
        if (x.is_string()) a.push_back(x.get<std::string>());
      }
      if (!a.empty()) {
        s.Subheading("Assumptions of the class guarantee");
        s.List(a);
      }
    }
    if (!run.stress.is_null()) {
      Series steps{"worst margin so far", {}, {}, SeriesKind::kSteps, 6};
      Series all{"evaluated members", {}, {}, SeriesKind::kPoints, 1};
      long long k = 0;
      for (const auto& e : At(run.stress, "evaluations_list")) {
        const auto m = NumAt(e, "margin");
        if (m) {
          all.x.push_back(static_cast<double>(k));
          all.y.push_back(*m);
        }
        ++k;
      }
      for (const auto& c : At(run.stress, "convergence")) {
        const auto m = NumAt(c, "worst_margin");
        if (m && At(c, "evaluation").is_number()) {
          steps.x.push_back(At(c, "evaluation").get<double>());
          steps.y.push_back(*m);
        }
      }
      if (!steps.x.empty()) {
        steps.x.push_back(static_cast<double>(std::max<long long>(k - 1, 0)));
        steps.y.push_back(steps.y.back());
        Panel pn{"smallest requirement margin against evaluations", "evaluation", "margin (> 0: met)",
                 {all, steps}, false, false, false, {}, {}};
        FigureSpec f{"stress_convergence", "Worst-case search", "", 1, 1, 900, 460, {pn}};
        f.caption = "Each evaluated member's smallest margin and the worst so far; below zero a "
                    "requirement is violated. A search: the worst member found, not the worst that exists.";
        AddFigure(s, f);
      }
    }
    if (!run.guarantee.is_null()) {
      std::vector<double> margins;
      for (const auto& m : At(run.guarantee, "members")) {
        if (const auto v = NumAt(m, "margin")) margins.push_back(*v);
      }
      std::sort(margins.begin(), margins.end());
      if (!margins.empty()) {
        Series ms{"members, sorted", {}, {}, SeriesKind::kPoints, 2};
        for (std::size_t i = 0; i < margins.size(); ++i) {
          ms.x.push_back(static_cast<double>(i + 1) / static_cast<double>(margins.size()));
          ms.y.push_back(margins[i]);
        }
        Decimate(&ms.x, &ms.y, 2000);
        Panel pn{"smallest margin of each drawn member", "share of members (sorted by margin)",
                 "margin (> 0: met)", {ms}, false, false, false, {}, {}};
        FigureSpec f{"guarantee_margins", "Class guarantee: margins of the drawn members", "", 1, 1, 900, 460, {pn}};
        f.caption = "The empirical distribution of the members' smallest margins; the members below zero "
                    "violate a requirement.";
        AddFigure(s, f);
      }
    }
    doc.sections.push_back(std::move(s));
  }

  void CertifyMapSection() {
    if (run.certify_map.is_null()) return;
    const ordered_json& m = run.certify_map;
    const std::string xg = StrAt(m, "x_gain"), yg = StrAt(m, "y_gain");
    Section s{"certify-map", "Where each theorem proves the gains (" + xg + " x " + yg + ")", {}};
    Series both{"both prove", {}, {}, SeriesKind::kPoints, 2};
    Series quad{"the quadratic certificate proves", {}, {}, SeriesKind::kPoints, 1};
    Series t1{"Theorem 1 proves", {}, {}, SeriesKind::kPoints, 3};
    Series none{"neither proves", {}, {}, SeriesKind::kPoints, 4};
    Series own{"the problem's gains", {}, {}, SeriesKind::kPoints, 0};
    Table t{"certify-map-points", "Every point", {xg, yg, "Theorem 1", "Quadratic certificate", "proved ultimate max |e_p,i| [m]"}, {}, ""};
    int n1 = 0, nq = 0, total = 0;
    for (const auto& pt : At(m, "points")) {
      const auto x = NumAt(pt, "x"), y = NumAt(pt, "y");
      if (!x || !y) continue;
      // Theorem 1 proves only on interval evidence (strength "proved"); a sampled or trajectory
      // certificate is not a proof, and is drawn as "neither proves" (the table says which).
      const bool a = StrAt(pt, "theorem1") == "certified" && StrAt(pt, "theorem1_strength") == "proved";
      const bool b = StrAt(pt, "quadratic") == "certified";
      if (BoolAt(pt, "problem_gains")) {
        own.x.push_back(*x);
        own.y.push_back(*y);
      } else {
        Series& into = a && b ? both : b ? quad : a ? t1 : none;
        into.x.push_back(*x);
        into.y.push_back(*y);
        n1 += a ? 1 : 0;
        nq += b ? 1 : 0;
        ++total;
      }
      t.rows.push_back({C(Fmt(*x) + (BoolAt(pt, "problem_gains") ? " (problem)" : "")), C(Fmt(*y)),
                        C(StrAt(pt, "theorem1") + " (" + StrAt(pt, "theorem1_strength") + ")", a ? Mark::kGood : Mark::kInfo),
                        C(StrAt(pt, "quadratic"), b ? Mark::kGood : Mark::kInfo),
                        C(b ? Opt(NumAt(pt, "quadratic_ultimate_e_p"), "") : "-")});
    }
    s.Paragraph("Of " + std::to_string(total) + " grid points, Theorem 1 proves " + std::to_string(n1) +
                " (interval evidence only: the table gives every verdict with its strength)"
                " and the quadratic certificate proves " + std::to_string(nq) +
                ". Each point is a full verification of the problem with both blocks set to the "
                "point's values (quadtune verify, with and without --theorem quadratic).");
    std::vector<Series> series;
    for (Series* x : {&both, &quad, &t1, &none, &own}) {
      if (!x->x.empty()) series.push_back(*x);
    }
    Panel pn{"verdict of each theorem", xg + " [s]", yg + " [s]", series, false, true, true, {}, {}};
    FigureSpec f{"certify_map", "Certifiable region", "", 1, 1, 900, 600, {pn}};
    f.caption = "Log axes. Theorem 1 in the problem's certify mode and evidence; the quadratic "
                "certificate with the search budget of the run. A point not proved may still be "
                "safe: both are sufficient conditions.";
    AddFigure(s, f);
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void QuadraticCertificateSection() {
    if (!quadratic_present) return;
    const ordered_json& c = run.quadratic_certificate;
    Section s{"quadratic-certificate", "Quadratic certificate (V = |N z|^2 on the 23 error states)", {}};
    const std::string v = StrAt(c, "verdict", "unknown");
    s.Paragraph("Verdict: " + std::string(v == "certified" ? "PROVED" : v == "unknown" ? "UNKNOWN" : "NOT CERTIFIED") +
                ". " + (v == "certified" ? StrAt(c, "statement") : Capitalised(StrAt(c, "explanation"))));
    if (!GainsMatch(At(c, "gains"))) {
      s.Paragraph("Caution: the gains of certificate_quadratic.json differ from the gains of "
                  "problem.yaml; this certificate is about other gains.");
    }
    const ordered_json& l = At(c, "lyapunov");
    auto num = [&](const ordered_json& j, const char* key) { return Opt(NumAt(j, key), ""); };
    Table t{"quadratic-constants", "What is proved", {"Quantity", "Value", "Meaning"}, {}, ""};
    t.rows.push_back({C("lambda [1/s]"), C(num(l, "lambda")), C("decay rate of V on the linear part (Q2), proved")});
    t.rows.push_back({C("rho"), C(num(l, "rho")), C("proved bound on |N^-1 - M|")});
    t.rows.push_back({C("c"), C(num(c, "level")), C("invariant level: lambda sqrt(c) > 2 G(c) (Q4a)")});
    t.rows.push_back({C("G(c)"), C(num(c, "G_level")), C("proved bound on |N g| over {V <= c} and the box (Q3)")});
    t.rows.push_back({C("shells"), C(std::to_string(At(c, "shells").size())), C("levels crossed in bounded time (Q4b)")});
    t.rows.push_back({C("ultimate level"), C(num(c, "ultimate_level")), C("every solution from {V <= c} enters it and stays")});
    t.rows.push_back({C("time to it [s]"), C(num(c, "time_to_ultimate")), C("proved upper bound")});
    t.rows.push_back({C("|e_p| on {V <= c} [m]"), C(VecText(At(c, "e_p_bound"))), C("x, y, z, for all t")});
    t.rows.push_back({C("|e_p| ultimate [m]"), C(VecText(At(c, "e_p_ultimate_bound"))), C("x, y, z, after the time above")});
    t.note = "docs/quadratic-certificate.md states the theorem and how each number is proved; "
             "quadtune check-certificate re-proves (Q2) and re-checks every inequality.";
    s.AddTable(std::move(t));
    Table r{"quadratic-runs", "Refutation by simulation", {"Scenario", "Status", "V(z(0))", "max V", "max |e_p|_inf [m]", "after the time [m]"}, {}, ""};
    for (const auto& run_j : At(At(c, "refutation"), "runs")) {
      r.rows.push_back({C(StrAt(run_j, "scenario")), C(StrAt(run_j, "status")), C(num(run_j, "V0")),
                        C(num(run_j, "max_V")), C(num(run_j, "max_e_p")), C(num(run_j, "tail_max_e_p"))});
    }
    const auto& violations = At(At(c, "refutation"), "violations");
    r.note = violations.empty() ? "No run leaves what is proved."
                                : std::to_string(violations.size()) + " violation(s): see certificate_quadratic.json";
    s.AddTable(std::move(r));
    std::vector<std::string> notes_q;
    for (const auto& u : At(c, "uncovered")) notes_q.push_back("not covered: " + u.get<std::string>());
    for (const auto& n : At(c, "notes")) notes_q.push_back(n.get<std::string>());
    if (!notes_q.empty()) s.List(notes_q);
    doc.sections.push_back(std::move(s));
  }

  void Certificate() {
    if (!certified_present) return;
    const ordered_json& c = run.certificate;
    Section s{"certificate", "Certificate (Theorem 1 of Ha & Park)", {}};
    const std::string v = StrAt(c, "verdict", "unknown");
    s.Paragraph("Verdict: " + std::string(v == "certified" ? "CERTIFIED" : v == "not_certified" ? "NOT CERTIFIED" : "UNKNOWN") +
                " (mode " + StrAt(c, "mode") + ", evidence " + StrAt(c, "evidence") + "). " +
                Capitalised(StrAt(c, "explanation")));
    if (const std::string claim = StrAt(At(c, "claim"), "statement", ""); !claim.empty()) {
      s.Paragraph("Claim: " + claim + ".");
    }
    if (const std::string region = StrAt(At(c, "region"), "in_words", ""); !region.empty()) {
      s.Paragraph("Region the suprema cover: " + region + ".");
    }
    if (!CertificateGainsMatch()) {
      s.Paragraph("Caution: the gains of certificate.json differ from the gains of problem.yaml; "
                  "this certificate is about other gains.");
    }
    Table conds{"certificate-conditions", "Conditions", {"Condition", "lambda_min", "Margin", "Holds"}, {}, ""};
    for (const auto& k : At(c, "conditions")) {
      const bool holds = BoolAt(k, "holds");
      conds.rows.push_back({C(StrAt(k, "name")),
                            C(At(k, "lambda_min").is_number() ? Fmt(At(k, "lambda_min").get<double>()) : "-"),
                            C(ConditionValue(k, "margin")), C(holds ? "yes" : "no", holds ? Mark::kGood : Mark::kBad)});
    }
    conds.note = "A margin > 0 holds; lambda_min is the smallest eigenvalue of the condition's matrix "
                 "where it has one ('-': a scalar condition).";
    s.AddTable(std::move(conds));
    const ordered_json& k = At(c, "constants");
    Table ct{"certificate-constants", "Constants and their evidence", {"Constant", "Value", "Evidence", "Detail"}, {}, ""};
    const std::vector<std::pair<std::string, std::string>> names = {
        {"delta_d", "delta_d >= sup ||d'|| [m/s^3]"},
        {"delta_tau", "delta_tau >= sup ||tau_d'|| [rad/s^3]"},
        {"mu_1", "mu_1 (Assumption 2)"},
        {"beta_1", "beta_1 >= sup ||alpha_1'||"},
        {"beta_2", "beta_2 >= sup ||alpha_2'||"},
        {"psi_max", "Psi_max >= sup zeta^2 (1 + thetabar^2)"},
        {"y_max", "y_max >= sup max(sec^2 phi, sec^2 theta)"},
        {"eps", "eps"},
        {"mu_2", "mu_2 (invariant level of V_T)"},
        {"zeta_ref_min", "zeta_ref_min [m/s^2]"},
        {"e_pz0_max", "max |e_p,z(0)| [m]"}};
    for (const auto& [key, label] : names) {
      const ordered_json& e = At(k, key);
      if (e.is_null()) continue;
      std::string value;
      if (BoolAt(e, "unbounded")) {
        value = "unbounded";
      } else {
        value = Opt(NumAt(e, "value"), "not finite");
      }
      std::vector<std::string> detail;
      if (!StrAt(e, "scenario").empty()) detail.push_back("scenario " + StrAt(e, "scenario"));
      if (NumAt(e, "t")) detail.push_back("at t = " + Fmt(*NumAt(e, "t")) + " s");
      if (!StrAt(e, "found_by").empty()) detail.push_back("found by " + StrAt(e, "found_by"));
      if (NumAt(e, "samples")) detail.push_back(Fmt(*NumAt(e, "samples"), 8) + " samples");
      if (StrAt(e, "evidence") == "declared" && NumAt(e, "formula_value")) {
        detail.push_back("the formulas give " + Fmt(*NumAt(e, "formula_value")));
      }
      if (key == "mu_2" && At(e, "trials").is_array()) {
        detail.push_back(std::to_string(At(e, "trials").size()) + " mu_2 trials");
      }
      if (!StrAt(e, "note").empty()) detail.push_back(StrAt(e, "note"));
      ct.rows.push_back({C(label), C(value), C(StrAt(e, "evidence")), C(Join(detail, "; "))});
    }
    s.AddTable(std::move(ct));
    // The bound beside the error seen.
    std::optional<double> seen;
    std::string seen_from;
    for (const auto* m : scenario_metrics) {
      const auto e = NumAt(*m, "err_max_steady");
      if (e && (!seen || *e > *seen)) {
        seen = e;
        seen_from = "metrics.json, scenario " + StrAt(*m, "scenario");
      }
    }
    if (!seen) {
      for (const auto& r : At(At(c, "refutation"), "runs")) {
        const auto e = NumAt(r, "steady_error_max");
        if (e && (!seen || *e > *seen)) {
          seen = e;
          seen_from = "the certificate's refutation run, scenario " + StrAt(r, "scenario");
        }
      }
    }
    Table sum{"certificate-summary", "Result", {"Quantity", "Value"}, {}, ""};
    sum.rows.push_back({C("c0 (decay rate)"), C(ConditionValue(c, "c0") + (StrAt(c, "binding_condition").empty() ? "" : "; binding: " + StrAt(c, "binding_condition")))});
    sum.rows.push_back({C("c1"), C(ConditionValue(c, "c1") + (StrAt(c, "dominant_c1_term").empty() ? "" : "; dominant term: " + StrAt(c, "dominant_c1_term")))});
    sum.rows.push_back({C("mu_0 (ultimate level of V_T)"), C(ConditionValue(c, "mu_0"))});
    sum.rows.push_back({C("mu_2"), C(Opt(NumAt(At(k, "mu_2"), "value"), "not found"))});
    sum.rows.push_back({C("V_T(0)"), C(Opt(NumAt(c, "V_T0"), "") + (StrAt(c, "V_T0_scenario").empty() ? "" : " (scenario " + StrAt(c, "V_T0_scenario") + ")"))});
    const auto bound = NumAt(c, "position_bound");
    sum.rows.push_back({C("position bound: ultimately ||p - p_r|| <="),
                        C(bound ? Fmt(*bound) + " m" : ConditionValue(c, "position_bound"))});
    if (seen) {
      Mark mk = Mark::kNone;
      std::string text = Fmt(*seen) + " m (" + seen_from + ")";
      if (bound && v == "certified") {
        mk = *seen <= *bound ? Mark::kGood : Mark::kBad;
        text += *seen <= *bound ? "; within the bound (" + Fmt(*seen / *bound, 2) + " of it)" : "; ABOVE the bound";
      }
      sum.rows.push_back({C("max steady ||p - p_r|| seen in simulation"), C(text, mk)});
    }
    s.AddTable(std::move(sum));
    // Refutation.
    const ordered_json& ref = At(c, "refutation");
    Table rt{"certificate-refutation", "Refutation: V_T along simulated runs must stay below max(V_T(0), mu_2)",
             {"Scenario", "Status", "Noise", "V_T(0)", "max V_T", "Bound", "Steady max ||e_p|| [m]"}, {}, ""};
    for (const auto& r : At(ref, "runs")) {
      rt.rows.push_back({C(StrAt(r, "scenario")), C(StrAt(r, "status")), C(BoolAt(r, "noisy") ? "yes" : "no"),
                         C(Opt(NumAt(r, "V_T0"), "")), C(Opt(NumAt(r, "max_V_T"), "")),
                         C(Opt(NumAt(r, "V_T_bound"), "")), C(Opt(NumAt(r, "steady_error_max"), ""))});
    }
    const ordered_json& viol = At(ref, "violations");
    rt.note = std::string(BoolAt(ref, "checked") ? "Checked" : "Not checked (the certificate does not hold, so there is nothing to refute)") +
              "; violations: " + (viol.is_array() && !viol.empty() ? Join(viol.get<std::vector<std::string>>(), "; ") : std::string("none")) + ".";
    s.AddTable(std::move(rt));
    LyapunovFigure(s);
    s.AddTable(Ledger());
    doc.sections.push_back(std::move(s));
  }

  /// lyapunov.csv keeps the largest V_T of each stretch of samples, printed to 9 significant
  /// digits: its maximum equals the certificate's max_V_T to 5e-9 relative; 1e-7 leaves room
  /// and still tells a file of other gains (whose V_T differs in the leading digits).
  static constexpr double kLyapunovMatchRelTol = 1e-7;

  /// V_T(t) of the refutation runs against mu_2 and mu_0, and ||p - p_r||(t) against the
  /// certified position bound (lyapunov.csv, written by verify and tune).
  void LyapunovFigure(Section& s) {
    if (run.lyapunov.empty()) return;
    const ordered_json& c = run.certificate;
    for (const auto& l : run.lyapunov) {
      std::optional<double> max_vt;
      for (const auto& r : At(At(c, "refutation"), "runs")) {
        if (StrAt(r, "scenario") == l.scenario) max_vt = NumAt(r, "max_V_T");
      }
      double seen = 0.0;
      for (double v : l.V_T) seen = std::max(seen, v);
      if (!max_vt || std::abs(seen - *max_vt) > kLyapunovMatchRelTol * std::max(std::abs(*max_vt), 1e-300)) {
        notes.push_back("lyapunov.csv does not match certificate.json (scenario " + l.scenario +
                        "): the V_T figure is left out");
        return;
      }
    }
    const auto mu2 = NumAt(At(At(c, "constants"), "mu_2"), "value");
    const auto mu0 = NumAt(c, "mu_0");
    const auto bound = NumAt(c, "position_bound");
    double t0 = INFINITY, t1 = -INFINITY;
    for (const auto& l : run.lyapunov) {
      if (!l.t.empty()) {
        t0 = std::min(t0, l.t.front());
        t1 = std::max(t1, l.t.back());
      }
    }
    if (!(t1 > t0)) return;
    Panel vt{"Lyapunov function V_T along the runs", "t [s]", "V_T", {}, false, true, false, {}, {}};
    Panel ep{"position error along the runs", "t [s]", "||p - p_r|| [m]", {}, false, false, false, {}, {}};
    int style = 0;
    for (const auto& l : run.lyapunov) {
      Series a{l.scenario, l.t, l.V_T, SeriesKind::kLine, style};
      Series b{l.scenario, l.t, l.e_p, SeriesKind::kLine, style};
      // Log axis: V_T = 0 cannot be drawn; drop non-positive points.
      Series pos{a.title, {}, {}, SeriesKind::kLine, style};
      for (std::size_t i = 0; i < a.x.size(); ++i) {
        if (a.y[i] > 0.0) {
          pos.x.push_back(a.x[i]);
          pos.y.push_back(a.y[i]);
        }
      }
      vt.series.push_back(std::move(pos));
      ep.series.push_back(std::move(b));
      ++style;
    }
    const bool holds = StrAt(c, "verdict") == "certified";
    if (mu2 && *mu2 > 0.0) vt.series.push_back(HLine(t0, t1, *mu2, "mu_2 (invariant level)"));
    if (mu0 && *mu0 > 0.0 && std::isfinite(*mu0)) vt.series.push_back(HLine(t0, t1, *mu0, "mu_0 (ultimate level)"));
    if (bound && std::isfinite(*bound)) ep.series.push_back(HLine(t0, t1, *bound, "certified ultimate bound"));
    FigureSpec f{"lyapunov", "V_T(t) against mu_2", "", 2, 1, 900, 640, {vt, ep}};
    f.caption = std::string("V_T of the error coordinates along each refutation run (logarithmic axis) with the "
                            "invariant level mu_2 and the ultimate level mu_0 of the certificate (dash-dotted), "
                            "and the position error with the certified ultimate bound. ") +
                (holds ? "Theorem 1 (as certified) says V_T stays below max(V_T(0), mu_2) and tends below mu_0."
                       : "The certificate does not hold, so the levels are those of the closest attempt and bound nothing.") +
                " Each plotted point is the largest value of its stretch of samples (lyapunov.csv).";
    AddFigure(s, f);
  }

  /// Each assumption Theorem 1 rests on, and how this run stands on it.
  Table Ledger() const {
    const ordered_json& k = At(run.certificate, "constants");
    Table t{"assumption-ledger", "Assumption ledger", {"Assumption", "Status", "How"}, {}, ""};
    auto bound_row = [&](const std::string& label, const std::string& key, const std::string& unit) {
      const ordered_json& e = At(k, key);
      const std::string ev = StrAt(e, "evidence");
      const auto v = NumAt(e, "value");
      if (!v) {
        t.rows.push_back({C(label), C("violated", Mark::kBad), C("no finite bound (a jump in the signal)")});
      } else if (ev == "formula") {
        t.rows.push_back({C(label), C("checked", Mark::kGood),
                          C("exact bound " + Fmt(*v) + (unit.empty() ? "" : " " + unit) + " from the scenario formulas")});
      } else if (ev == "declared") {
        t.rows.push_back({C(label), C("assumed", Mark::kWarn),
                          C("declared " + Fmt(*v) + " " + unit + " in the certify section; the formulas give " +
                            Opt(NumAt(e, "formula_value"), ""))});
      } else {
        t.rows.push_back({C(label), C(ev.empty() ? "unknown" : ev, Mark::kWarn), C(Opt(v, ""))});
      }
    };
    bound_row("Assumption 1: ||d'|| <= delta_d", "delta_d", "m/s^3");
    bound_row("Assumption 1: ||tau_d'|| <= delta_tau", "delta_tau", "rad/s^3");
    bound_row("Assumption 2: reference and its first three derivatives bounded (mu_1)", "mu_1", "");
    const std::vector<std::pair<std::string, std::string>> sups = {
        {"beta_1", "beta_1 >= sup ||alpha_1'||"},
        {"beta_2", "beta_2 >= sup ||alpha_2'||"},
        {"psi_max", "Psi_max >= sup zeta^2 (1 + thetabar^2)"},
        {"y_max", "y_max >= sup max(sec^2 phi, sec^2 theta)"}};
    for (const auto& [key, label] : sups) {
      const ordered_json& e = At(k, key);
      if (e.is_null()) continue;
      const std::string ev = StrAt(e, "evidence");
      if (BoolAt(e, "unbounded") || !NumAt(e, "value")) {
        t.rows.push_back({C(label), C("fails", Mark::kBad), C("unbounded on the set: " + StrAt(e, "note", "no finite supremum"))});
      } else if (ev == "trajectory") {
        t.rows.push_back({C(label), C("bounded numerically", Mark::kWarn),
                          C("sup along the simulated runs only (" + Fmt(*NumAt(e, "value")) +
                            "): not a bound over the invariant set")});
      } else {
        t.rows.push_back({C(label), C("bounded numerically", Mark::kWarn),
                          C("largest of " + Opt(NumAt(e, "samples"), "", 8) +
                            " sampled and locally maximised points of the set (" + Fmt(*NumAt(e, "value")) +
                            "): an estimate from below of the true supremum, not a proof")});
      }
    }
    {
      const auto vt0 = NumAt(run.certificate, "V_T0");
      const auto mu2 = NumAt(At(k, "mu_2"), "value");
      if (vt0 && mu2) {
        const bool ok = *vt0 <= *mu2;
        t.rows.push_back({C("V_T(0) <= mu_2 (the run starts inside the invariant set)"),
                          C(ok ? "checked" : "violated", ok ? Mark::kGood : Mark::kBad),
                          C("V_T(0) = " + Fmt(*vt0) + ", mu_2 = " + Fmt(*mu2))});
      } else {
        t.rows.push_back({C("V_T(0) <= mu_2 (the run starts inside the invariant set)"), C("not evaluated", Mark::kWarn),
                          C("V_T(0) = " + Opt(vt0, "") + ", mu_2 = " + Opt(mu2, "not found"))});
      }
    }
    // What the theorem does not model.
    std::optional<double> sat;
    for (const auto* m : scenario_metrics) {
      const auto v = NumAt(*m, "saturation_fraction");
      if (v) sat = sat ? std::max(*sat, *v) : *v;
    }
    if (sat) {
      t.rows.push_back({C("No actuator saturation (the theorem's plant has no rotors)"),
                        C(*sat == 0.0 ? "assumed; holds in simulation" : "not covered", *sat == 0.0 ? Mark::kInfo : Mark::kBad),
                        C(*sat == 0.0 ? "no sample of the simulated runs saturates a rotor"
                                      : Percent(*sat) + " of the simulated samples are not flyable; the "
                                        "certificate says nothing about a saturated vehicle")});
    } else {
      t.rows.push_back({C("No actuator saturation (the theorem's plant has no rotors)"), C("assumed", Mark::kWarn),
                        C("not modelled by the theorem; no simulation in this run to check it")});
    }
    if (p) {
      std::vector<std::string> noisy, scaled;
      for (const auto& sc : p->scenarios) {
        if (sc.noise.enabled()) noisy.push_back(sc.name);
        if (sc.mass_scale != 1.0) scaled.push_back(sc.name);
      }
      t.rows.push_back({C("Exact measurements of q and q'"),
                        C(noisy.empty() ? "holds" : "not covered", noisy.empty() ? Mark::kGood : Mark::kWarn),
                        C(noisy.empty() ? "no scenario has measurement noise"
                                        : "scenarios with noise: " + Join(noisy, ", ") + " (outside the theorem's model)")});
      t.rows.push_back({C("Controller model = plant (m, J known)"),
                        C(scaled.empty() ? "holds" : "not covered", scaled.empty() ? Mark::kGood : Mark::kWarn),
                        C(scaled.empty() ? "every scenario flies the nominal mass"
                                         : "mass_scale != 1 in: " + Join(scaled, ", "))});
    }
    t.note = "checked: exact; bounded numerically: computed by sampling or simulation, not proved; "
             "assumed: taken as given; not covered: outside the theorem's model.";
    return t;
  }

  // -- A reproduce run: Section 4 of the paper, claim by claim -------------------------------

  static std::string ControllerName(const std::string& type) {
    if (type == "dob_dsc") return "DOB-DSC";
    if (type == "rb_smc") return "RB-SMC";
    return type;
  }

  /// The mark of a claim's verdict as quadtune reproduce words it.
  static Mark ClaimMark(const std::string& verdict) {
    auto starts = [&](const char* w) { return verdict.rfind(w, 0) == 0; };
    if (starts("reproduced") || starts("confirmed")) return Mark::kGood;
    if (starts("differs") || starts("refuted")) return Mark::kBad;
    if (starts("not reproduced") || starts("not comparable")) return Mark::kWarn;
    return Mark::kInfo;
  }

  static constexpr const char* kRbSmcReconstruction =
      "RB-SMC is not the paper's code: the paper names the controller of its reference [36] "
      "(robust backstepping sliding-mode control, tanh in place of sgn, gains by trial and "
      "error) but gives neither its law in full nor its gains. quadtune's RB-SMC is a "
      "reconstruction of [36]'s structure -- backstepping on the position loop giving the "
      "thrust and the desired attitude, sliding mode on the attitude loop -- written down in "
      "src/control/rb_smc_controller.h, and tuned here, as the paper says it did by hand, to at most "
      "DOB-DSC's steady RMSE with the gentlest inputs. Every RB-SMC number below is about this "
      "reconstruction.";

  /// DOB-DSC's and RB-SMC's metrics, each with its controller's name.
  std::vector<std::pair<std::string, const ordered_json*>> BothRuns() const {
    std::vector<std::pair<std::string, const ordered_json*>> v;
    for (const auto* m : scenario_metrics) v.emplace_back("DOB-DSC", m);
    for (const auto* m : rb_metrics) v.emplace_back("RB-SMC", m);
    return v;
  }

  void ReproduceRunItems(Section& s) {
    const ordered_json& tuning = At(run.reproduce, "rb_smc_tuning");
    std::vector<std::string> items;
    std::set<std::string> versions;
    for (const auto* j : {&run.reproduce, &run.metrics, &run.rb_smc_metrics}) {
      const std::string ver = StrAt(*j, "version");
      if (!ver.empty()) versions.insert(ver);
    }
    items.push_back("quadtune version of the run: " +
                    (versions.empty() ? std::string("not recorded") : Join({versions.begin(), versions.end()}, ", ")) +
                    "; of this report: " QUADTUNE_VERSION);
    const ordered_json& seed = At(tuning, "seed");
    const ordered_json& evals = At(tuning, "evaluations");
    items.push_back("RB-SMC tuning: seed " + (seed.is_number() ? seed.dump() : std::string("not recorded")) +
                    ", " + (evals.is_number() ? evals.dump() : std::string("n/a")) +
                    " evaluations (results do not depend on the thread count)");
    if (p) {
      std::vector<std::string> noise;
      for (const auto& sc : p->scenarios) {
        if (sc.noise.enabled()) noise.push_back(sc.name + " " + std::to_string(sc.noise.seed));
      }
      items.push_back(noise.empty() ? "measurement noise: none (the runs are deterministic)"
                                    : "measurement-noise seeds: " + Join(noise, ", "));
    }
    const std::string dir = run.dir;
    items.push_back("dob_dsc_problem.yaml and rb_smc_problem.yaml in the run directory are the resolved "
                    "problems (every default written out; RB-SMC's with its tuned gains): quadtune simulate " +
                    (fs::path(dir) / "dob_dsc_problem.yaml").string() + " and quadtune simulate " +
                    (fs::path(dir) / "rb_smc_problem.yaml").string() + " remake the runs of both controllers");
    items.push_back("rb_smc_gains.yaml holds RB-SMC's tuned gains for quadtune simulate/verify --gains; "
                    "reproduce.md is the command's own summary");
    items.push_back("inputs read by this report: " + Join(run.inputs, ", "));
    s.List(items);
  }

  void BuildReproduceVerdict() {
    Verdict& v = doc.verdict;
    v.question = "Does quadtune reproduce the paper's Section 4?";
    // The runs themselves.
    std::vector<std::string> stopped, scenarios;
    std::optional<double> seconds;
    for (const auto& [name, m] : BothRuns()) {
      const std::string sc = StrAt(*m, "scenario");
      if (std::find(scenarios.begin(), scenarios.end(), sc) == scenarios.end()) scenarios.push_back(sc);
      if (!seconds) seconds = NumAt(*m, "sim_seconds");
      if (StrAt(*m, "status") != "ok") {
        stopped.push_back(name + " " + sc + " stopped at t = " + Opt(NumAt(*m, "sim_seconds"), "") + " s (" +
                          StrAt(*m, "status") + ")");
      }
    }
    std::vector<std::string> bad_runs;
    if (scenario_metrics.empty() && rb_metrics.empty()) {
      v.items.push_back({"Runs", Mark::kInfo, "no dob_dsc_metrics.json or rb_smc_metrics.json: the runs' status is not known"});
    } else if (!stopped.empty()) {
      v.items.push_back({"Runs", Mark::kBad, Join(stopped, "; ")});
      bad_runs = stopped;
    } else {
      const ordered_json& evals = At(At(run.reproduce, "rb_smc_tuning"), "evaluations");
      std::string who = !scenario_metrics.empty() && !rb_metrics.empty()
                            ? "DOB-DSC (the paper's gains) and RB-SMC (tuned" +
                                  (evals.is_number() ? ", " + evals.dump() + " evaluations" : std::string()) + ")"
                        : !scenario_metrics.empty() ? "DOB-DSC (the paper's gains; no RB-SMC metrics)"
                                                    : "RB-SMC (no DOB-DSC metrics)";
      v.items.push_back({"Runs", Mark::kGood,
                         who + " ran " + Join(scenarios, " and ") + " to the end (" + Opt(seconds, "") + " s)"});
    }
    // The claims.
    const ordered_json& claims = At(run.reproduce, "claims");
    int good = 0, bad = 0, warn = 0, other = 0, n = 0;
    std::string headline;
    for (const auto& c : claims.is_array() ? claims : ordered_json::array()) {
      ++n;
      const std::string verdict = StrAt(c, "verdict", "no verdict");
      const Mark mk = ClaimMark(verdict);
      (mk == Mark::kGood ? good : mk == Mark::kBad ? bad : mk == Mark::kWarn ? warn : other) += 1;
      v.items.push_back({StrAt(c, "claim"), mk,
                         "paper " + StrAt(c, "paper", "-") + "; quadtune " + StrAt(c, "quadtune", "-") + ": " + verdict});
      const std::string what = StrAt(c, "claim");
      if (headline.empty() && what.find("RMSE") != std::string::npos && what.find("DOB-DSC") != std::string::npos) {
        headline = "DOB-DSC's steady RMSE is " + StrAt(c, "quadtune") + " against the paper's " + StrAt(c, "paper");
      }
    }
    std::string count = std::to_string(good) + " of " + std::to_string(n) + " claims reproduced or confirmed";
    if (bad > 0) count += ", " + std::to_string(bad) + (bad == 1 ? " differs or is refuted" : " differ or are refuted");
    if (warn > 0) count += ", " + std::to_string(warn) + " not reproduced or not comparable";
    if (other > 0) count += ", " + std::to_string(other) + " with another verdict";
    const std::string& detail = headline;
    if (n == 0) {
      v.mark = Mark::kInfo;
      v.answer = "Unknown: reproduce.json lists no claims.";
    } else if (!bad_runs.empty()) {
      v.mark = Mark::kBad;
      v.answer = "No: a run stopped early (" + Join(bad_runs, "; ") + "); " + count + ".";
    } else if (good == n) {
      v.mark = Mark::kGood;
      v.answer = "Yes: " + count + (detail.empty() ? "" : "; " + detail) + ".";
    } else if (good == 0) {
      v.mark = Mark::kBad;
      v.answer = "No: " + count + (detail.empty() ? "" : "; " + detail) + ".";
    } else {
      v.mark = Mark::kWarn;
      v.answer = "Partly: " + count + (detail.empty() ? "" : "; " + detail) + ".";
    }
    ordered_json items = ordered_json::array();
    for (const auto& it : v.items) {
      items.push_back({{"check", it.check}, {"mark", MarkName(it.mark)}, {"finding", it.finding}});
    }
    json["verdict"] = {{"question", v.question}, {"mark", MarkName(v.mark)}, {"answer", v.answer}, {"items", items}};
    json["claims"] = {{"total", n}, {"reproduced_or_confirmed", good}, {"differs_or_refuted", bad},
                      {"not_reproduced_or_not_comparable", warn}, {"other", other}};
  }

  void ClaimsSection() {
    Section s{"claims", "The paper's claims", {}};
    s.Paragraph("Each statement of Section 4 of the paper (" + StrAt(run.reproduce, "paper", "Ha & Park") +
                ") that a simulation can check, beside what quadtune finds (reproduce.json, claims). "
                "DOB-DSC flies the paper's gains on the paper's problem. RB-SMC is quadtune's "
                "reconstruction of the structure of the paper's reference [36] (src/control/rb_smc_controller.h; "
                "the paper gives neither its law in full nor its gains), tuned to DOB-DSC's steady RMSE: "
                "see the section RB-SMC below.");
    const ordered_json& claims = At(run.reproduce, "claims");
    if (!claims.is_array() || claims.empty()) {
      s.Paragraph("reproduce.json lists no claims.");
      doc.sections.push_back(std::move(s));
      return;
    }
    Table t{"claims-table", "", {"Claim", "Paper", "quadtune", "Verdict", "Cause and evidence"}, {}, ""};
    for (const auto& c : claims) {
      const std::string verdict = StrAt(c, "verdict", "no verdict");
      t.rows.push_back({C(StrAt(c, "claim")), C(StrAt(c, "paper", "-")), C(StrAt(c, "quadtune", "-")),
                        C(verdict, ClaimMark(verdict)), C(StrAt(c, "cause", "-"))});
    }
    t.note = "Verdicts: reproduced, confirmed (pass): quadtune finds what the paper states; differs, "
             "refuted (fail): quadtune finds otherwise, and the last column says why (refuted: the "
             "evidence shows the claim cannot hold with the paper's gains); not reproduced, not "
             "comparable (caution): the effect is weaker than stated, or the paper gives too little "
             "to compare with.";
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void ComparisonSection() {
    const ordered_json& rows = At(run.reproduce, "comparison_at_equal_tracking");
    if (!rows.is_array() || rows.empty()) return;
    Section s{"comparison", "At equal tracking: DOB-DSC against RB-SMC", {}};
    s.Paragraph("The comparison the paper's argument rests on (its Figures 2-4): RB-SMC tuned to at most "
                "DOB-DSC's steady RMSE on the nominal scenario, then both flown on every scenario "
                "(reproduce.json, comparison_at_equal_tracking).");
    Table t{"comparison-table", "",
            {"Controller", "Scenario", "Status", "Steady RMSE [m]", "Attitude settling [s]", "Peak F [N]", "RMS F [N]",
             "Peak |tau_i| [N m]", "RMS tau_i [N m]", "Thrust overshoot", "Not flyable"},
            {}, ""};
    for (const auto& r : rows) {
      const std::string status = StrAt(r, "status");
      const auto sat = NumAt(r, "saturation_fraction");
      t.rows.push_back({C(ControllerName(StrAt(r, "controller"))), C(StrAt(r, "scenario")),
                        C(status, status == "ok" ? Mark::kGood : Mark::kBad), C(Opt(NumAt(r, "rmse_steady"), "")),
                        C(Opt(NumAt(r, "settling_time_attitude"), "")), C(Opt(NumAt(r, "thrust_max"), "")),
                        C(Opt(NumAt(r, "thrust_rms"), "")), C(VecText(At(r, "torque_abs_max"), 3)),
                        C(VecText(At(r, "torque_rms"), 3)), C(Opt(NumAt(r, "input_overshoot_thrust"), "", 3)),
                        C(sat ? Percent(*sat) : "n/a")});
    }
    t.note = "Thrust overshoot: the transient peak of F over its steady-state peak, minus 1. Not flyable: the "
             "share of samples whose (F, tau) needs F <= 0 or a squared rotor speed outside [0, w_max^2] with "
             "the problem's (assumed) rotor data; the paper's plant has no rotors.";
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void ObserverSection() {
    const ordered_json& rows = At(run.reproduce, "observer_frequency_response");
    if (!rows.is_array() || rows.empty()) return;
    Section s{"observer", "The torque observer's frequency response", {}};
    s.Paragraph("Along the rotational loop, the torque observer (29) and e3' = -K3 e3 + tau_tilde - Y e2 make "
                "tau_tilde the output of a linear filter of tau_d: tau_tilde/tau_d = s(s + K3)/(s^2 + (K3 + L2) s "
                "+ K3 L2 + 1). Its gain at each axis' disturbance frequency, times the disturbance's amplitude, "
                "predicts the steady maximum of |tau_tilde| (reproduce.json, observer_frequency_response).");
    Table t{"observer-table", "",
            {"Axis", "w [rad/s]", "Amplitude of tau_d [rad/s^2]", "Filter gain", "Predicted max |tau_tilde| [rad/s^2]",
             "Simulated [rad/s^2]", "Simulated / predicted"},
            {}, ""};
    bool agree = true;
    for (const auto& r : rows) {
      const ordered_json& axis = At(r, "axis");
      const auto pred = NumAt(r, "predicted_tautilde"), sim = NumAt(r, "simulated_tautilde");
      std::string ratio = "n/a";
      if (pred && sim && *pred != 0.0) {
        ratio = Fmt(*sim / *pred, 3);
        agree = agree && std::fabs(*sim / *pred - 1.0) <= 0.05;
      } else {
        agree = false;
      }
      const int a = axis.is_number_integer() ? axis.get<int>() : -1;
      t.rows.push_back({C(a >= 0 && a < 3 ? std::string(1, "xyz"[a]) : std::string("?")), C(Opt(NumAt(r, "omega"), "")),
                        C(Opt(NumAt(r, "amplitude"), "")), C(Opt(NumAt(r, "gain"), "")), C(Opt(pred, "")),
                        C(Opt(sim, "")), C(ratio)});
    }
    t.note = agree ? "The simulation agrees with the prediction to 5% on every axis: with these gains no "
                     "simulation can bring tau_tilde down to the paper's 0.05 rad/s^2."
                   : "The simulation and the prediction differ by more than 5% on some axis (or a value is "
                     "missing): see the run's traces.";
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void SensitivitySection() {
    const ordered_json& rows = At(run.reproduce, "sensitivity");
    if (!rows.is_array() || rows.empty()) return;
    Section s{"sensitivity", "Sensitivity of DOB-DSC's numbers", {}};
    s.Paragraph("DOB-DSC with the paper's gains on the nominal scenario, one choice changed at a time -- the "
                "disturbances, and choices the paper does not state (window, initial attitude, integrator, "
                "control rate) -- to see which of them could explain the paper's numbers "
                "(reproduce.json, sensitivity). The first row is the run as the paper describes it.");
    Table t{"sensitivity-table", "",
            {"Variant", "Status", "Steady RMSE [m]", "RMSE / first row", "Max |d_tilde_i| [m/s^2]",
             "Max |tau_tilde_i| [rad/s^2]"},
            {}, ""};
    const auto base = NumAt(rows.front(), "rmse_steady");
    for (const auto& r : rows) {
      const std::string status = StrAt(r, "status");
      const auto rmse = NumAt(r, "rmse_steady");
      t.rows.push_back({C(StrAt(r, "variant")), C(status, status == "ok" ? Mark::kNone : Mark::kBad),
                        C(Opt(rmse, status == "ok" ? "" : "run stopped", 5)),
                        C(rmse && base && *base != 0.0 ? Fmt(*rmse / *base, 3) : std::string("n/a")),
                        C(VecText(At(r, "dtilde_max_steady"), 3)), C(VecText(At(r, "tautilde_max_steady"), 3))});
    }
    s.AddTable(std::move(t));
    doc.sections.push_back(std::move(s));
  }

  void RbSmcSection() {
    const ordered_json& tuning = At(run.reproduce, "rb_smc_tuning");
    const problem::Problem* rb = run.rb_smc_problem ? &*run.rb_smc_problem : nullptr;
    if (tuning.is_null() && !rb) return;
    Section s{"rb_smc", "RB-SMC: the comparison controller", {}};
    s.Paragraph(kRbSmcReconstruction);
    if (tuning.is_object()) {
      const ordered_json& seed = At(tuning, "seed");
      const ordered_json& evals = At(tuning, "evaluations");
      s.Paragraph("Tuned by quadtune reproduce: " + (evals.is_number() ? evals.dump() : std::string("n/a")) +
                  " evaluations, seed " + (seed.is_number() ? seed.dump() : std::string("not recorded")) + ", " +
                  (BoolAt(tuning, "feasible") ? "feasible" : "NOT feasible") + ", best cost " +
                  Opt(NumAt(tuning, "best_cost"), "no feasible point") +
                  ". Hard goal: steady RMSE at most DOB-DSC's; soft goals: peak |tau| and thrust overshoot, "
                  "each divided by DOB-DSC's value; the cost is the larger of the two ratios.");
      Table t{"rb-smc-stages", "Tuning stages", {"Stage", "Algorithm", "Evaluations", "Best cost", "Termination"}, {}, ""};
      int k = 0;
      for (const auto& st : At(tuning, "stages")) {
        const ordered_json& ev = At(st, "evaluations");
        t.rows.push_back({C(std::to_string(k++)), C(StrAt(st, "algorithm")), C(ev.is_number() ? ev.dump() : "n/a"),
                          C(Opt(NumAt(st, "best_cost"), "no feasible point")), C(StrAt(st, "termination"))});
      }
      if (!t.rows.empty()) s.AddTable(std::move(t));
    }
    if (rb && rb->controller.type == "rb_smc") {
      control::ControllerSpec spec = rb->controller;
      Table t{"rb-smc-gains", "RB-SMC's tuned gains (rb_smc_problem.yaml, rb_smc_gains.yaml)", {"Gain block", "Values"}, {}, ""};
      for (const auto& b : control::GainBlocks(&spec)) {
        std::vector<std::string> vals;
        for (int i = 0; i < b.size; ++i) vals.push_back(Fmt(b.data[i]));
        t.rows.push_back({C(b.name), C(Join(vals, ", "))});
      }
      const auto& o = spec.rb_smc.options;
      t.note = "Options: switching " + std::string(control::ToString(o.switching)) + ", thrust inversion " +
               std::string(control::ToString(o.thrust_inversion)) + ", attitude derivatives " +
               std::string(control::ToString(o.attitude_derivatives)) +
               " (src/control/rb_smc_controller.h says what each gain and option is).";
      s.AddTable(std::move(t));
    }
    doc.sections.push_back(std::move(s));
  }

  // -- Figures --------------------------------------------------------------------------------

  static constexpr std::size_t kMaxPoints = 1500;

  Series FromColumns(const TraceTable& t, const std::string& xc, const std::vector<std::string>& ycols,
                     const std::function<double(const std::vector<double>&)>& f, std::string title,
                     SeriesKind kind, int style) const {
    Series s;
    s.title = std::move(title);
    s.kind = kind;
    s.style = style;
    const auto* x = t.Column(xc);
    std::vector<const std::vector<double>*> ys;
    for (const auto& c : ycols) ys.push_back(t.Column(c));
    if (!x || std::any_of(ys.begin(), ys.end(), [](auto* y) { return y == nullptr; })) return s;
    std::vector<double> vals(ys.size());
    for (std::size_t i = 0; i < x->size(); ++i) {
      for (std::size_t k = 0; k < ys.size(); ++k) vals[k] = (*ys[k])[i];
      s.x.push_back((*x)[i]);
      s.y.push_back(f(vals));
    }
    Decimate(&s.x, &s.y, kMaxPoints);
    return s;
  }

  Series Col(const TraceTable& t, const std::string& xc, const std::string& yc, std::string title,
             SeriesKind kind, int style) const {
    return FromColumns(t, xc, {yc}, [](const std::vector<double>& v) { return v[0]; }, std::move(title), kind, style);
  }

  /// The `lo` and `hi` quantiles of the finite values of `v`; nullopt if none.
  static std::optional<std::pair<double, double>> RobustRange(std::vector<double> v, double lo, double hi) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
    if (v.empty()) return std::nullopt;
    std::sort(v.begin(), v.end());
    const auto at = [&v](double q) {
      return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
    };
    return std::make_pair(at(lo), at(hi));
  }

  static Series HLine(double t0, double t1, double y, std::string title) {
    Series s;
    s.title = std::move(title);
    s.kind = SeriesKind::kLimit;
    s.x = {t0, t1};
    s.y = {y, y};
    return s;
  }

  /// Traces of one scenario, drawn together in one set of time-response figures.
  struct TraceGroup {
    std::string scenario;
    std::vector<const TraceTable*> traces;
    std::vector<int> styles;   ///< Line style of each trace (its place in the group).
    std::string id_suffix;     ///< Figure ids: "" for the first group, "_<scenario>" for the others.
    std::string title_suffix;  ///< Figure titles: "" when the run has one group.
    bool noisy = false;        ///< The scenario has measurement noise (paper Figure 6).
  };

  /// The traces by scenario, in the order of their first trace.
  std::vector<TraceGroup> TraceGroups() const {
    std::vector<TraceGroup> groups;
    for (const auto& t : run.traces) {
      auto it = std::find_if(groups.begin(), groups.end(), [&](const TraceGroup& g) { return g.scenario == t.scenario; });
      if (it == groups.end()) {
        groups.push_back({t.scenario, {}, {}, "", "", false});
        it = std::prev(groups.end());
      }
      it->styles.push_back(static_cast<int>(it->traces.size()));
      it->traces.push_back(&t);
    }
    std::set<std::string> used;
    for (std::size_t i = 0; i < groups.size(); ++i) {
      TraceGroup& g = groups[i];
      if (p) {
        for (const auto& sc : p->scenarios) {
          if (sc.name == g.scenario) g.noisy = sc.noise.enabled();
        }
      }
      if (groups.size() == 1) break;
      g.title_suffix = " (scenario " + (g.scenario.empty() ? std::string("unnamed") : g.scenario) + ")";
      if (i == 0) continue;
      std::string id;
      for (char c : g.scenario) {
        id += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
      }
      if (id.empty() || used.count(id)) id += std::to_string(i);
      used.insert(id);
      g.id_suffix = "_" + id;
    }
    return groups;
  }

  static std::string TraceCaption(const TraceGroup& g) {
    std::vector<std::string> parts;
    for (const auto* t : g.traces) parts.push_back("\"" + t->label + "\" " + t->source);
    return "Scenario " + g.scenario + "; " + Join(parts, "; ") + ".";
  }

  /// Panels of one signal per axis, one series per trace of the group.
  Panel AxisPanel(const TraceGroup& g, const std::string& title, const std::string& ylabel, const std::string& col,
                  const std::string& desired_col = "") const {
    Panel pn;
    pn.title = title;
    pn.xlabel = "t [s]";
    pn.ylabel = ylabel;
    for (std::size_t i = 0; i < g.traces.size(); ++i) {
      pn.series.push_back(Col(*g.traces[i], "t_s", col, g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
    }
    if (!desired_col.empty() && !g.traces.empty()) {
      pn.series.push_back(Col(*g.traces.front(), "t_s", desired_col,
                             "desired" + (g.traces.size() > 1 ? " (" + g.traces.front()->label + ")" : std::string()),
                             SeriesKind::kReference, 0));
    }
    return pn;
  }

  /// Where the paper shows a figure: Figures 2 (DOB-DSC) and 3 (RB-SMC) without noise, 4
  /// (inputs), 5 (velocities), 6 (with noise, DOB-DSC only).
  static std::string PaperRef(const std::string& figure, bool noisy) {
    static const std::map<std::string, std::pair<std::string, std::string>> refs = {
        {"trajectory", {"a", "6a"}},     {"attitude", {"b", "6b"}},
        {"position_error", {"c", "6c"}}, {"attitude_error", {"d", "6d"}}};
    if (const auto it = refs.find(figure); it != refs.end()) {
      if (noisy) return "(paper Figure " + it->second.second + ", DOB-DSC with noise)";
      return "(paper Figures 2" + it->second.first + " for DOB-DSC and 3" + it->second.first + " for RB-SMC)";
    }
    std::string ref = figure == "observer_errors" ? "Figure 2e, f"
                      : figure == "inputs"        ? "Figure 4"
                      : figure == "velocities"    ? "Figure 5"
                                                  : "";
    if (ref.empty()) return "";
    return noisy ? "(the paper shows these without noise only: its " + ref + ")" : "(paper " + ref + ")";
  }

  void TraceFigures(Section& s, const TraceGroup& g) {
    if (g.traces.empty()) return;
    const TraceTable& t0 = *g.traces.front();
    const auto* tcol = t0.Column("t_s");
    if (!tcol || tcol->empty()) {
      notes.push_back(g.title_suffix.empty() ? "the trace has no rows: the time-response figures are left out"
                                             : "the traces of scenario " + g.scenario +
                                                   " have no rows: its time-response figures are left out");
      return;
    }
    const double tmin = tcol->front(), tmax = tcol->back();
    const std::string cap = TraceCaption(g);
    const std::size_t n = g.traces.size();
    auto spec = [&](const std::string& id, const std::string& title, int rows, int cols, int w, int h) {
      return FigureSpec{id + g.id_suffix, title + g.title_suffix, "", rows, cols, w, h, {}};
    };
    auto ref = [&](const std::string& id) { return PaperRef(id, g.noisy); };
    {  // The trajectory.
      FigureSpec f = spec("trajectory", "Trajectory", 1, 2, 1000, 470);
      Panel xy{"x-y plane", "x [m]", "y [m]", {}, true, false, false, {}, {}};
      Panel xz{"x-z plane", "x [m]", "z [m]", {}, false, false, false, {}, {}};
      xy.series.push_back(Col(t0, "xr_m", "yr_m", "reference", SeriesKind::kReference, 0));
      xz.series.push_back(Col(t0, "xr_m", "zr_m", "reference", SeriesKind::kReference, 0));
      for (std::size_t i = 0; i < n; ++i) {
        xy.series.push_back(Col(*g.traces[i], "x_m", "y_m", g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
        xz.series.push_back(Col(*g.traces[i], "x_m", "z_m", g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
      }
      f.panels = {xy, xz};
      f.caption = "Position p against the reference p_r (dotted), projected on the x-y plane (equal scales) and the x-z plane " + ref("trajectory") + ". " + cap;
      AddFigure(s, f);
    }
    {  // Position errors.
      FigureSpec f = spec("position_error", "Position errors", 3, 1, 900, 720);
      f.panels = {AxisPanel(g, "e_x = x - x_r", "e_x [m]", "ex_m"), AxisPanel(g, "e_y = y - y_r", "e_y [m]", "ey_m"),
                  AxisPanel(g, "e_z = z - z_r", "e_z [m]", "ez_m")};
      f.caption = "Tracking errors p - p_r per axis " + ref("position_error") + ". " + cap;
      AddFigure(s, f);
    }
    {  // Euler angles with the desired ones.
      FigureSpec f = spec("attitude", "Euler angles", 3, 1, 900, 720);
      f.panels = {AxisPanel(g, "roll φ", "φ [rad]", "phi_rad", "phi_d_rad"),
                  AxisPanel(g, "pitch θ", "θ [rad]", "theta_rad", "theta_d_rad"),
                  AxisPanel(g, "yaw ψ", "ψ [rad]", "psi_rad", "psi_d_rad")};
      f.caption = "Roll, pitch and yaw, with the desired angles q_d = (atan ᾱ11, atan ᾱ12, ψ_r) of the law dotted " + ref("attitude") + ". " + cap;
      AddFigure(s, f);
    }
    {  // Attitude errors.
      FigureSpec f = spec("attitude_error", "Attitude errors", 3, 1, 900, 720);
      const char* names[3][3] = {{"φ - φ_d", "phi_rad", "phi_d_rad"},
                                 {"θ - θ_d", "theta_rad", "theta_d_rad"},
                                 {"ψ - ψ_d (wrapped)", "psi_rad", "psi_d_rad"}};
      for (const auto& nm : names) {
        Panel pn{nm[0], "t [s]", std::string(nm[0]) + " [rad]", {}, false, false, false, {}, {}};
        if (std::string(nm[1]) == "psi_rad") pn.ylabel = "ψ - ψ_d [rad]";
        for (std::size_t i = 0; i < n; ++i) {
          pn.series.push_back(FromColumns(*g.traces[i], "t_s", {nm[1], nm[2]},
                                         [](const std::vector<double>& v) {
                                           return std::remainder(v[0] - v[1], 2.0 * M_PI);
                                         },
                                         g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
        }
        f.panels.push_back(pn);
      }
      f.caption = "Attitude errors q - q_d, the yaw error wrapped to (-π, π] " + ref("attitude_error") + ". " + cap;
      AddFigure(s, f);
    }
    {  // Observer errors: only controllers with disturbance observers (RB-SMC has none: its
       // d - d̂ would be the disturbance itself).
      TraceGroup obs = g;
      obs.traces.clear();
      obs.styles.clear();
      std::vector<std::string> left_out;
      for (std::size_t i = 0; i < n; ++i) {
        if (g.traces[i]->controller == "rb_smc") {
          left_out.push_back(g.traces[i]->label);
        } else {
          obs.traces.push_back(g.traces[i]);
          obs.styles.push_back(g.styles[i]);
        }
      }
      const std::string why = " has no disturbance observer (d̂ = τ̂_d = 0): its d - d̂ and τ_d - τ̂_d would be the disturbances themselves";
      if (obs.traces.empty()) {
        notes.push_back("no disturbance-observer figure" + (g.title_suffix.empty() ? std::string() : " for scenario " + g.scenario) +
                        ": " + Join(left_out, ", ") + why);
      } else {
        FigureSpec f = spec("observer_errors", "Disturbance-observer errors", 3, 2, 1000, 760);
        const char* ax[3] = {"1", "2", "3"};
        for (int k = 0; k < 3; ++k) {
          f.panels.push_back(AxisPanel(obs, std::string("force-observer error, axis ") + ax[k],
                                       std::string("d_") + ax[k] + " - d\u0302_" + ax[k] + " [m/s^2]",
                                       std::string("dtilde") + ax[k]));
          f.panels.push_back(AxisPanel(obs, std::string("torque-observer error, axis ") + ax[k],
                                       std::string("τ_{d") + ax[k] + "} - τ\u0302_{d" + ax[k] + "} [rad/s^2]",
                                       std::string("tautilde") + ax[k]));
        }
        f.caption = "Force-observer errors d - d̂ (left) and torque-observer errors τ_d - τ̂_d (right) " + ref("observer_errors") + ". " +
                    (left_out.empty() ? std::string() : Join(left_out, ", ") + " is left out: it" + why + ". ") + TraceCaption(obs);
        AddFigure(s, f);
      }
    }
    {  // Inputs.
      FigureSpec f = spec("inputs", "Control inputs", 2, 2, 1000, 640);
      Panel F = AxisPanel(g, "thrust F", "F [N]", "F_N");
      if (p) {
        F.series.push_back(HLine(tmin, tmax, p->airframe.MaxThrust(), "4 b w_max^2"));
        F.series.push_back(HLine(tmin, tmax, 0.0, "F = 0"));
      }
      f.panels = {F, AxisPanel(g, "torque τ_1", "τ_1 [N m]", "tau1_Nm"), AxisPanel(g, "torque τ_2", "τ_2 [N m]", "tau2_Nm"),
                  AxisPanel(g, "torque τ_3", "τ_3 [N m]", "tau3_Nm")};
      std::string coarse;
      if (p && p->output.trace_period > 1.5 * p->simulation.sample_period) {
        coarse = "The trace holds a sample every " + Fmt(p->output.trace_period) +
                 " s (output.trace_period): the peaks of the results tables, taken every " +
                 Fmt(p->simulation.sample_period) + " s, can be higher than drawn. ";
      }
      f.caption = "Commanded thrust F and torques τ " + ref("inputs") + "; the thrust limits of four rotors are dash-dotted. " + coarse + cap;
      AddFigure(s, f);
    }
    if (!p) {  // Without the problem the limits are unknown: the squared speeds as they are.
      FigureSpec f = spec("rotor_speeds", "Squared rotor speeds", 2, 2, 1000, 640);
      for (int r = 1; r <= 4; ++r) {
        f.panels.push_back(AxisPanel(g, "rotor " + std::to_string(r), "w_" + std::to_string(r) + "^2 [rad^2/s^2]",
                                     "w" + std::to_string(r) + "_sq"));
      }
      f.caption = "Squared rotor speeds w_i^2 that the inverse mixer (3) needs for the commanded (F, τ). Without "
                  "problem.yaml the rotors' limits are unknown, so none is drawn. " + cap;
      AddFigure(s, f);
    } else {  // Rotor usage against the limits: w_i^2 / w_max^2, so that 1 is the limit on every panel.
      const std::vector<model::Rotor> rotors = p->airframe.Rotors();
      const int n_rotors = static_cast<int>(rotors.size());
      FigureSpec f = spec("rotor_speeds", "Rotor usage", (n_rotors + 1) / 2, 2, 1000, 300 * ((n_rotors + 1) / 2) + 40);
      std::vector<std::string> clipped;
      for (int r = 1; r <= n_rotors; ++r) {
        const model::Rotor& ro = rotors[static_cast<std::size_t>(r - 1)];
        const double w2max = ro.w_max > 0.0 ? ro.w_max * ro.w_max : 1.0;
        const std::string c = "w" + std::to_string(r) + "_sq";
        Panel pr{"rotor " + std::to_string(r), "t [s]", "w_" + std::to_string(r) + "^2 / w_{max}^2", {}, false, false, false, {}, {}};
        std::vector<double> all;
        for (std::size_t i = 0; i < n; ++i) {
          pr.series.push_back(FromColumns(*g.traces[i], "t_s", {c}, [w2max](const std::vector<double>& v) { return v[0] / w2max; },
                                          g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
          all.insert(all.end(), pr.series.back().y.begin(), pr.series.back().y.end());
        }
        pr.series.push_back(HLine(tmin, tmax, 1.0, "limit w_max^2"));
        if (ro.w_min > 0.0) pr.series.push_back(HLine(tmin, tmax, ro.w_min * ro.w_min / w2max, "w_min^2"));
        pr.series.push_back(HLine(tmin, tmax, 0.0, ""));
        // The y range holds 0, the limit and 99% of the samples: a spike (at t = 0 the
        // controller meets the full initial error) is clipped, and said, instead of setting
        // the scale so that the rest and the limit line cannot be seen.
        if (const auto range = RobustRange(all, 0.005, 0.995)) {
          const double lo = std::min(-0.05, range->first), hi = std::max(1.1, range->second);
          const double pad = 0.05 * (hi - lo);
          pr.ymin = lo - pad;
          pr.ymax = hi + pad;
          const auto [mn, mx] = std::minmax_element(all.begin(), all.end());
          if (*mx > *pr.ymax || *mn < *pr.ymin) {
            clipped.push_back("rotor " + std::to_string(r) + " (from " + Fmt(*mn) + " to " + Fmt(*mx) + ")");
          }
        }
        f.panels.push_back(pr);
      }
      f.caption = "Rotor usage w_i^2 / w_max^2: the squared speeds that the inverse mixer (3) needs for the commanded (F, τ), as a "
                  "share of the limit (1, dash-dotted; w_max = " + Fmt(p->airframe.w_max) + " rad/s" +
                  "). Outside [w_min^2 / w_max^2, 1] the command is not flyable. " +
                  (clipped.empty() ? std::string()
                                   : "The y range holds about 99% of the samples drawn; outside it, clipped: " + Join(clipped, ", ") + ". ") +
                  cap;
      AddFigure(s, f);
    }
    {  // Velocities.
      FigureSpec f = spec("velocities", "Linear and angular velocities", 3, 2, 1000, 760);
      const char* lin[3][2] = {{"vx_mps", "x"}, {"vy_mps", "y"}, {"vz_mps", "z"}};
      const char* ang[3][2] = {{"phi_dot_radps", "φ"}, {"theta_dot_radps", "θ"}, {"psi_dot_radps", "ψ"}};
      for (int k = 0; k < 3; ++k) {
        f.panels.push_back(AxisPanel(g, std::string("velocity ") + lin[k][1], std::string("d") + lin[k][1] + "/dt [m/s]", lin[k][0]));
        f.panels.push_back(AxisPanel(g, std::string("rate ") + ang[k][1], std::string("d") + ang[k][1] + "/dt [rad/s]", ang[k][0]));
      }
      f.caption = "Linear velocities p' (left) and Euler-angle rates q' (right) " + ref("velocities") + ". " + cap;
      AddFigure(s, f);
    }
  }

  /// The scenario of `name` in the problem, or null.
  const scenario::Scenario* ScenarioNamed(const std::string& name) const {
    if (!p) return nullptr;
    for (const auto& sc : p->scenarios) {
      if (sc.name == name) return &sc;
    }
    return nullptr;
  }

  /// A setpoint: the reference holds still (its file spelling, setpoint or sinusoids without
  /// motion, does not matter; a saved problem writes every reference as sinusoids).
  static bool HoldsStill(const scenario::Reference& r) {
    const auto still = [](const scenario::SinusoidSignal& sig) {
      return std::all_of(sig.terms.begin(), sig.terms.end(),
                         [](const scenario::SinusoidTerm& t) { return t.amplitude == 0.0 || t.omega == 0.0; });
    };
    return std::all_of(r.position().begin(), r.position().end(), still) && still(r.yaw());
  }

  /// The first screen after the verdict: the time response of the first scenario, before and
  /// after tuning when the run is a tune, and the step-response numbers of setpoint scenarios.
  void ResponseSection() {
    if (run.traces.empty()) return;
    const std::vector<TraceGroup> groups = TraceGroups();
    const TraceGroup& g = groups.front();
    const auto* tcol = g.traces.front()->Column("t_s");
    if (!tcol || tcol->empty()) return;
    Section s{"response", tuned ? "Time response before and after tuning" : "Time response", {}};
    Panel ep{"position error ||p - p_r||", "t [s]", "||p - p_r|| [m]", {}, false, false, false, {}, {}};
    Panel qp{"attitude error ||q - q_d||", "t [s]", "||q - q_d|| [deg]", {}, false, false, false, {}, {}};
    for (std::size_t i = 0; i < g.traces.size(); ++i) {
      ep.series.push_back(FromColumns(*g.traces[i], "t_s", {"ex_m", "ey_m", "ez_m"},
                                      [](const std::vector<double>& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); },
                                      g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
      qp.series.push_back(FromColumns(*g.traces[i], "t_s", {"phi_rad", "phi_d_rad", "theta_rad", "theta_d_rad", "psi_rad", "psi_d_rad"},
                                      [](const std::vector<double>& v) {
                                        double acc = 0.0;
                                        for (int k = 0; k < 3; ++k) {
                                          const double d = std::remainder(v[2 * k] - v[2 * k + 1], 2.0 * M_PI);
                                          acc += d * d;
                                        }
                                        return std::sqrt(acc) * 180.0 / M_PI;
                                      },
                                      g.traces[i]->label, SeriesKind::kLine, g.styles[i]));
    }
    FigureSpec f{"response", std::string(tuned ? "Before and after tuning" : "Time response") + g.title_suffix, "", 1, 2, 1000, 360, {ep, qp}};
    f.caption = "The size of the position error and of the attitude error (yaw wrapped) over the run" +
                std::string(tuned ? ", with the initial and the tuned gains" : "") + ". " + TraceCaption(g) +
                (groups.size() > 1 ? " The other scenarios are in the time-response figures below." : "");
    AddFigure(s, f);
    StepTable(s, groups);
    doc.sections.push_back(std::move(s));
  }

  /// Rise time, overshoot and settling time of each position axis of each setpoint scenario
  /// (report/step_response.h): the numbers PX4 autotune and systune users compare.
  void StepTable(Section& s, const std::vector<TraceGroup>& groups) {
    Table t{"step-response", "Step response of setpoint scenarios", {"Scenario", "Gains", "Axis", "Step", "Rise time (10-90%)", "Overshoot", "Settling time (2%)", "Final error"}, {}, ""};
    double period = 0.0;
    for (const TraceGroup& g : groups) {
      const scenario::Scenario* sc = ScenarioNamed(g.scenario);
      if (!sc || !HoldsStill(sc->reference)) continue;
      for (const TraceTable* tr : g.traces) {
        const auto* tc = tr->Column("t_s");
        if (!tc || tc->size() < 2) continue;
        period = std::max(period, (*tc)[1] - (*tc)[0]);
        const char* axes[3][2] = {{"x", "ex_m"}, {"y", "ey_m"}, {"z", "ez_m"}};
        for (const auto& ax : axes) {
          const auto* e = tr->Column(ax[1]);
          if (!e) continue;
          // A step is an initial offset above 1 mm: smaller ones are within sensor noise.
          const auto r = MeasureStep(*tc, *e, 1e-3);
          if (!r) continue;
          t.rows.push_back({C(g.scenario), C(tr->label), C(ax[0]), C(Fmt(r->step, 3) + " m"),
                            C(r->rise_time ? Fmt(*r->rise_time, 3) + " s" : "not reached", r->rise_time ? Mark::kNone : Mark::kWarn),
                            C(Fmt(100.0 * r->overshoot, 3) + " %"),
                            C(r->settling_time ? Fmt(*r->settling_time, 3) + " s" : "not settled", r->settling_time ? Mark::kNone : Mark::kWarn),
                            C(Fmt(r->final_error, 3) + " m")});
        }
      }
    }
    if (t.rows.empty()) return;
    t.note = "The step is the initial offset e(0) = p(0) - p_r on each axis with more than 1 mm; rise, overshoot and "
             "settling are of the normalised response 1 - e(t)/e(0), read from the trace (one sample every " +
             Fmt(period) + " s, crossings interpolated).";
    s.AddTable(std::move(t));
  }

  /// The evaluation number of each trial on the convergence figure's axis: the initial point is
  /// 0, start s's evaluation i is 1 + (evaluations of the starts before s) + i.
  std::vector<double> TrialAxis() const {
    std::vector<long long> offset;
    long long acc = 1;
    for (const auto& st : At(run.tune, "starts")) {
      offset.push_back(acc);
      acc += At(st, "evaluations").is_number() ? At(st, "evaluations").get<long long>() : 0;
    }
    std::vector<double> x;
    for (const Trial& t : run.trials) {
      x.push_back(t.start < 0 ? 0.0
                              : static_cast<double>((static_cast<std::size_t>(t.start) < offset.size() ? offset[static_cast<std::size_t>(t.start)] : 1) + t.index));
    }
    return x;
  }

  /// Every trial of the journal (not only the improvements): its cost, feasible or not, and how
  /// far an infeasible one is from meeting the hard goals; the running best of each shows the
  /// search's progress before the first feasible point as well as after it.
  void TrialsFigure(Section& s) {
    if (run.trials.empty()) return;
    const std::vector<double> x = TrialAxis();
    std::vector<std::size_t> order(run.trials.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&x](std::size_t a, std::size_t b) { return x[a] < x[b]; });
    Series feas{"feasible", {}, {}, SeriesKind::kPoints, 0, {}};
    Series infeas{"infeasible", {}, {}, SeriesKind::kPoints, 1, {}};
    Series best{"best feasible so far", {}, {}, SeriesKind::kSteps, 6, {}};
    Series viol{"infeasible", {}, {}, SeriesKind::kPoints, 1, {}};
    Series least{"smallest violation so far", {}, {}, SeriesKind::kSteps, 6, {}};
    double best_cost = INFINITY, least_violation = INFINITY;
    double lo = INFINITY, hi = -INFINITY, vlo = INFINITY, vhi = -INFINITY;
    for (std::size_t i : order) {
      const Trial& t = run.trials[i];
      if (std::isfinite(t.cost)) {
        (t.feasible ? feas : infeas).x.push_back(x[i]);
        (t.feasible ? feas : infeas).y.push_back(t.cost);
        lo = std::min(lo, t.cost);
        hi = std::max(hi, t.cost);
      }
      if (t.feasible && t.cost < best_cost) {
        best_cost = t.cost;
        best.x.push_back(x[i]);
        best.y.push_back(t.cost);
      }
      if (!t.feasible && std::isfinite(t.violation) && t.violation > 0.0) {
        viol.x.push_back(x[i]);
        viol.y.push_back(t.violation);
        vlo = std::min(vlo, t.violation);
        vhi = std::max(vhi, t.violation);
        if (t.violation < least_violation) {
          least_violation = t.violation;
          least.x.push_back(x[i]);
          least.y.push_back(t.violation);
        }
      }
    }
    if (!best.x.empty()) {
      best.x.push_back(x[order.back()]);
      best.y.push_back(best.y.back());
    }
    if (!least.x.empty()) {
      least.x.push_back(x[order.back()]);
      least.y.push_back(least.y.back());
    }
    Panel cp{"cost of every evaluation", "evaluation (all starts, in start order)", "cost (soft goals, normalised)", {}, false,
             lo > 0 && hi / lo > 10.0, false, {}, {}};
    for (Series* sr : {&infeas, &feas, &best}) {
      if (!sr->x.empty()) cp.series.push_back(*sr);
    }
    if (cp.series.empty()) return;
    FigureSpec f{"trials", "Every evaluation", "", 1, 1, 900, 440, {cp}};
    const std::size_t n_infeasible = static_cast<std::size_t>(
        std::count_if(run.trials.begin(), run.trials.end(), [](const Trial& t) { return !t.feasible; }));
    if (!viol.x.empty()) {
      Panel vp{"violation of the hard goals (infeasible evaluations)", "evaluation (all starts, in start order)",
               "largest constraint (normalised, > 0: missed)", {viol, least}, false, vhi / vlo > 10.0, false, {}, {}};
      f.rows = 2;
      f.height = 760;
      f.panels.push_back(vp);
    }
    f.caption = "All " + std::to_string(run.trials.size()) + " evaluations of journal.jsonl (" + std::to_string(n_infeasible) +
                " infeasible), not only those that improved: the cost of each" +
                (viol.x.empty() ? std::string(".")
                                : std::string(", and below, how far each infeasible one is from meeting the hard goals (the largest "
                                              "normalised constraint, value/target - 1). The smallest violation so far shows the "
                                              "progress of the search before its first feasible point.")) +
                (best.x.empty() ? " No evaluation was feasible." : "");
    AddFigure(s, f);
  }

  /// Parallel coordinates of the gains: every evaluated point as a polyline across the tuned
  /// gains, each at its place in its box (0 = min, 1 = max; log boxes on the log scale).
  void ParallelFigure(Section& s) {
    const ordered_json& params = At(run.tune, "parameters");
    if (run.trials.empty() || !params.is_array() || params.empty()) return;
    const std::size_t n = params.size();
    std::vector<std::size_t> feasible, infeasible;
    for (std::size_t i = 0; i < run.trials.size(); ++i) {
      if (run.trials[i].u.size() != n) continue;
      (run.trials[i].feasible && std::isfinite(run.trials[i].cost) ? feasible : infeasible).push_back(i);
    }
    std::stable_sort(feasible.begin(), feasible.end(), [this](std::size_t a, std::size_t b) { return run.trials[a].cost < run.trials[b].cost; });
    // Thousands of polylines are a grey mass: the best tenth of the feasible points (1 to 50)
    // are drawn in colour, and at most kMaxLines of the others, evenly spread over them.
    constexpr std::size_t kMaxLines = 400;
    const std::size_t n_best = feasible.empty() ? 0 : std::clamp<std::size_t>(feasible.size() / 10, 1, 50);
    auto polylines = [&](const std::vector<std::size_t>& idx, std::size_t from, std::size_t to, std::string title, int style) {
      Series sr{std::move(title), {}, {}, SeriesKind::kThinLine, style, {}};
      const std::size_t count = to - from;
      const std::size_t stride = std::max<std::size_t>(1, (count + kMaxLines - 1) / kMaxLines);
      for (std::size_t k = from; k < to; k += stride) {
        const Trial& t = run.trials[idx[k]];
        for (std::size_t a = 0; a < n; ++a) {
          sr.x.push_back(static_cast<double>(a));
          sr.y.push_back(t.u[a]);
        }
        sr.x.push_back(NAN);
        sr.y.push_back(NAN);
      }
      return std::make_pair(sr, stride);
    };
    Panel pn{"every evaluated point across the gains", "", "place in its box (0 = min, 1 = max)", {}, false, false, false, {}, {}};
    std::vector<std::string> thinned;
    const auto [inf, inf_stride] = polylines(infeasible, 0, infeasible.size(), "infeasible", 3);
    if (!inf.x.empty()) pn.series.push_back(inf);
    if (inf_stride > 1) thinned.push_back("every " + std::to_string(inf_stride) + "th infeasible point");
    const auto [rest, rest_stride] = polylines(feasible, n_best, feasible.size(), "other feasible", 5);
    if (!rest.x.empty()) pn.series.push_back(rest);
    if (rest_stride > 1) thinned.push_back("every " + std::to_string(rest_stride) + "th of the other feasible points");
    const auto [top, top_stride] = polylines(feasible, 0, n_best, "best " + std::to_string(n_best) + " feasible", 0);
    if (!top.x.empty()) pn.series.push_back(top);
    for (const char* which : {"initial", "tuned"}) {
      Series sr{std::string(which) + " gains", {}, {}, SeriesKind::kLine, std::string(which) == "tuned" ? 6 : 1, {}};
      for (std::size_t a = 0; a < n; ++a) {
        const ordered_json& pa = params[a];
        const auto v = NumAt(pa, which), mn = NumAt(pa, "min"), mx = NumAt(pa, "max");
        if (!v || !mn || !mx || !(*mx > *mn)) break;
        const bool log = StrAt(pa, "scale") == "log" && *mn > 0.0 && *v > 0.0;
        sr.x.push_back(static_cast<double>(a));
        sr.y.push_back(log ? std::log(*v / *mn) / std::log(*mx / *mn) : (*v - *mn) / (*mx - *mn));
      }
      if (sr.x.size() == n) pn.series.push_back(sr);
    }
    for (const auto& pa : params) pn.xtics.push_back(StrAt(pa, "name"));
    pn.xmin = -0.2;
    pn.xmax = static_cast<double>(n) - 0.8;
    pn.ymin = -0.02;
    pn.ymax = 1.02;
    FigureSpec f{"parallel_gains", "Gains of every evaluation (parallel coordinates)", "", 1, 1, 1000, 480, {pn}};
    f.caption = "Each evaluated point is a line across the tuned gains, at its place in each gain's box (log boxes on "
                "the log scale). Where the best points bunch, the gain matters; where they spread, it hardly does; a "
                "gain pressed to 0 or 1 wants a wider box." +
                (thinned.empty() ? std::string() : " Drawn: " + Join(thinned, "; ") + " (all are in journal.jsonl).");
    AddFigure(s, f);
  }

  std::optional<Figure> ConvergenceFigure() {
    const ordered_json& conv = At(run.tune, "convergence");
    if (!conv.is_array() || conv.empty()) return std::nullopt;
    // Global evaluation number: the initial point is 0, start s's evaluation i is
    // 1 + (evaluations of starts before s) + i.
    std::vector<long long> offset;
    long long acc = 1;
    for (const auto& st : At(run.tune, "starts")) {
      offset.push_back(acc);
      acc += At(st, "evaluations").is_number() ? At(st, "evaluations").get<long long>() : 0;
    }
    Series steps;
    steps.title = "best cost so far";
    steps.kind = SeriesKind::kSteps;
    steps.style = 6;
    std::map<int, Series> by_stage;
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& c : conv) {
      const int start = At(c, "start").is_number() ? At(c, "start").get<int>() : -1;
      const int index = At(c, "index").is_number() ? At(c, "index").get<int>() : 0;
      const int stage = At(c, "stage").is_number() ? At(c, "stage").get<int>() : -1;
      const auto cost = NumAt(c, "best_cost");
      if (!cost) continue;
      const double x = start < 0 ? 0.0
                       : static_cast<double>((static_cast<std::size_t>(start) < offset.size() ? offset[static_cast<std::size_t>(start)] : 1) + index);
      steps.x.push_back(x);
      steps.y.push_back(*cost);
      lo = std::min(lo, *cost);
      hi = std::max(hi, *cost);
      Series& s = by_stage[stage];
      if (s.title.empty()) {
        const ordered_json& stages = At(run.tune, "stages");
        s.title = stage < 0 ? "initial gains"
                            : "stage " + std::to_string(stage) +
                                  (stage < static_cast<int>(stages.size()) ? " " + StrAt(stages[static_cast<std::size_t>(stage)], "algorithm") : "");
        s.kind = SeriesKind::kPoints;
        s.style = stage + 1;
      }
      s.x.push_back(x);
      s.y.push_back(*cost);
    }
    if (steps.x.empty()) return std::nullopt;
    const auto total = At(run.tune, "evaluations");
    if (total.is_number()) {
      steps.x.push_back(total.get<double>());
      steps.y.push_back(steps.y.back());
    }
    Panel pn{"best cost against evaluations", "evaluation (all starts, in start order)", "best cost (soft goals, normalised)",
            {steps}, false, lo > 0 && hi / lo > 10.0, false, {}, {}};
    for (auto& [k, s] : by_stage) pn.series.push_back(s);
    FigureSpec f{"convergence", "Tuning convergence", "", 1, 1, 900, 460, {pn}};
    f.caption = "The best feasible cost found so far against the evaluation count; markers show where it "
                "improved and in which stage. Starts run one after the other on this axis.";
    return Render(f);
  }

  std::optional<Figure> ParetoFigure() {
    const ordered_json& pareto = At(run.tune, "pareto");
    if (!pareto.is_array() || pareto.empty()) return std::nullopt;
    Series front{"Pareto set (feasible, non-dominated)", {}, {}, SeriesKind::kPoints, 2};
    for (const auto& e : pareto) {
      const auto x = NumAt(e, "rmse_steady"), y = NumAt(e, "torque_abs_max");
      if (x && y) {
        front.x.push_back(*x);
        front.y.push_back(*y);
      }
    }
    if (front.x.empty()) return std::nullopt;
    Panel pn{"steady RMSE against peak torque", "steady RMSE ||p - p_r|| [m]", "peak |τ_i| [N m]", {front}, false, false, false, {}, {}};
    std::optional<double> r1, r0, q1, q0;
    for (const auto& g : At(run.tune, "goals")) {
      if (StrAt(g, "metric") == "rmse_steady") {
        r1 = NumAt(g, "tuned");
        r0 = NumAt(g, "initial");
      }
      if (StrAt(g, "metric") == "torque_abs_max") {
        q1 = NumAt(g, "tuned");
        q0 = NumAt(g, "initial");
      }
    }
    if (!r1 && !scenario_metrics.empty()) {
      r1 = NumAt(*scenario_metrics.front(), "rmse_steady");
      q1 = MaxOf(At(*scenario_metrics.front(), "torque_abs_max"));
    }
    if (r1 && q1) pn.series.push_back({"tuned gains", {*r1}, {*q1}, SeriesKind::kPoints, 0});
    if (r0 && q0 && *r0 < 1e5 && *q0 < 1e5) pn.series.push_back({"initial gains", {*r0}, {*q0}, SeriesKind::kPoints, 1});
    auto spread = [](const Panel& pp, bool x) {
      double lo = INFINITY, hi = -INFINITY;
      for (const auto& s : pp.series) {
        for (double v : x ? s.x : s.y) {
          lo = std::min(lo, v);
          hi = std::max(hi, v);
        }
      }
      return lo > 0 ? hi / lo : 1.0;
    };
    pn.log_x = spread(pn, true) > 20.0;
    pn.log_y = spread(pn, false) > 20.0;
    FigureSpec f{"pareto", "Pareto set", "", 1, 1, 900, 520, {pn}};
    f.caption = "Feasible evaluations of the tuning that no other beats on steady RMSE, peak torque and peak "
                "thrust at once, shown on the first two" +
                std::string(pn.log_x || pn.log_y ? " (logarithmic axes)" : "") +
                "; the tuned and initial gains for comparison.";
    return Render(f);
  }

  std::optional<Figure> Render(const FigureSpec& f) {
    Figure fig;
    fig.id = f.id;
    fig.title = f.title;
    fig.caption = f.caption;
    for (const auto& pn : f.panels) fig.series += static_cast<int>(pn.series.size());
    fig.svg = RenderFigureSvg(f, gnuplot);
    figures.push_back(fig);
    return fig;
  }

  /// Lines that would be solid blobs at the figure's size (a fast signal: TooFastToDraw) are
  /// drawn as their envelope, the band between the minimum and maximum over slices of a few
  /// samples each, under the line's legend entry; the caption says so.
  static void BandFastLines(FigureSpec* f) {
    const std::size_t px = static_cast<std::size_t>(std::max(100, f->width / std::max(1, f->cols) - 100));
    bool banded = false;
    for (Panel& pn : f->panels) {
      for (Series& sr : pn.series) {
        if (sr.kind != SeriesKind::kLine || !TooFastToDraw(sr.y, px)) continue;
        const std::size_t slices = std::max<std::size_t>(1, std::min(px / 2, sr.x.size() / 5));
        sr = Envelope(sr.x, sr.y, slices, sr.title, sr.style);
        banded = true;
      }
    }
    if (banded) {
      f->caption += " Shaded: a signal too fast to draw as a line at this size, shown as the band between its "
                    "minimum and maximum over slices of a few samples.";
    }
  }

  void AddFigure(Section& s, FigureSpec f) {
    BandFastLines(&f);
    if (auto fig = Render(f)) s.AddFigure(*fig);
  }

  /// How the closed loop rejects a sinusoidal disturbance, frequency by frequency
  /// (cost/frequency_response.h): the observers' residuals and the tracking errors per unit
  /// disturbance, measured on the problem's loop about hover, with the closed forms.
  void DisturbanceRejection() {
    if (!p || reproduce_run || !ctx.simulate_traces || p->controller.type != "dob_dsc") return;
    const std::vector<double> grid = cost::DefaultFrequencyGrid(p->controller.dob_dsc);
    const std::vector<cost::FrequencyPoint> pts = cost::DisturbanceFrequencyResponse(p->airframe, p->controller, p->simulation, grid);
    Panel obs{"observer residuals |d - d\u0302| / |d|, |τ_d - τ\u0302_d| / |τ_d|", "ω [rad/s]", "residual / disturbance", {}, false, true, true, {}, {}};
    Panel err{"tracking error per unit disturbance", "ω [rad/s]", "error / disturbance [m/(m/s^2), rad/(rad/s^2)]", {}, false, true, true, {}, {}};
    struct Channel {
      const char* name;
      cost::ChannelResponse cost::FrequencyPoint::*member;
      int style;
    };
    const Channel channels[] = {{"x (force)", &cost::FrequencyPoint::force_x, 0},
                                {"z (force)", &cost::FrequencyPoint::force_z, 1},
                                {"roll (torque)", &cost::FrequencyPoint::torque_roll, 2}};
    std::vector<std::string> failed;
    bool saturated = false;
    for (const auto& pt : pts) {
      if (!pt.measured()) failed.push_back(Fmt(pt.w, 3) + " rad/s (" + pt.failure + ")");
      saturated = saturated || pt.saturated;
    }
    for (const Channel& c : channels) {
      Series model{c.name + std::string(" closed form"), {}, {}, SeriesKind::kThinLine, c.style, {}};
      Series measured{c.name + std::string(" measured"), {}, {}, SeriesKind::kPoints, c.style, {}};
      Series e_measured{c.name + std::string(" measured"), {}, {}, SeriesKind::kPoints, c.style, {}};
      Series e_model{c.name + std::string(" closed form"), {}, {}, SeriesKind::kThinLine, c.style, {}};
      for (const auto& pt : pts) {
        const cost::ChannelResponse& r = pt.*(c.member);
        if (std::isfinite(r.model) && r.model > 0.0) {
          model.x.push_back(pt.w);
          model.y.push_back(r.model);
        }
        if (r.observer && *r.observer > 0.0) {
          measured.x.push_back(pt.w);
          measured.y.push_back(*r.observer);
        }
        if (r.error && *r.error > 0.0) {
          e_measured.x.push_back(pt.w);
          e_measured.y.push_back(*r.error);
        }
        if (r.error_model && *r.error_model > 0.0) {
          e_model.x.push_back(pt.w);
          e_model.y.push_back(*r.error_model);
        }
      }
      for (Series* sr : {&model, &measured}) {
        if (!sr->x.empty()) obs.series.push_back(*sr);
      }
      for (Series* sr : {&e_model, &e_measured}) {
        if (!sr->x.empty()) err.series.push_back(*sr);
      }
    }
    if (obs.series.empty() && err.series.empty()) {
      if (!failed.empty()) notes.push_back("no disturbance-rejection figure: no frequency could be measured: " + Join(failed, "; "));
      return;
    }
    Section s{"disturbance-rejection", "Disturbance rejection (frequency response)", {}};
    FigureSpec f{"disturbance_rejection", "Disturbance rejection", "", 1, 2, 1000, 540, {obs, err}};
    const bool exact_z = p->airframe.actuation.ideal() && p->simulation.loop == sim::LoopType::kContinuous;
    f.caption = "From rest at a hover setpoint, the closed loop of this problem (its plant, law, loop type and integrator) "
                "flies a small sinusoidal force disturbance on x and z and a roll torque disturbance at each frequency ω; "
                "after the transient, the steady amplitude of each response is fitted and divided by the disturbance's. "
                "Left: what the observers leave (1: nothing removed; below 1 at low frequency: the observer cancels slow "
                "disturbances). Right: the position error (force) and the roll error (torque). Lines: the closed forms "
                "of the loop linearised about hover with ideal actuation and a continuous law" +
                std::string(exact_z ? " (exact on z here; on x and roll the attitude coupling is dropped)"
                                    : " (this problem's " +
                                          std::string(p->airframe.actuation.ideal() ? "sampled loop" : "rotor actuation") +
                                          " is not in them: the markers are the loop's own answer)") +
                ". Markers: measured." +
                std::string(saturated ? " At some frequency a rotor's command left its range at every amplitude tried "
                                        "(down to a hundredth of the first): those points include the limit's effect." : "") +
                (failed.empty() ? std::string() : " Not measured: " + Join(failed, "; ") + ".");
    AddFigure(s, f);
    doc.sections.push_back(std::move(s));
  }

  void Figures() {
    if (run.traces.empty()) return;
    Section s{"figures", "Time responses (as the paper's Figures 2-6)", {}};
    const std::vector<TraceGroup> groups = TraceGroups();
    if (groups.size() > 1) {
      s.Paragraph(std::string("One set of figures per scenario; in each, the runs of that scenario are overlaid") +
                  (reproduce_run ? ": DOB-DSC with the paper's gains and RB-SMC tuned to the same steady RMSE, "
                                   "which the paper shows side by side in its Figures 2 and 3 (and DOB-DSC alone "
                                   "with noise in its Figure 6)."
                                 : "."));
    }
    for (const TraceGroup& g : groups) {
      if (groups.size() > 1) {
        std::vector<std::string> labels;
        for (const auto* t : g.traces) labels.push_back(t->label);
        s.Subheading("Scenario " + g.scenario + ": " + Join(labels, " and ") +
                     (g.noisy ? " with measurement noise on q and q'" : ""));
      }
      TraceFigures(s, g);
    }
    if (std::none_of(s.blocks.begin(), s.blocks.end(), [](const Block& b) { return b.kind == Block::Kind::kFigure; })) return;
    doc.sections.push_back(std::move(s));
  }

  void Notes() {
    std::vector<std::string> all = run.notes;
    all.insert(all.end(), notes.begin(), notes.end());
    if (reproduce_run) {
      all.push_back("Theorem 1 is not checked by quadtune reproduce: quadtune verify " +
                    (fs::path(run.dir) / "dob_dsc_problem.yaml").string() +
                    " checks it for the paper's gains");
    } else if (!certified_present && quadratic_present) {
      all.push_back("certificate.json is missing: this run holds the quadratic certificate only "
                    "(quadtune verify without --theorem writes Theorem 1's)");
    } else if (!certified_present) {
      all.push_back("certificate.json is missing: the certificate section is left out (quadtune verify writes it)");
    }
    if (!tuned && !reproduce_run) all.push_back("tune.json is missing: the tuning section is left out (quadtune tune writes it)");
    if (!reproduce_run && p && run.traces.size() == 1 && p->scenarios.size() > 1) {
      all.push_back("the figures show the first scenario; trace_<name>.csv holds the others");
    }
    notes = all;
    if (all.empty()) return;
    Section s{"notes", "What this report leaves out", {}};
    s.List(all);
    doc.sections.push_back(std::move(s));
  }

  void Build() {
    const std::string kind = Kind();
    doc.title = "quadtune report: " + ProblemName() + (reproduce_run ? ", Section 4 of Ha & Park reproduced" : "");
    doc.subtitle = kind + " run in " + run.dir + (certified_present && kind != "verify" ? " with a certificate" : "") +
                   "; report by quadtune " QUADTUNE_VERSION;
    if (reproduce_run) {
      BuildReproduceVerdict();
      ClaimsSection();
      ComparisonSection();
      ObserverSection();
      SensitivitySection();
      RbSmcSection();
      Reproduce();
    } else {
      BuildVerdict();
      ResponseSection();
      Reproduce();
    }
    Problem();
    Results();
    Gains();
    GoalsSection();
    Tuning();
    Certificate();
    QuadraticCertificateSection();
    CertifyMapSection();
    AssuranceSection();
    Figures();
    DisturbanceRejection();
    Notes();
    json["schema_version"] = 1;
    json["problem"] = ProblemName();
    json["kind"] = kind;
    json["version"] = QUADTUNE_VERSION;
    json["inputs"] = run.inputs;
    ordered_json secs = ordered_json::array(), tables = ordered_json::array(), figs = ordered_json::array();
    for (const auto& s : doc.sections) {
      secs.push_back({{"id", s.id}, {"title", s.title}});
      for (const auto& b : s.blocks) {
        if (b.kind == Block::Kind::kTable) {
          tables.push_back({{"id", b.table.id}, {"section", s.id}, {"rows", b.table.rows.size()}});
        }
        if (b.kind == Block::Kind::kFigure) {
          figs.push_back({{"id", b.figure.id}, {"section", s.id}, {"file", "figures/" + b.figure.id + ".svg"},
                          {"title", b.figure.title}, {"series", b.figure.series}});
        }
      }
    }
    json["sections"] = secs;
    json["tables"] = tables;
    json["figures"] = figs;
    json["traces"] = ordered_json::array();
    for (const auto& t : run.traces) {
      json["traces"].push_back({{"label", t.label}, {"scenario", t.scenario}, {"source", t.source}, {"rows", t.rows()}});
    }
    json["notes"] = notes;
  }
};

}  // namespace

BuiltReport BuildReport(const std::string& run_dir, const ReportContext& ctx) {
  const std::string gnuplot = FindProgram(ctx.gnuplot);
  if (gnuplot.empty()) {
    throw InputError("report: gnuplot ('" + ctx.gnuplot +
                     "') was not found on PATH; the report draws its figures with it. Install it "
                     "(Debian: apt-get install gnuplot-nox) and run 'quadtune report " + run_dir +
                     "' again. No report was written.");
  }
  const RunData run = LoadRun(run_dir, ctx.simulate_traces);
  Builder b(run, ctx, gnuplot);
  b.Build();
  BuiltReport r;
  r.html = RenderHtml(b.doc);
  r.markdown = RenderMarkdown(b.doc, "figures");
  r.json = b.json.dump(2) + "\n";
  for (const auto& f : b.figures) r.figures.emplace_back(f.id + ".svg", f.svg);
  r.verdict = MarkSymbol(b.doc.verdict.mark) + " " + b.doc.verdict.answer;
  r.notes = b.notes;
  return r;
}

ReportResult WriteRunReport(const std::string& run_dir, const ReportContext& ctx) {
  const BuiltReport r = BuildReport(run_dir, ctx);
  const fs::path fig_dir = fs::path(run_dir) / "figures";
  std::optional<OutputDir> figures;
  if (!r.figures.empty()) {
    figures.emplace(fig_dir.string(), OutputPolicy{.owns_patterns = {"*.svg"}, .force = true,
                                                   .command = "quadtune report"});
    for (const auto& [name, svg] : r.figures) figures->Stage(name, svg + "\n");
  }
  // A report replaces the run's earlier report: it is derived from the run's files.
  OutputDir top(run_dir, {.owns = {"report.html", "report.md", "report.json"}, .force = true,
                          .command = "quadtune report"});
  top.Stage("report.html", r.html);
  top.Stage("report.md", r.markdown);
  top.Stage("report.json", r.json);
  if (figures) figures->Commit();
  top.Commit();
  // Figures of an earlier report that this one no longer draws would be stale (Commit removes
  // them when this report has figures; this loop also when it has none).
  std::set<std::string> current;
  for (const auto& [name, svg] : r.figures) current.insert(name);
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(fig_dir, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".svg" && !current.count(name)) fs::remove(e.path(), ec);
  }
  ReportResult out;
  out.files = {top.File("report.html"), top.File("report.md"), top.File("report.json")};
  for (const auto& [name, svg] : r.figures) out.files.push_back((fig_dir / name).string());
  out.verdict = r.verdict;
  out.notes = r.notes;
  return out;
}

}  // namespace quadtune::report
