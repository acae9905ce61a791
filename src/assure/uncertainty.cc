#include "assure/uncertainty.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "common/random.h"

namespace quadtune::assure {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

scenario::Disturbance& FamilyOf(scenario::Scenario& s, Family f) {
  return f == Family::kTorque ? s.tau_d : s.d;
}

/// Sinusoid term k of a disturbance in the order the file lists them per axis (x, y, z):
/// null if it has fewer terms.
scenario::SinusoidTerm* TermAt(scenario::Disturbance& d, int k) {
  for (auto& axis : d.axes) {
    const int n = static_cast<int>(axis.terms.size());
    if (k < n) return &axis.terms[static_cast<std::size_t>(k)];
    k -= n;
  }
  return nullptr;
}

void Apply(const UncertainParameter& q, double v, scenario::Scenario* s) {
  const int i = q.index;
  switch (q.target) {
    case Target::kMassScale: s->mass_scale *= v; break;
    case Target::kInertiaScale:
      if (i < 0) {
        s->inertia_scale *= v;
      } else {
        s->inertia_scale[i] *= v;
      }
      break;
    case Target::kLiftScale: s->lift_scale *= v; break;
    case Target::kDragScale: s->drag_scale *= v; break;
    case Target::kRotorSpeedScale: s->rotor_speed_scale *= v; break;
    case Target::kAmplitudeScale:
      for (auto& axis : FamilyOf(*s, q.family).axes)
        for (auto& t : axis.terms) t.amplitude *= v;
      break;
    case Target::kConstantScale:
      for (auto& axis : FamilyOf(*s, q.family).axes) axis.offset *= v;
      break;
    case Target::kStepScale:
      for (auto& st : FamilyOf(*s, q.family).steps) st.value *= v;
      break;
    case Target::kFrequencyScale:
      for (auto& axis : FamilyOf(*s, q.family).axes)
        for (auto& t : axis.terms) t.omega *= v;
      break;
    case Target::kPhaseShift:
      if (auto* t = TermAt(FamilyOf(*s, q.family), i)) t->phase += v * kDegToRad;
      break;
    case Target::kStepTimeShift: {
      auto& steps = FamilyOf(*s, q.family).steps;
      if (i < static_cast<int>(steps.size())) {
        auto& st = steps[static_cast<std::size_t>(i)];
        st.time = std::max(0.0, st.time + v);  // a gust cannot start before the flight
      }
      break;
    }
    case Target::kInitialPosition: s->initial.p[i] += v; break;
    case Target::kInitialVelocity: s->initial.p_dot[i] += v; break;
    case Target::kInitialAttitude: s->initial.q[i] += v * kDegToRad; break;
    case Target::kInitialRate: s->initial.q_dot[i] += v; break;
    case Target::kReferenceTimeScale: {
      // p_r(s t): every term's angular rate times s, so the n-th derivative scales by s^n.
      std::array<scenario::SinusoidSignal, 3> p = s->reference.position();
      scenario::SinusoidSignal psi = s->reference.yaw();
      for (auto& axis : p)
        for (auto& t : axis.terms) t.omega *= v;
      for (auto& t : psi.terms) t.omega *= v;
      s->reference = scenario::Reference(p, psi, "sinusoids");
      break;
    }
  }
}

}  // namespace

double UncertainParameter::Nominal() const {
  switch (target) {
    case Target::kPhaseShift:
    case Target::kStepTimeShift:
    case Target::kInitialPosition:
    case Target::kInitialVelocity:
    case Target::kInitialAttitude:
    case Target::kInitialRate:
      return 0.0;
    default:
      return 1.0;
  }
}

Eigen::VectorXd UncertaintyClass::NominalMember() const {
  Eigen::VectorXd x(static_cast<Eigen::Index>(parameters.size()));
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const auto& q = parameters[j];
    x[static_cast<Eigen::Index>(j)] = std::clamp(q.Nominal(), q.min, q.max);
  }
  return x;
}

Eigen::VectorXd UncertaintyClass::DrawMember(std::uint64_t seed, std::uint64_t index) const {
  const std::uint64_t stream = SplitSeed(seed, index);
  Eigen::VectorXd x(static_cast<Eigen::Index>(parameters.size()));
  for (std::size_t j = 0; j < parameters.size(); ++j) {
    const auto& q = parameters[j];
    double v = 0.0;
    if (q.distribution == Distribution::kNormal) {
      v = std::clamp(q.mean + q.sd * StandardNormalAt(stream, j), q.min, q.max);
    } else {
      v = q.min + (q.max - q.min) * UniformOpen(Mix64(SplitSeed(stream, j)));
    }
    x[static_cast<Eigen::Index>(j)] = v;
  }
  return x;
}

