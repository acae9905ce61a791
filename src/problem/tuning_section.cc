#include "problem/tuning_section.h"

#include <algorithm>
#include <cstdio>

#include "tune/problem_objective.h"

namespace quadtune::problem::internal {

namespace {
std::string Num(double v) { return internal::ShortestRoundTrip(v); }
}  // namespace

void ReadTuning(YamlReader& r, const YAML::Node& n, const std::string& path,
                const ControllerSpec& controller, TuningSpec* t) {
  if (!r.ExpectMap(n, path,
                   {"gains", "goals", "aggregate", "scenarios", "starts", "seed", "xtol_rel",
                    "stages", "evaluations", "certificate", "certificate_search", "robust"},
                   {"gains", "goals"})) {
    return;
  }
  t->present = true;
  ControllerSpec copy = controller;
  const std::vector<control::GainBlock> blocks = control::GainBlocks(&copy);
  // gains: {NAME: {min, max, scale: linear|log, tie: all|xy|none}}
  // gains and goals are required: ExpectMap has reported a missing one, and operator[]
  // of a const node would give a zombie node for it, which throws on any use.
  const YAML::Node gains = r.Has(n, "gains") ? n["gains"] : YAML::Node();
  const std::string gp = path + ".gains";
  std::vector<std::string> block_names;
  for (const auto& b : blocks) block_names.push_back(b.name);
  if (gains.IsMap()) {
    for (auto it = gains.begin(); it != gains.end(); ++it) {
      const std::string name = it->first.Scalar();
      const std::string p = gp + "." + name;
      const control::GainBlock* block = nullptr;
      for (const auto& b : blocks)
        if (b.name == name) block = &b;
      if (block == nullptr) {
        std::string valid;
        for (const auto& b : block_names) valid += (valid.empty() ? "" : ", ") + b;
        r.Error(it->first, p, "no such gain in controller '" + controller.type +
                                  "'; valid choices are: " + valid);
        continue;
      }
      if (!r.ExpectMap(it->second, p, {"min", "max", "scale", "tie"}, {"min", "max"})) continue;
      tune::Parameter base;
      base.block = name;
      r.ReadDouble(it->second, p, "min", &base.min);
      r.ReadDouble(it->second, p, "max", &base.max);
      std::string scale = "linear", tie = "all";
      r.ReadString(it->second, p, "scale", &scale);
      r.ReadString(it->second, p, "tie", &tie);
      if (scale != "linear" && scale != "log") {
        r.Error(it->second["scale"], p + ".scale", "expected 'linear' or 'log', got '" + scale + "'");
      }
      base.log = scale == "log";
      std::vector<std::vector<int>> groups;
      if (tie == "all") {
        groups.emplace_back();
        for (int c = 0; c < block->size; ++c) groups.back().push_back(c);
      } else if (tie == "none") {
        for (int c = 0; c < block->size; ++c) groups.push_back({c});
      } else if (tie == "xy" && block->size == 3) {
        groups = {{0, 1}, {2}};
      } else {
        r.Error(it->second["tie"], p + ".tie",
                "expected 'all', 'none' or (for 3-vectors) 'xy', got '" + tie + "'");
        continue;
      }
      for (const auto& g : groups) {
        tune::Parameter q = base;
        q.components = g;
        q.name = name;
        if (static_cast<int>(g.size()) != block->size) {
          q.name += "[";
          for (std::size_t i = 0; i < g.size(); ++i) q.name += (i ? "," : "") + std::to_string(g[i]);
          q.name += "]";
        }
        t->parameters.push_back(q);
      }
    }
    const tune::SearchSpace space(t->parameters);
    const std::vector<ValidationError> box_errors = space.Validate(controller, gp + ".");
    r.AddLocated(box_errors);
    if (t->parameters.empty()) r.Error(gains, gp, "expected at least one tuned gain");
    // What `tune` would refuse whatever the gains it starts from, refused here (so `check`
    // says it, with the line): a box whose lower end breaks Theorem 1's structural conditions.
    // The start inside the box and the fixed gains depend on --gains; check warns about them
    // (app/diagnose.cc).
    if (box_errors.empty() && !t->parameters.empty()) {
      std::vector<ValidationError> structural = tune::StructuralBoxErrors(controller, space, gp + ".");
      std::erase_if(structural, [](const ValidationError& e) { return !e.key_path.ends_with(".min"); });
      r.AddLocated(structural);
    }
  } else if (r.Has(n, "gains")) {
    r.Error(gains, gp, "expected a mapping of gain names to {min, max, scale, tie}");
  }
  // goals: [{metric, target, weight, hard}]
  const YAML::Node goals = r.Has(n, "goals") ? n["goals"] : YAML::Node();
  if (goals.IsSequence()) {
    for (std::size_t i = 0; i < goals.size(); ++i) {
      const std::string p = path + ".goals[" + std::to_string(i) + "]";
      if (!r.ExpectMap(goals[i], p, {"metric", "target", "weight", "hard"}, {"metric", "target"})) {
        continue;
      }
      cost::Goal g;
      r.ReadString(goals[i], p, "metric", &g.metric);
      r.ReadDouble(goals[i], p, "target", &g.target);
      r.ReadDouble(goals[i], p, "weight", &g.weight);
      r.ReadBool(goals[i], p, "hard", &g.hard);
      t->objective.goals.push_back(g);
    }
  } else if (r.Has(n, "goals")) {
    r.Error(goals, path + ".goals", "expected a list of {metric, target, weight, hard}");
  }
  std::string s;
  if (r.ReadString(n, path, "aggregate", &s)) {
    if (s == "max") t->objective.aggregate = cost::Aggregate::kMax;
    else if (s == "sum") t->objective.aggregate = cost::Aggregate::kSum;
    else r.Error(n["aggregate"], path + ".aggregate", "expected 'max' or 'sum', got '" + s + "'");
  }
  if (r.ReadString(n, path, "scenarios", &s)) {
    if (s == "worst") t->objective.over_scenarios = cost::OverScenarios::kWorst;
    else if (s == "mean") t->objective.over_scenarios = cost::OverScenarios::kMean;
    else r.Error(n["scenarios"], path + ".scenarios", "expected 'worst' or 'mean', got '" + s + "'");
  }
  if (goals.IsSequence()) r.AddLocated(t->objective.Validate(path + "."));
  long long v = 0;
  // Counts are range-checked at full width before the int cast (4294967297 is not 1).
  if (r.ReadInt(n, path, "starts", &v)) {
    if (v < 1 || v > 100'000) {
      r.Error(n["starts"], path + ".starts", "expected starts in [1, 100000], got " + std::to_string(v));
    } else {
      t->tuner.starts = static_cast<int>(v);
    }
  }
  r.ReadUint64(n, path, "seed", &t->tuner.seed);
  r.ReadDouble(n, path, "xtol_rel", &t->tuner.xtol_rel);
  if (r.ReadString(n, path, "certificate", &s)) {
    if (s == "none") {
      t->certificate.reset();
    } else if (const auto m = certify::ParseMode(s); m || s == "quadratic") {
      CertificateGoalSpec goal;
      goal.theorem = m ? certify::Theorem::kTheorem1 : certify::Theorem::kQuadratic;
      if (m) goal.mode = *m;
      t->certificate = goal;
      if (controller.type != "dob_dsc") {
        r.Error(n["certificate"], path + ".certificate",
                "both certificates are about the DOB-DSC law; controller.type is '" +
                    controller.type + "' (use certificate: none or remove the key)");
      }
    } else {
      r.Error(n["certificate"], path + ".certificate",
              "expected 'strict' or 'paper' (Theorem 1), 'quadratic' (the quadratic certificate) "
              "or 'none', got '" + s + "'");
    }
  }
  if (r.ReadInt(n, path, "certificate_search", &v)) {
    if (!t->certificate || t->certificate->theorem != certify::Theorem::kQuadratic) {
      r.Error(n["certificate_search"], path + ".certificate_search",
              "certificate_search is the Lyapunov search of certificate: quadratic; this tuning "
              "section has no such goal");
    } else if (v < 1 || v > 100'000) {
      r.Error(n["certificate_search"], path + ".certificate_search",
              "expected certificate_search in [1, 100000] candidates, got " + std::to_string(v));
    } else {
      t->certificate->search = static_cast<int>(v);
    }
  }
  if (r.Has(n, "robust")) {
    const std::string p = path + ".robust";
    const YAML::Node rb = n["robust"];
    if (r.ExpectMap(rb, p, {"members", "rounds", "stress_budget", "seed"}, {})) {
      RobustSpec spec;
      long long value = 0;
      // Range-checked at full width: a value that does not fit is refused, never truncated.
      const auto read = [&](const char* key, long long lo, long long hi, int* out) {
        if (!r.ReadInt(rb, p, key, &value)) return;
        if (value < lo || value > hi) {
          r.ErrorAt(p + "." + key, "expected an integer in [" + std::to_string(lo) + ", " +
                                       std::to_string(hi) + "], got " + std::to_string(value));
          return;
        }
        *out = static_cast<int>(value);
      };
      read("members", 0, 1000, &spec.members);
      read("rounds", 1, 100, &spec.rounds);
      read("stress_budget", 4, 10'000'000, &spec.stress_budget);
      r.ReadUint64(rb, p, "seed", &spec.seed);
      t->robust = spec;
    }
  }
  const YAML::Node stages = r.Has(n, "stages") ? n["stages"] : YAML::Node();
  if (stages.IsSequence()) {
    for (std::size_t i = 0; i < stages.size(); ++i) {
      const std::string p = path + ".stages[" + std::to_string(i) + "]";
      if (!r.ExpectMap(stages[i], p, {"algorithm", "evaluations"}, {"algorithm", "evaluations"})) {
        continue;
      }
      tune::StageOptions st;
      r.ReadString(stages[i], p, "algorithm", &st.algorithm);
      long long e = 0;
      if (r.ReadInt(stages[i], p, "evaluations", &e)) {
        if (e < 1 || e > 1'000'000'000) {
          r.Error(stages[i]["evaluations"], p + ".evaluations",
                  "expected a budget in [1, 1000000000] evaluations, got " + std::to_string(e));
          continue;
        }
        st.evaluations = static_cast<int>(e);
      }
      t->tuner.stages.push_back(st);
    }
    if (r.Has(n, "evaluations")) {
      r.Error(n["evaluations"], path + ".evaluations",
              "sets the budget of the default search, which a stages list replaces: give each "
              "stage its evaluations, or drop the stages list");
    }
  } else if (r.Has(n, "stages")) {
    r.Error(stages, path + ".stages", "expected a list of {algorithm, evaluations}");
  } else {
    // No stages: the default search (tune::DefaultStages) with `evaluations` (default 500).
    long long e = tune::kDefaultEvaluations;
    if (r.Has(n, "evaluations")) r.ReadInt(n, path, "evaluations", &e);
    if (e < tune::kMinDefaultEvaluations || e > 1'000'000'000) {
      r.Error(n["evaluations"], path + ".evaluations",
              "expected a budget in [" + std::to_string(tune::kMinDefaultEvaluations) +
                  ", 1000000000] evaluations, got " + std::to_string(e));
    } else {
      t->tuner.stages = tune::DefaultStages(static_cast<int>(e), std::max<int>(1, static_cast<int>(t->parameters.size())));
    }
  }
  // Without a stages list (reported above) "expected at least one stage" would be a follow-on.
  std::vector<ValidationError> tuner_errors = t->tuner.Validate(path + ".");
  if (!stages.IsSequence() && r.Has(n, "stages")) {
    std::erase_if(tuner_errors,
                  [&](const ValidationError& e) { return e.key_path == path + ".stages"; });
  }
  r.AddLocated(tuner_errors);
}

void WriteTuning(std::ostream& o, const TuningSpec& t) {
  if (!t.present) return;
  o << "tuning:\n  gains:\n";
  // Parameters of one block share min/max/scale; write each block once with its tie.
  std::vector<std::string> done;
  for (const auto& p : t.parameters) {
    if (std::find(done.begin(), done.end(), p.block) != done.end()) continue;
    done.push_back(p.block);
    int count = 0;
    for (const auto& q : t.parameters) count += q.block == p.block;
    std::string tie = "all";
    if (count > 1) tie = (count == 2 && p.components.size() == 2) ? "xy" : "none";
    o << "    " << p.block << ": {min: " << Num(p.min) << ", max: " << Num(p.max)
      << ", scale: " << (p.log ? "log" : "linear") << ", tie: " << tie << "}\n";
  }
  o << "  goals:\n";
  for (const auto& g : t.objective.goals) {
    o << "    - {metric: " << g.metric << ", target: " << Num(g.target)
      << ", weight: " << Num(g.weight) << ", hard: " << (g.hard ? "true" : "false") << "}\n";
  }
  o << "  aggregate: " << (t.objective.aggregate == cost::Aggregate::kMax ? "max" : "sum") << "\n";
  o << "  scenarios: "
    << (t.objective.over_scenarios == cost::OverScenarios::kWorst ? "worst" : "mean") << "\n";
  if (t.certificate && t.certificate->theorem == certify::Theorem::kQuadratic) {
    o << "  certificate: quadratic\n  certificate_search: " << t.certificate->search << "\n";
  } else if (t.certificate) {
    o << "  certificate: " << certify::ToString(t.certificate->mode) << "\n";
  }
  if (t.robust) {
    o << "  robust: {members: " << t.robust->members << ", rounds: " << t.robust->rounds
      << ", stress_budget: " << t.robust->stress_budget << ", seed: " << t.robust->seed << "}\n";
  }
  o << "  starts: " << t.tuner.starts << "\n  seed: " << t.tuner.seed
    << "\n  xtol_rel: " << Num(t.tuner.xtol_rel) << "\n  stages:\n";
  for (const auto& s : t.tuner.stages) {
    o << "    - {algorithm: " << s.algorithm << ", evaluations: " << s.evaluations << "}\n";
  }
}

}  // namespace quadtune::problem::internal
