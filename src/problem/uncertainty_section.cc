#include "problem/uncertainty_section.h"

#include <algorithm>
#include <cstdio>
#include <map>

namespace quadtune::problem::internal {

namespace {

using assure::Distribution;
using assure::Family;
using assure::Target;
using assure::UncertainParameter;

std::string Num(double v) { return internal::ShortestRoundTrip(v); }

/// For messages: the shortest form that reads as the user wrote it.
std::string Short(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// One `{min, max[, distribution, mean, sd]}` range. Scalars, or (with `n` == 3) lists of
/// three numbers; a scalar range read where a vector is allowed applies to all axes.
struct RangeNode {
  bool ok = false;
  bool vector = false;
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sd = Eigen::Vector3d::Zero();
  Distribution distribution = Distribution::kUniform;
};

RangeNode ReadRange(YamlReader& r, const YAML::Node& n, const std::string& path,
                    bool vector_allowed) {
  RangeNode out;
  // A missing min or max is reported by ExpectMap; operator[] of a const node would then give a
  // zombie node that throws on any use.
  if (!r.ExpectMap(n, path, {"min", "max", "distribution", "mean", "sd"}, {"min", "max"}) ||
      !r.Has(n, "min") || !r.Has(n, "max")) {
    return out;
  }
  std::string dist = "uniform";
  r.ReadString(n, path, "distribution", &dist);
  if (dist == "normal") {
    out.distribution = Distribution::kNormal;
  } else if (dist != "uniform") {
    r.Error(n["distribution"], path + ".distribution",
            "expected 'uniform' or 'normal' (clipped to [min, max]), got '" + dist + "'");
    return out;
  }
  const bool normal = out.distribution == Distribution::kNormal;
  if (normal && !(r.Has(n, "mean") && r.Has(n, "sd"))) {
    r.Error(n, path, "a normal range needs mean and sd (and min, max to clip to)");
    return out;
  }
  if (!normal && (r.Has(n, "mean") || r.Has(n, "sd"))) {
    r.Error(n, path, "mean and sd belong to distribution: normal");
    return out;
  }
  out.vector = n["min"].IsSequence();
  if (out.vector != n["max"].IsSequence()) {
    r.Error(n, path, "expected min and max of the same shape (two numbers or two lists of three)");
    return out;
  }
  if (out.vector && !vector_allowed) {
    r.Error(n["min"], path + ".min", "expected a number (this parameter is a scalar)");
    return out;
  }
  bool ok = true;
  const char* keys[] = {"min", "max", "mean", "sd"};
  Eigen::Vector3d* dst[] = {&out.min, &out.max, &out.mean, &out.sd};
  for (int k = 0; k < 4; ++k) {
    if (!r.Has(n, keys[k])) continue;
    if (out.vector) {
      ok = r.ReadVector<3>(n, path, keys[k], dst[k]) && ok;
    } else {
      double v = 0.0;
      ok = r.ReadDouble(n, path, keys[k], &v) && ok;
      dst[k]->setConstant(v);
    }
  }
  if (!ok) return out;
  for (int i = 0; i < 3; ++i) {
    if (!(out.min[i] <= out.max[i])) {
      r.ErrorAt(path + ".min", "expected min <= max, got " + Short(out.min[i]) + " > " +
                                   Short(out.max[i]));
      return out;
    }
    if (normal && !(out.sd[i] > 0.0)) {
      r.ErrorAt(path + ".sd", "expected a standard deviation > 0");
      return out;
    }
  }
  out.ok = true;
  return out;
}

/// Adds the parameter(s) of one range: one for a scalar range (index -1, or `single_index`),
/// one per axis with min < max for a vector range (an axis with min == max == nominal is not
/// uncertain; any other zero-width axis is an error: a fixed value belongs in the scenario).
void AddParameters(YamlReader& r, const RangeNode& range, const std::string& path,
                   const std::string& name, const std::string& unit, Target target, Family family,
                   bool per_axis_if_scalar, std::vector<UncertainParameter>* out) {
  if (!range.ok) return;
  UncertainParameter base{.name = name, .unit = unit, .target = target, .family = family};
  base.distribution = range.distribution;
  const double nominal = base.Nominal();
  const bool split = range.vector || per_axis_if_scalar;
  for (int i = 0; i < (split ? 3 : 1); ++i) {
    UncertainParameter q = base;
    q.index = split ? i : -1;
    q.min = range.min[i];
    q.max = range.max[i];
    q.mean = range.mean[i];
    q.sd = range.sd[i];
    if (split) q.name += "[" + std::to_string(i) + "]";
    if (q.min == q.max) {
      if (q.min == nominal && split) continue;
      r.ErrorAt(path + ".max", "expected min < max (" + q.name +
                                   " has a zero-width range; a fixed value belongs in the scenario)");
      continue;
    }
    out->push_back(q);
  }
}

int MaxTerms(const std::vector<scenario::Scenario>& scenarios, Family f, bool steps) {
  std::size_t most = 0;
  for (const auto& s : scenarios) {
    const auto& d = f == Family::kTorque ? s.tau_d : s.d;
    std::size_t n = steps ? d.steps.size() : 0;
    if (!steps)
      for (const auto& axis : d.axes) n += axis.terms.size();
    most = std::max(most, n);
  }
  return static_cast<int>(most);
}

struct Entry {
  const char* key;
  Target target;
  const char* unit;
};

void ReadFamily(YamlReader& r, const YAML::Node& n, const std::string& path, Family family,
                const std::vector<scenario::Scenario>& scenarios, assure::UncertaintyClass* u) {
  if (!r.ExpectMap(n, path,
                   {"amplitude_scale", "constant_scale", "step_scale", "frequency_scale",
                    "phase_deg", "step_time_shift"},
                   {})) {
    return;
  }
  const std::string family_name = family == Family::kForce ? "force_disturbance" : "torque_disturbance";
  for (const Entry& e : {Entry{"amplitude_scale", Target::kAmplitudeScale, "1"},
                         Entry{"constant_scale", Target::kConstantScale, "1"},
                         Entry{"step_scale", Target::kStepScale, "1"},
                         Entry{"frequency_scale", Target::kFrequencyScale, "1"}}) {
    if (!r.Has(n, e.key)) continue;
    const std::string p = path + "." + e.key;
    AddParameters(r, ReadRange(r, n[e.key], p, false), p, family_name + "." + e.key, e.unit,
                  e.target, family, false, &u->parameters);
  }
  for (const auto& [key, target, unit, steps] :
       {std::tuple{"phase_deg", Target::kPhaseShift, "deg", false},
        std::tuple{"step_time_shift", Target::kStepTimeShift, "s", true}}) {
    if (!r.Has(n, key)) continue;
    const std::string p = path + "." + key;
    const RangeNode range = ReadRange(r, n[key], p, false);
    const int count = MaxTerms(scenarios, family, steps);
    if (range.ok && count == 0) {
      r.ErrorAt(p, std::string("no scenario's ") + family_name + " has " +
                       (steps ? "a step" : "a sinusoid") + " to shift");
      continue;
    }
    // One independent shift per sinusoid (per step): term k of every scenario gets shift k.
    for (int k = 0; range.ok && k < count; ++k) {
      if (!(range.min[0] < range.max[0])) {
        r.ErrorAt(p + ".max", "expected min < max");
        break;
      }
      UncertainParameter q{.name = family_name + "." + key + "[" + std::to_string(k) + "]",
                           .unit = unit, .target = target, .family = family, .index = k,
                           .min = range.min[0], .max = range.max[0],
                           .distribution = range.distribution, .mean = range.mean[0],
                           .sd = range.sd[0]};
      u->parameters.push_back(q);
    }
  }
}

}  // namespace

void ReadUncertainty(YamlReader& r, const YAML::Node& n, const std::string& path,
                     const std::vector<scenario::Scenario>& scenarios,
                     assure::UncertaintyClass* u) {
  if (!r.ExpectMap(n, path,
                   {"plant", "force_disturbance", "torque_disturbance", "initial_state",
                    "reference", "noise_seeds", "hard_goals", "requirements", "stress",
                    "guarantee"},
                   {})) {
    return;
  }
  u->present = true;
  const std::size_t errors_before = r.errors().size();
  if (r.Has(n, "plant")) {
    const std::string p = path + ".plant";
    const YAML::Node pl = n["plant"];
    if (r.ExpectMap(pl, p,
                    {"mass_scale", "inertia_scale", "lift_scale", "drag_scale", "rotor_speed_scale"},
                    {})) {
      for (const Entry& e : {Entry{"mass_scale", Target::kMassScale, "1"},
                             Entry{"inertia_scale", Target::kInertiaScale, "1"},
                             Entry{"lift_scale", Target::kLiftScale, "1"},
                             Entry{"drag_scale", Target::kDragScale, "1"},
                             Entry{"rotor_speed_scale", Target::kRotorSpeedScale, "1"}}) {
        if (!r.Has(pl, e.key)) continue;
        const bool vec = e.target == Target::kInertiaScale;
        AddParameters(r, ReadRange(r, pl[e.key], p + "." + e.key, vec), p + "." + e.key,
                      std::string("plant.") + e.key, e.unit, e.target, Family::kNone, false,
                      &u->parameters);
      }
    }
  }
  if (r.Has(n, "force_disturbance")) {
    ReadFamily(r, n["force_disturbance"], path + ".force_disturbance", Family::kForce, scenarios, u);
  }
  if (r.Has(n, "torque_disturbance")) {
    ReadFamily(r, n["torque_disturbance"], path + ".torque_disturbance", Family::kTorque, scenarios,
               u);
  }
  if (r.Has(n, "initial_state")) {
    const std::string p = path + ".initial_state";
    const YAML::Node is = n["initial_state"];
    if (r.ExpectMap(is, p, {"p", "p_dot", "q_deg", "q_dot"}, {})) {
      for (const Entry& e : {Entry{"p", Target::kInitialPosition, "m"},
                             Entry{"p_dot", Target::kInitialVelocity, "m/s"},
                             Entry{"q_deg", Target::kInitialAttitude, "deg"},
                             Entry{"q_dot", Target::kInitialRate, "rad/s"}}) {
        if (!r.Has(is, e.key)) continue;
        AddParameters(r, ReadRange(r, is[e.key], p + "." + e.key, true), p + "." + e.key,
                      std::string("initial_state.") + e.key, e.unit, e.target, Family::kNone,
                      true, &u->parameters);
      }
    }
  }
  if (r.Has(n, "reference")) {
    const std::string p = path + ".reference";
    const YAML::Node re = n["reference"];
    if (r.ExpectMap(re, p, {"time_scale"}, {"time_scale"}) && r.Has(re, "time_scale")) {
      AddParameters(r, ReadRange(r, re["time_scale"], p + ".time_scale", false),
                    p + ".time_scale", "reference.time_scale", "1", Target::kReferenceTimeScale,
                    Family::kNone, false, &u->parameters);
    }
  }
  std::string s;
  if (r.ReadString(n, path, "noise_seeds", &s)) {
    if (s == "vary") {
      u->vary_noise_seeds = true;
    } else if (s != "fixed") {
      r.Error(n["noise_seeds"], path + ".noise_seeds", "expected 'fixed' or 'vary', got '" + s + "'");
    }
  }
  r.ReadBool(n, path, "hard_goals", &u->hard_goals);
  if (r.Has(n, "requirements")) {
    const YAML::Node list = n["requirements"];
    if (!list.IsSequence()) {
      r.Error(list, path + ".requirements", "expected a list of {metric, max}");
    } else {
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string p = path + ".requirements[" + std::to_string(i) + "]";
        if (!r.ExpectMap(list[i], p, {"metric", "max"}, {"metric", "max"})) continue;
        assure::Requirement q;
        r.ReadString(list[i], p, "metric", &q.metric);
        r.ReadDouble(list[i], p, "max", &q.max);
        u->requirements.push_back(q);
      }
    }
  }
  if (r.Has(n, "stress")) {
    const std::string p = path + ".stress";
    const YAML::Node st = n["stress"];
    if (r.ExpectMap(st, p, {"stages", "starts", "seed"}, {})) {
      long long v = 0;
      if (r.ReadInt(st, p, "starts", &v)) u->stress.starts = static_cast<int>(std::clamp<long long>(v, -1, 1000));
      r.ReadUint64(st, p, "seed", &u->stress.seed);
      if (r.Has(st, "stages")) {
        const YAML::Node stages = st["stages"];
        if (!stages.IsSequence() || stages.size() == 0) {
          r.Error(stages, p + ".stages", "expected a non-empty list of {algorithm, evaluations}");
        } else {
          u->stress.stages.clear();
          for (std::size_t i = 0; i < stages.size(); ++i) {
            const std::string q = p + ".stages[" + std::to_string(i) + "]";
            if (!r.ExpectMap(stages[i], q, {"algorithm", "evaluations"},
                             {"algorithm", "evaluations"})) {
              continue;
            }
            tune::StageOptions so;
            r.ReadString(stages[i], q, "algorithm", &so.algorithm);
            long long e = 0;
            if (r.ReadInt(stages[i], q, "evaluations", &e)) {
              so.evaluations = static_cast<int>(std::clamp<long long>(e, -1, 2'000'000'000));
            }
            u->stress.stages.push_back(so);
          }
        }
      }
    }
  }
  if (r.Has(n, "guarantee")) {
    const std::string p = path + ".guarantee";
    const YAML::Node g = n["guarantee"];
    if (r.ExpectMap(g, p, {"epsilon", "beta", "violations", "seed"}, {})) {
      r.ReadDouble(g, p, "epsilon", &u->guarantee.epsilon);
      r.ReadDouble(g, p, "beta", &u->guarantee.beta);
      long long v = 0;
      if (r.ReadInt(g, p, "violations", &v)) {
        u->guarantee.violations = static_cast<int>(std::clamp<long long>(v, -1, 1'000'000));
      }
      r.ReadUint64(g, p, "seed", &u->guarantee.seed);
    }
  }
  if (u->parameters.empty() && r.errors().size() == errors_before) {
    r.Error(n, path, "expected at least one uncertain parameter (plant, force_disturbance, "
                     "torque_disturbance, initial_state or reference)");
  }
  r.AddLocated(assure::Validate(*u));
}

void WriteUncertainty(std::ostream& o, const assure::UncertaintyClass& u) {
  if (!u.present) return;
  // Parameters are written back grouped as the file gives them: a section per family, one
  // range per key (vectors for per-axis keys, the common range for per-term shifts).
  auto range = [](const std::vector<const UncertainParameter*>& qs, bool vector) {
    const UncertainParameter& f = *qs.front();
    auto field = [&](auto get, double fill) {
      if (!vector) return Num(get(f));
      double v[3] = {fill, fill, fill};
      for (const auto* q : qs) v[q->index] = get(*q);
      return "[" + Num(v[0]) + ", " + Num(v[1]) + ", " + Num(v[2]) + "]";
    };
    const double nominal = f.Nominal();
    std::string s = "{min: " + field([](const auto& q) { return q.min; }, nominal) +
                    ", max: " + field([](const auto& q) { return q.max; }, nominal);
    if (f.distribution == Distribution::kNormal) {
      s += ", distribution: normal, mean: " + field([](const auto& q) { return q.mean; }, nominal) +
           ", sd: " + field([](const auto& q) { return q.sd; }, 1.0);
    }
    return s + "}";
  };
  // Group by the key (the name without its [k]).
  std::vector<std::pair<std::string, std::vector<const UncertainParameter*>>> groups;
  for (const auto& q : u.parameters) {
    const std::string key = q.name.substr(0, q.name.find('['));
    auto it = std::find_if(groups.begin(), groups.end(), [&](const auto& g) { return g.first == key; });
    if (it == groups.end()) {
      groups.push_back({key, {&q}});
    } else {
      it->second.push_back(&q);
    }
  }
  o << "uncertainty:\n";
  std::string section;
  for (const auto& [key, qs] : groups) {
    const std::string sec = key.substr(0, key.find('.'));
    const std::string leaf = key.substr(key.find('.') + 1);
    if (sec != section) {
      o << "  " << sec << ":\n";
      section = sec;
    }
    const UncertainParameter& f = *qs.front();
    const bool per_term = f.target == Target::kPhaseShift || f.target == Target::kStepTimeShift;
    o << "    " << leaf << ": " << range(qs, !per_term && f.index >= 0) << "\n";
  }
  o << "  noise_seeds: " << (u.vary_noise_seeds ? "vary" : "fixed")
    << "\n  hard_goals: " << (u.hard_goals ? "true" : "false") << "\n  requirements: [";
  for (std::size_t i = 0; i < u.requirements.size(); ++i) {
    o << (i ? ", " : "") << "{metric: " << u.requirements[i].metric
      << ", max: " << Num(u.requirements[i].max) << "}";
  }
  o << "]\n  stress:\n    starts: " << u.stress.starts << "\n    seed: " << u.stress.seed
    << "\n    stages:\n";
  for (const auto& s : u.stress.stages) {
    o << "      - {algorithm: " << s.algorithm << ", evaluations: " << s.evaluations << "}\n";
  }
  o << "  guarantee: {epsilon: " << Num(u.guarantee.epsilon) << ", beta: " << Num(u.guarantee.beta)
    << ", violations: " << u.guarantee.violations << ", seed: " << u.guarantee.seed << "}\n";
}

}  // namespace quadtune::problem::internal