std::vector<tune::Parameter> UncertaintyClass::SearchParameters() const {
  std::vector<tune::Parameter> out;
  for (const auto& q : parameters) {
    out.push_back({.name = q.name, .block = q.name, .components = {}, .min = q.min,
                   .max = q.max, .log = false});
  }
  return out;
}

std::vector<scenario::Scenario> MemberScenarios(const std::vector<scenario::Scenario>& base,
                                                const UncertaintyClass& u,
                                                const Eigen::VectorXd& x,
                                                std::uint64_t noise_stream) {
  QUADTUNE_DEMAND(x.size() == static_cast<Eigen::Index>(u.parameters.size()));
  std::vector<scenario::Scenario> out = base;
  for (std::size_t j = 0; j < out.size(); ++j) {
    for (std::size_t k = 0; k < u.parameters.size(); ++k) {
      Apply(u.parameters[k], x[static_cast<Eigen::Index>(k)], &out[j]);
    }
    if (noise_stream != 0 && out[j].noise.enabled()) {
      out[j].noise.seed = SplitSeed(noise_stream, j);
    }
  }
  return out;
}

std::vector<RequirementSpec> Requirements(const UncertaintyClass& u,
                                          const cost::ObjectiveOptions& goals) {
  std::vector<RequirementSpec> out;
  out.push_back({.name = "every run completes (the vehicle is not lost)", .metric = "", .max = 0.0});
  if (u.hard_goals) {
    for (const auto& g : goals.goals) {
      if (g.hard) {
        out.push_back({.name = "hard goal " + g.metric + " <= " + Fmt(g.target),
                       .metric = g.metric, .max = g.target});
      }
    }
  }
  for (const auto& r : u.requirements) {
    out.push_back({.name = r.metric + " <= " + Fmt(r.max), .metric = r.metric, .max = r.max});
  }
  return out;
}

MemberOutcome Margins(const std::vector<RequirementSpec>& requirements,
                      std::vector<cost::ScenarioOutcome> scenarios, double duration) {
  MemberOutcome out;
  // Completion: the earliest failure decides (2 - t_end / T lies in [1, 2]).
  double completes = 1.0;
  for (const auto& s : scenarios) {
    if (s.metrics.status != "ok") {
      const double frac = duration > 0.0 ? std::clamp(s.metrics.sim_seconds / duration, 0.0, 1.0) : 0.0;
      completes = std::min(completes, -cost::kFailurePenalty * (2.0 - frac));
    }
  }
  for (const auto& r : requirements) {
    if (r.metric.empty()) {
      out.margins.push_back(completes);
      continue;
    }
    double worst = -std::numeric_limits<double>::infinity();
    bool any = false;
    for (const auto& s : scenarios) {
      if (s.metrics.status != "ok") continue;
      worst = std::max(worst, cost::GoalMetricValue(s.metrics, r.metric));
      any = true;
    }
    // Graded margins are floored at -kFailurePenalty so that a failed run (completes <=
    // -kFailurePenalty) stays the worst outcome even against an absurd metric value.
    out.margins.push_back(any ? std::max(1.0 - worst / r.max, -cost::kFailurePenalty) : completes);
  }
  out.margin = out.margins.front();
  out.worst_requirement = 0;
  for (std::size_t i = 1; i < out.margins.size(); ++i) {
    if (out.margins[i] < out.margin) {
      out.margin = out.margins[i];
      out.worst_requirement = static_cast<int>(i);
    }
  }
  out.scenarios = std::move(scenarios);
  return out;
}

double BinomialTail(long long n, int k, double epsilon) {
  QUADTUNE_DEMAND(n >= 0 && k >= 0 && epsilon > 0.0 && epsilon < 1.0);
  if (k >= n) return 1.0;
  const double le = std::log(epsilon), l1e = std::log1p(-epsilon);
  const double dn = static_cast<double>(n);
  double sum = 0.0;
  for (int i = 0; i <= k; ++i) {
    const double di = static_cast<double>(i);
    const double log_term = std::lgamma(dn + 1.0) - std::lgamma(di + 1.0) -
                            std::lgamma(dn - di + 1.0) + di * le + (dn - di) * l1e;
    sum += std::exp(log_term);
  }
  return sum;
}

long long ScenarioSampleSize(double epsilon, double beta, int k) {
  QUADTUNE_DEMAND(epsilon > 0.0 && epsilon < 1.0 && beta > 0.0 && beta < 1.0 && k >= 0);
  // The tail falls monotonically in N; start from the k = 0 closed form (a lower bound for
  // any k) and double, then bisect.
  long long lo = std::max<long long>(
      k + 1, static_cast<long long>(std::floor(std::log(beta) / std::log1p(-epsilon))));
  if (BinomialTail(lo, k, epsilon) <= beta) {
    while (lo > k + 1 && BinomialTail(lo - 1, k, epsilon) <= beta) --lo;
    return lo;
  }
  long long hi = lo;
  while (BinomialTail(hi, k, epsilon) > beta) hi *= 2;
  while (hi - lo > 1) {
    const long long mid = lo + (hi - lo) / 2;
    if (BinomialTail(mid, k, epsilon) <= beta) {
      hi = mid;
    } else {
      lo = mid;
    }
  }
  return hi;
}

std::vector<ValidationError> Validate(const UncertaintyClass& u) {
  std::vector<ValidationError> e;
  const std::vector<std::string>& names = cost::GoalMetricNames();
  for (const auto& q : u.parameters) {
    const std::string p = "uncertainty." + q.name;
    if (!(std::isfinite(q.min) && std::isfinite(q.max) && q.min < q.max)) {
      e.push_back({.key_path = p, .message = "expected finite min < max"});
    }
    // A disturbance may be switched off (scale 0); a plant, a frequency or a speed may not.
    const bool may_vanish = q.target == Target::kAmplitudeScale ||
                            q.target == Target::kConstantScale || q.target == Target::kStepScale;
    if (q.Nominal() == 1.0 && (may_vanish ? q.min < 0.0 : !(q.min > 0.0))) {
      e.push_back({.key_path = p + ".min",
                   .message = may_vanish ? "expected a scale >= 0" : "expected a scale > 0"});
    }
    if (q.distribution == Distribution::kNormal &&
        !(std::isfinite(q.mean) && std::isfinite(q.sd) && q.sd > 0.0)) {
      e.push_back({.key_path = p + ".sd", .message = "expected a standard deviation > 0"});
    }
  }
  for (std::size_t i = 0; i < u.requirements.size(); ++i) {
    const std::string p = "uncertainty.requirements[" + std::to_string(i) + "]";
    const auto& r = u.requirements[i];
    if (std::find(names.begin(), names.end(), r.metric) == names.end()) {
      std::string valid;
      for (const auto& n : names) valid += (valid.empty() ? "" : ", ") + n;
      e.push_back({.key_path = p + ".metric",
                   .message = "unknown metric '" + r.metric + "'; valid choices are: " + valid});
    }
    if (!(std::isfinite(r.max) && r.max > 0.0)) {
      e.push_back({.key_path = p + ".max", .message = "expected a bound > 0"});
    }
  }
  const auto& g = u.guarantee;
  if (!(g.epsilon > 0.0 && g.epsilon < 1.0)) {
    e.push_back({.key_path = "uncertainty.guarantee.epsilon", .message = "expected 0 < epsilon < 1"});
  }
  if (!(g.beta > 0.0 && g.beta < 1.0)) {
    e.push_back({.key_path = "uncertainty.guarantee.beta",
                 .message = "expected 0 < beta < 1 (the probability that the statement is wrong)"});
  }
  if (g.violations < 0 || g.violations > 1000) {
    e.push_back({.key_path = "uncertainty.guarantee.violations",
                 .message = "expected 0 <= k <= 1000 allowed violations"});
  }
  if (u.stress.starts < 1 || u.stress.starts > 64) {
    e.push_back({.key_path = "uncertainty.stress.starts", .message = "expected 1 to 64 starts"});
  }
  if (u.stress.stages.empty()) {
    e.push_back({.key_path = "uncertainty.stress.stages", .message = "expected at least one stage"});
  }
  for (std::size_t i = 0; i < u.stress.stages.size(); ++i) {
    const auto& s = u.stress.stages[i];
    const std::string p = "uncertainty.stress.stages[" + std::to_string(i) + "]";
    const auto algorithms = tune::SupportedAlgorithms();
    if (s.algorithm == "ceres" ||
        std::find(algorithms.begin(), algorithms.end(), s.algorithm) == algorithms.end()) {
      e.push_back({.key_path = p + ".algorithm",
                   .message = "expected an NLopt algorithm of `quadtune tune` (not ceres: the "
                              "margin is not a least-squares objective), got '" +
                              s.algorithm + "'"});
    }
    if (s.evaluations < 1 || s.evaluations > 10'000'000) {
      e.push_back({.key_path = p + ".evaluations", .message = "expected 1 to 10000000"});
    }
  }
  return e;
}

}  // namespace quadtune::assure
