#include "certify/certificate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <set>

#include <nlohmann/json.hpp>

#include "certify/json_support.h"
#include "certify/quadratic.h"
#include "common/errors.h"
#include "common/text.h"

namespace quadtune::certify {

namespace {

using nlohmann::ordered_json;
using json_support::GainsJson;
using json_support::Num;
using json_support::Vec;

ordered_json BoundJson(const BoundValue& b) {
  ordered_json j;
  j["value"] = Num(b.value);
  j["evidence"] = b.evidence;
  j["formula_value"] = Num(b.formula_value);
  j["scenario"] = b.scenario;
  j["sampled_value"] = Num(b.sampled_value);
  j["sampled_scenario"] = b.sampled_scenario;
  j["sampled_note"] = "largest value at sampled times of the scenarios: a lower bound";
  return j;
}

ordered_json SupremumJson(const Supremum& s, bool unbounded) {
  ordered_json j;
  j["value"] = Num(s.value);
  j["evidence"] = s.evidence;
  j["samples"] = s.samples;
  if (unbounded) {
    j["unbounded"] = true;
    j["found_by"] = "zeta_bound";
    j["note"] = "zeta reaches 0 on the set at this mu_2: the supremum is infinite";
    return j;
  }
  j["found_by"] = s.found_by;
  if (s.evidence == "set-sampled") {
    j["convergence"] = {{"from_worst_samples", Num(s.route_samples)},
                        {"from_steepest_directions", Num(s.route_directions)},
                        {"converged", s.converged}};
  }
  j["scenario"] = s.scenario;
  j["t"] = Num(s.t);
  ordered_json at;
  at["e1"] = Vec(s.at.e1);
  at["e2"] = Vec(s.at.e2);
  at["e3"] = Vec(s.at.e3);
  at["w1"] = Vec(s.at.w1);
  at["w2"] = Vec(s.at.w2);
  at["d_tilde"] = Vec(s.at.d_tilde);
  at["tau_tilde"] = Vec(s.at.tau_tilde);
  at["e_p"] = Vec(s.at.e_p);
  at["V_T"] = Num(s.at.VT());
  j["at"] = at;
  ordered_json st = ordered_json::array();
  for (double v : s.state) st.push_back(Num(v));
  j["state"] = st;
  return j;
}

ordered_json RangeJson(const ValueRange& r) {
  ordered_json a = ordered_json::array();
  a.push_back(Num(r.lo));
  a.push_back(Num(r.hi));
  return a;
}

ordered_json ExoJson(const std::array<ValueRange, kExoDims>& exo) {
  ordered_json j;
  for (int i = 0; i < kExoDims; ++i) {
    j[ExoNames()[static_cast<std::size_t>(i)]] = RangeJson(exo[static_cast<std::size_t>(i)]);
  }
  return j;
}

ordered_json RegionJson(const CertifiedRegion& r) {
  ordered_json j;
  j["mu_2"] = Num(r.mu_2);
  j["e_p_box"] = Vec(r.e_p_box);
  j["values"] = ExoJson(r.exo);
  j["plant"] = "the paper's plant (1)-(2) with the controller's model (mass_scale 1)";
  ordered_json sc = ordered_json::array();
  for (const ScenarioSpan& s : r.scenarios) {
    ordered_json e;
    e["name"] = s.name;
    e["V_T0"] = Num(s.V_T0);
    e["e_p0_abs"] = Vec(s.e_p0_abs);
    e["mass_scale"] = Num(s.mass_scale);
    e["values"] = ExoJson(s.exo);
    sc.push_back(e);
  }
  j["scenarios"] = sc;
  j["in_words"] = r.Describe();
  return j;
}

}  // namespace

std::string StrengthOf(const std::string& verdict, Evidence evidence, Mode mode) {
  if (verdict != "certified") return "none";
  // The paper's conditions are not a sound proof (they bound e_2^T Y w_2 as if Y = I): at
  // most "the paper's conditions hold", whatever the evidence.
  if (mode == Mode::kPaper) return "paper_conditions";
  switch (evidence) {
    case Evidence::kInterval: return "proved";
    case Evidence::kSetSampled: return "sampled";
    case Evidence::kTrajectory: return "trajectory";
  }
  return "none";
}

std::string StatementOf(const Certificate& c) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "V_T(t) <= max(V_T(0), mu_2) for all t and V_T is ultimately below mu_0 = %.6g, "
                "so ||p - p_r|| is ultimately below %.6g m, ",
                c.theorem.mu_0, c.theorem.position_bound);
  const std::string what = buf;
  const std::string region = "for " + c.region.Describe();
  if (c.strength == "proved") {
    return "PROVED (interval evidence: every supremum is a rigorous upper bound over the "
           "region): " + what + region;
  }
  if (c.strength == "sampled") {
    return "CERTIFIED ON SAMPLED EVIDENCE, NOT PROVED (the suprema are sampled lower estimates "
           "raised by a 5% safety margin; a point of the region may still exceed them): " +
           what + region;
  }
  if (c.strength == "paper_conditions") {
    return "THE PAPER'S CONDITIONS HOLD, NOT A PROOF (paper mode: (32)-(33) bound e_2^T Y w_2 as "
           "if Y = I, which the strict mode corrects; " + std::string(ToString(c.evidence)) +
           " evidence): " + what + region;
  }
  if (c.strength == "trajectory") {
    return "CERTIFIED ON TRAJECTORY EVIDENCE ONLY (the suprema are the largest values along "
           "the simulated runs; states the runs did not visit are not covered): " + what +
           region;
  }
  return "nothing is claimed: the verdict is " + c.verdict;
}

std::string CertificateJson(const Certificate& c) {
  ordered_json j;
  j["verdict"] = c.verdict;
  j["mode"] = std::string(ToString(c.mode));
  j["evidence"] = std::string(ToString(c.evidence));
  j["problem"] = c.problem;
  j["version"] = c.version;
  j["explanation"] = c.explanation;
  ordered_json claim;
  claim["strength"] = c.strength;
  claim["statement"] = c.statement;
  claim["undecided"] = c.undecided;
  j["claim"] = claim;
  j["region"] = RegionJson(c.region);
  ordered_json conds = ordered_json::array();
  for (const Condition& k : c.theorem.conditions) {
    ordered_json e;
    e["name"] = k.name;
    e["lambda_min"] = Num(k.lambda_min);
    e["margin"] = Num(k.margin);
    e["holds"] = k.holds;
    conds.push_back(e);
  }
  j["conditions"] = conds;
  ordered_json k;
  k["delta_d"] = BoundJson(c.bounds.delta_d);
  k["delta_tau"] = BoundJson(c.bounds.delta_tau);
  k["mu_1"] = BoundJson(c.bounds.mu_1);
  k["mu_1"]["note"] = "Assumption 2 bound; the set samples use each scenario's own reference";
  k["beta_1"] = SupremumJson(c.suprema.beta_1, c.suprema_unbounded);
  k["beta_2"] = SupremumJson(c.suprema.beta_2, c.suprema_unbounded);
  k["psi_max"] = SupremumJson(c.suprema.psi_max, c.suprema_unbounded);
  k["y_max"] = SupremumJson(c.suprema.y_max, c.suprema_unbounded);
  // The value the algebra uses; with sampled evidence, the estimate times (1 + margin).
  const std::pair<const char*, double> used[] = {{"beta_1", c.constants.beta_1},
                                                 {"beta_2", c.constants.beta_2},
                                                 {"psi_max", c.constants.psi_max},
                                                 {"y_max", c.constants.y_max}};
  const EnclosedSupremum* enc[] = {&c.enclosure.beta_1, &c.enclosure.beta_2,
                                   &c.enclosure.psi_max, &c.enclosure.y_max};
  for (int i = 0; i < 4; ++i) {
    ordered_json& e = k[used[i].first];
    e["estimate"] = e["value"];
    e["value"] = Num(used[i].second);
    e["safety_margin"] = Num(c.sampled_margin);
    if (c.has_enclosure) {
      e["lower"] = Num(enc[i]->lower);
      e["upper"] = Num(enc[i]->upper);
      e["note"] = "value = upper, a rigorous bound over the region; lower is attained";
    }
  }
  if (c.evidence == Evidence::kSetSampled) {
    k["safety_margin"] = {
        {"value", Num(c.sampled_margin)},
        {"why", "sampled suprema are lower estimates; an audit found random + local "
                "maximisation at about 99.5% of the true values, and 5% is ten times that "
                "shortfall; the certificate is still only 'sampled', never 'proved'"}};
  }
  if (c.has_enclosure) {
    k["enclosure"] = {{"boxes", c.enclosure.boxes},
                      {"pruned", c.enclosure.pruned},
                      {"unbounded_boxes", c.enclosure.unbounded_boxes},
                      {"converged", c.enclosure.converged}};
  }
  ordered_json eps;
  eps["value"] = Num(c.constants.eps);
  eps["evidence"] = "optimised";
  eps["note"] = "argmin over eps of mu_0 (golden section on log eps) at this mu_2";
  k["eps"] = eps;
  ordered_json mu2;
  mu2["value"] = Num(c.constants.mu_2);
  mu2["evidence"] = c.evidence == Evidence::kTrajectory ? "smallest: max(V_T0, mu_0 (1 + 1e-6))"
                                                        : "search";
  mu2["tilt_ceiling"] = Num(c.mu2_tilt_ceiling);
  mu2["lower_bound"] = Num(c.mu0_lower_bound);
  ordered_json trials = ordered_json::array();
  for (const Mu2Trial& t : c.trials) {
    ordered_json e;
    e["mu_2"] = Num(t.mu_2);
    e["eps"] = Num(t.eps);
    e["mu_0"] = Num(t.mu_0);
    e["certified"] = t.certified;
    e["first_failure"] = t.first_failure;
    trials.push_back(e);
  }
  mu2["trials"] = trials;
  k["mu_2"] = mu2;
  k["zeta_ref_min"] = {{"value", Num(c.constants.zeta_ref_min)},
                       {"evidence", "formula"},
                       {"note", "g - sup|z_r''| - sup d_3 over the scenarios"}};
  k["e_pz0_max"] = {{"value", Num(c.constants.e_pz0_max)}, {"evidence", "initial_state"}};
  j["constants"] = k;
  j["c0"] = Num(c.theorem.c0);
  j["c1"] = Num(c.theorem.c1);
  j["mu_0"] = Num(c.theorem.mu_0);
  j["position_bound"] = Num(c.theorem.position_bound);
  j["binding_condition"] = c.theorem.binding_condition;
  j["dominant_c1_term"] = c.theorem.dominant_c1_term;
  j["zeta_min"] = Num(c.theorem.zeta_min);
  j["V_T0"] = Num(c.V_T0);
  j["V_T0_scenario"] = c.V_T0_scenario;
  ordered_json ref;
  ordered_json runs = ordered_json::array();
  for (const RunRecord& r : c.runs) {
    ordered_json e;
    e["scenario"] = r.scenario;
    e["status"] = r.status;
    e["noisy"] = r.noisy;
    e["samples"] = r.samples;
    e["V_T0"] = Num(r.V_T0);
    e["max_V_T"] = Num(r.max_V_T);
    e["t_max_V_T"] = Num(r.t_max_V_T);
    e["V_T_bound"] = Num(std::max(r.V_T0, c.constants.mu_2));
    e["steady_error_max"] = Num(r.steady_error_max);
    e["rmse_steady"] = Num(r.rmse_steady);
    runs.push_back(e);
  }
  ref["runs"] = runs;
  ref["max_V_T"] = Num(c.max_V_T);
  ref["checked"] = c.theorem.all_hold;
  ref["violations"] = c.violations;
  j["refutation"] = ref;
  j["gains"] = GainsJson(c.gains);
  j["notes"] = c.notes;
  return j.dump(2) + "\n";
}

std::string VerdictSummary(const Certificate& c) {
  std::string verdict = c.verdict == "certified"       ? "CERTIFIED"
                        : c.verdict == "not_certified" ? "NOT CERTIFIED"
                                                       : "UNKNOWN";
  char buf[2048];
  // The verdict, then why: one reason per line, the first failing condition and its margin
  // first (an explanation without its reasons, from elsewhere, is wrapped as one).
  std::string s = verdict + " (mode " + std::string(ToString(c.mode)) + ", evidence " +
                  std::string(ToString(c.evidence)) + ")\n";
  const std::vector<std::string> reasons =
      c.reasons.empty() && !c.explanation.empty() ? std::vector<std::string>{c.explanation} : c.reasons;
  for (const std::string& r : reasons) s += WrapText(r, "  ", "    ");
  std::snprintf(buf, sizeof buf,
                "  c0 = %.6g (binding %s), c1 = %.6g (dominant %s), mu_0 = %.6g, mu_2 = %.6g, "
                "eps = %.6g\n"
                "  position bound %.6g m; V_T(0) = %.6g; zeta_min on the set %.6g m/s^2\n"
                "  delta_d = %.6g (%s), delta_tau = %.6g (%s), mu_1 = %.6g (%s)\n"
                "  beta_1 = %.6g, beta_2 = %.6g, psi_max = %.6g, y_max = %.6g (%s)\n",
                c.theorem.c0, c.theorem.binding_condition.c_str(), c.theorem.c1,
                c.theorem.dominant_c1_term.c_str(), c.theorem.mu_0, c.constants.mu_2,
                c.constants.eps, c.theorem.position_bound, c.V_T0, c.theorem.zeta_min,
                c.bounds.delta_d.value, c.bounds.delta_d.evidence.c_str(),
                c.bounds.delta_tau.value, c.bounds.delta_tau.evidence.c_str(),
                c.bounds.mu_1.value, c.bounds.mu_1.evidence.c_str(), c.constants.beta_1,
                c.constants.beta_2, c.constants.psi_max, c.constants.y_max,
                c.suprema.beta_1.evidence.c_str());
  s += buf;
  s += "  claim: " + c.statement + "\n";
  std::snprintf(buf, sizeof buf, "  refutation: %zu runs, max V_T = %.6g, %zu violations%s\n",
                c.runs.size(), c.max_V_T, c.violations.size(),
                c.theorem.all_hold ? "" : " (not checked: not certified)");
  s += buf;
  for (const RunRecord& r : c.runs) {
    std::snprintf(buf, sizeof buf,
                  "    %s: %s, V_T(0) = %.6g, max V_T = %.6g, steady max ||e_p|| = %.6g m\n",
                  r.scenario.c_str(), r.status.c_str(), r.V_T0, r.max_V_T, r.steady_error_max);
    s += buf;
  }
  for (const std::string& v : c.violations) s += "  !!! VIOLATION: " + v + "\n";
  // No line wider than the terminal's 100 columns: each long one continues, indented, below.
  return WrapLines(s);
}

namespace {

using nlohmann::json;
using json_support::Get;
using json_support::Malformed;
using json_support::Number;
using json_support::Same;
using json_support::Show;
using json_support::Vector;

}  // namespace

namespace {
/// Every key path CertificateJson can write: the union over certificates that exercise each
/// optional part (every evidence kind, an enclosure, unbounded suprema, one element in each
/// list). Generated from the writer, so a key it adds is known here without a second list.
const std::set<std::string>& TheoremKeyPaths() {
  static const std::set<std::string> paths = [] {
    std::set<std::string> out;
    for (const Evidence e : {Evidence::kTrajectory, Evidence::kSetSampled, Evidence::kInterval}) {
      for (const bool unbounded : {false, true}) {
        Certificate c;
        c.evidence = e;
        c.suprema_unbounded = unbounded;
        c.has_enclosure = e == Evidence::kInterval;
        for (Supremum* s : {&c.suprema.beta_1, &c.suprema.beta_2, &c.suprema.psi_max,
                            &c.suprema.y_max}) {
          s->evidence = std::string(ToString(e));
        }
        c.theorem.conditions.push_back({});
        c.trials.push_back({});
        c.runs.push_back({});
        c.region.scenarios.push_back({});
        c.violations.push_back("");
        c.notes.push_back("");
        json_support::KeyPaths(json::parse(CertificateJson(c)), "", &out);
      }
    }
    return out;
  }();
  return paths;
}
}  // namespace

CheckResult CheckCertificateJson(const std::string& text) {
  const json j = json_support::ParseCertificate(text);
  if (j.contains("theorem") && j.at("theorem") == "quadratic") {
    return CheckQuadraticCertificateJson(text);
  }
  CheckResult res;
  // Keys quadtune does not write: a hand edit or another tool's certificate, whose meaning
  // this checker cannot vouch for.
  for (const std::string& k : json_support::UnknownKeys(j, TheoremKeyPaths())) {
    res.mismatches.push_back(k + ": unknown key (not one that quadtune verify writes)");
  }
  const double nan = std::nan("");
  const json& mode_j = Get(j, "", "mode");
  if (!mode_j.is_string() || !ParseMode(mode_j.get<std::string>())) {
    Malformed("mode", "expected \"strict\" or \"paper\"");
  }
  const Mode mode = *ParseMode(mode_j.get<std::string>());
  const json& verdict_j = Get(j, "", "verdict");
  if (!verdict_j.is_string()) Malformed("verdict", "expected a string");
  const json& g = Get(j, "", "gains");
  const control::DobDscGains gains = json_support::GainsFrom(g);
  const json& k = Get(j, "", "constants");
  auto constant = [&](const char* name, double null_value) {
    const json& e = Get(k, "constants.", name);
    const std::string key = std::string("constants.") + name + ".value";
    const double v = Number(Get(e, std::string("constants.") + name + ".", "value"), key,
                            null_value);
    if (std::isnan(v)) Malformed(key, "expected a number");
    return v;
  };
  TheoremConstants c;
  c.delta_d = constant("delta_d", nan);
  c.delta_tau = constant("delta_tau", nan);
  constant("mu_1", nan);
  c.beta_1 = constant("beta_1", kInf);  // null: unbounded supremum
  c.beta_2 = constant("beta_2", kInf);
  c.psi_max = constant("psi_max", kInf);
  c.y_max = constant("y_max", kInf);
  c.eps = constant("eps", nan);
  c.mu_2 = constant("mu_2", nan);
  c.zeta_ref_min = constant("zeta_ref_min", nan);
  c.e_pz0_max = constant("e_pz0_max", nan);
  const double V_T0 = Number(Get(j, "", "V_T0"), "V_T0", nan);
  if (std::isnan(V_T0)) Malformed("V_T0", "expected a number");
  const json& ref = Get(j, "", "refutation");
  const json& violations = Get(ref, "refutation.", "violations");
  if (!violations.is_array()) Malformed("refutation.violations", "expected a list");
  Get(ref, "refutation.", "runs");
  Get(ref, "refutation.", "max_V_T");
  const json& evidence_j = Get(j, "", "evidence");
  if (!evidence_j.is_string() || !ParseEvidence(evidence_j.get<std::string>())) {
    Malformed("evidence", "expected \"trajectory\", \"set-sampled\" or \"interval\"");
  }
  const Evidence evidence = *ParseEvidence(evidence_j.get<std::string>());
  Get(j, "", "problem");
  Get(j, "", "version");

  const TheoremResult t = EvaluateTheorem(mode, gains, c, V_T0);
  auto mismatch = [&](const std::string& key, const std::string& rec, const std::string& com) {
    res.mismatches.push_back(key + ": recorded " + rec + ", recomputed " + com);
  };
  // The sampled margin: with set-sampled evidence each supremum the algebra uses must be its
  // estimate raised by at least kSampledSupremumMargin.
  const char* sup_names[] = {"beta_1", "beta_2", "psi_max", "y_max"};
  const double used[] = {c.beta_1, c.beta_2, c.psi_max, c.y_max};
  double lower_ends[4] = {0.0, 0.0, 0.0, 1.0};
  for (int i = 0; i < 4; ++i) {
    const json& e = Get(k, "constants.", sup_names[i]);
    const std::string key = std::string("constants.") + sup_names[i];
    if (evidence == Evidence::kSetSampled) {
      const double est = Number(Get(e, key + ".", "estimate"), key + ".estimate", kInf);
      const double need = i == 3 ? std::max(1.0, est * (1.0 + kSampledSupremumMargin))
                                 : est * (1.0 + kSampledSupremumMargin);
      if (!(used[i] >= need * (1.0 - kAlgebraRelTol)) && std::isfinite(used[i])) {
        mismatch(key + ".value", Show(used[i]),
                 "at least " + Show(need) + " (estimate x (1 + sampled safety margin))");
      }
    }
    if (evidence == Evidence::kInterval && e.contains("lower")) {
      lower_ends[i] = Number(e.at("lower"), key + ".lower", kInf);
      const double upper = Number(Get(e, key + ".", "upper"), key + ".upper", kInf);
      if (!(lower_ends[i] <= upper) && std::isfinite(upper)) {
        mismatch(key + ".lower", Show(lower_ends[i]), "at most upper = " + Show(upper));
      }
      if (!Same(upper, used[i]) && !(i == 3 && used[i] == 1.0 && upper <= 1.0)) {
        mismatch(key + ".value", Show(used[i]), "upper = " + Show(upper));
      }
    }
  }
  // The region: every recorded scenario must lie in it, at the certificate's mu_2.
  const json& region_j = Get(j, "", "region");
  CertifiedRegion region;
  region.mu_2 = Number(Get(region_j, "region.", "mu_2"), "region.mu_2", nan);
  if (!Same(region.mu_2, c.mu_2)) mismatch("region.mu_2", Show(region.mu_2), Show(c.mu_2));
  region.e_p_box = Vector<3>(Get(region_j, "region.", "e_p_box"), "region.e_p_box");
  auto read_exo = [&](const json& vj, const std::string& key,
                      std::array<ValueRange, kExoDims>* out) {
    for (int i = 0; i < kExoDims; ++i) {
      const std::string& name = ExoNames()[static_cast<std::size_t>(i)];
      const Eigen::Vector2d r = Vector<2>(Get(vj, key + ".", name.c_str()), key + "." + name);
      (*out)[static_cast<std::size_t>(i)] = {r[0], r[1]};
    }
  };
  read_exo(Get(region_j, "region.", "values"), "region.values", &region.exo);
  const json& spans = Get(region_j, "region.", "scenarios");
  if (!spans.is_array() || spans.empty()) Malformed("region.scenarios", "expected a non-empty list");
  for (std::size_t i = 0; i < spans.size(); ++i) {
    const std::string p = "region.scenarios[" + std::to_string(i) + "]";
    ScenarioSpan s;
    const json& name = Get(spans[i], p + ".", "name");
    if (!name.is_string()) Malformed(p + ".name", "expected a string");
    s.name = name.get<std::string>();
    s.V_T0 = Number(Get(spans[i], p + ".", "V_T0"), p + ".V_T0", nan);
    s.e_p0_abs = Vector<3>(Get(spans[i], p + ".", "e_p0_abs"), p + ".e_p0_abs");
    s.mass_scale = Number(Get(spans[i], p + ".", "mass_scale"), p + ".mass_scale", nan);
    read_exo(Get(spans[i], p + ".", "values"), p + ".values", &s.exo);
    if (s.V_T0 > V_T0 * (1.0 + kAlgebraRelTol)) {
      mismatch(p + ".V_T0", Show(s.V_T0), "at most V_T0 = " + Show(V_T0));
    }
    region.scenarios.push_back(std::move(s));
  }
  const std::vector<std::string> outside = region.Outside();
  const bool certified_claim = verdict_j.get<std::string>() == "certified";
  if (certified_claim) {
    for (const std::string& o : outside) res.mismatches.push_back("region: " + o);
  }
  auto number = [&](const std::string& key, const json& rec_j, double recomputed) {
    const double rec = Number(rec_j, key, nan);
    if (!Same(rec, recomputed)) mismatch(key, Show(rec), Show(recomputed));
  };
  const json& conds = Get(j, "", "conditions");
  if (!conds.is_array()) Malformed("conditions", "expected a list");
  if (conds.size() != t.conditions.size()) {
    mismatch("conditions", std::to_string(conds.size()) + " entries",
             std::to_string(t.conditions.size()));
  } else {
    for (std::size_t i = 0; i < conds.size(); ++i) {
      const std::string p = "conditions[" + std::to_string(i) + "].";
      const json& e = conds[i];
      const json& name = Get(e, p, "name");
      if (!name.is_string() || name.get<std::string>() != t.conditions[i].name) {
        mismatch(p + "name", name.dump(), t.conditions[i].name);
      }
      number(p + "lambda_min", Get(e, p, "lambda_min"), t.conditions[i].lambda_min);
      number(p + "margin", Get(e, p, "margin"), t.conditions[i].margin);
      const json& holds = Get(e, p, "holds");
      if (!holds.is_boolean()) Malformed(p + "holds", "expected true or false");
      if (holds.get<bool>() != t.conditions[i].holds) {
        mismatch(p + "holds", holds.dump(), t.conditions[i].holds ? "true" : "false");
      }
    }
  }
  number("c0", Get(j, "", "c0"), t.c0);
  number("c1", Get(j, "", "c1"), t.c1);
  number("mu_0", Get(j, "", "mu_0"), t.mu_0);
  number("position_bound", Get(j, "", "position_bound"), t.position_bound);
  auto text_key = [&](const char* key, const std::string& recomputed) {
    const json& v = Get(j, "", key);
    if (!v.is_string()) Malformed(key, "expected a string");
    if (v.get<std::string>() != recomputed) mismatch(key, v.get<std::string>(), recomputed);
  };
  text_key("binding_condition", t.binding_condition);
  text_key("dominant_c1_term", t.dominant_c1_term);
  std::string verdict = t.all_hold ? (violations.empty() ? "certified" : "unknown")
                                   : "not_certified";
  if (!t.all_hold && evidence == Evidence::kInterval) {
    // Undecided: the attained lower ends would satisfy the conditions.
    TheoremConstants lower = c;
    lower.beta_1 = lower_ends[0];
    lower.beta_2 = lower_ends[1];
    lower.psi_max = lower_ends[2];
    lower.y_max = std::max(1.0, lower_ends[3]);
    const double eps = OptimalEps(mode, gains, lower);
    if (std::isfinite(eps)) lower.eps = eps;
    if (EvaluateTheorem(mode, gains, lower, V_T0).all_hold) verdict = "unknown";
  }
  text_key("verdict", verdict);
  // The refutation must agree with the verdict: it was checked exactly when the conditions
  // hold, and a certified verdict needs every recorded run within its V_T bound.
  const json& checked = Get(ref, "refutation.", "checked");
  if (!checked.is_boolean()) Malformed("refutation.checked", "expected true or false");
  if (checked.get<bool>() != t.all_hold) {
    mismatch("refutation.checked", checked.dump(), t.all_hold ? "true" : "false");
  }
  const json& runs = Get(ref, "refutation.", "runs");
  if (!runs.is_array()) Malformed("refutation.runs", "expected a list");
  if (t.all_hold && runs.empty()) mismatch("refutation.runs", "no runs", "at least one");
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string p = "refutation.runs[" + std::to_string(i) + "]";
    const double r_v0 = Number(Get(runs[i], p + ".", "V_T0"), p + ".V_T0", nan);
    const double r_max = Number(Get(runs[i], p + ".", "max_V_T"), p + ".max_V_T", nan);
    const double r_bound = Number(Get(runs[i], p + ".", "V_T_bound"), p + ".V_T_bound", nan);
    if (!Same(r_bound, std::max(r_v0, c.mu_2))) {
      mismatch(p + ".V_T_bound", Show(r_bound), Show(std::max(r_v0, c.mu_2)));
    }
    const json& status = Get(runs[i], p + ".", "status");
    // Every run is of a scenario of the region (the claim and its evidence speak of one set).
    const json& scenario = Get(runs[i], p + ".", "scenario");
    if (!scenario.is_string()) Malformed(p + ".scenario", "expected a string");
    const ScenarioSpan* span = nullptr;
    for (const ScenarioSpan& sp : region.scenarios) {
      if (sp.name == scenario.get<std::string>()) span = &sp;
    }
    if (span == nullptr) {
      mismatch(p + ".scenario", scenario.dump(), "a scenario of region.scenarios");
    } else if (!Same(r_v0, span->V_T0)) {
      // The run starts where its scenario does: the bounds below are taken at its V_T(0).
      mismatch(p + ".V_T0", Show(r_v0), "its scenario's V_T0 = " + Show(span->V_T0));
    }
    // Steady error (strict mode): from (34), V_T(t) <= Vb = max(V_T(0), mu_0') for all t, and
    // d||e_p||/dt <= -gamma ||e_p|| + sqrt(2 Vb) (gamma = min Gamma_p) keeps ||e_p(t)|| below
    // max(||e_p(0)||, sqrt(2 Vb) / gamma) at every time: the time-free form of the envelope
    // verify checks sample by sample, so a certified run above it contradicts the verdict.
    // (Paper mode bounds ||e_p|| by mu_0 itself, which is not a consequence of (34).)
    const double r_steady =
        Number(Get(runs[i], p + ".", "steady_error_max"), p + ".steady_error_max", nan);
    if (verdict == "certified" && mode == Mode::kStrict && span != nullptr && t.c0 > 0.0) {
      const double mu0_env = t.c1 / (2.0 * t.c0);
      const double gamma = gains.Gamma_p.minCoeff();
      const double envelope = std::max(span->e_p0_abs.norm(),
                                       std::sqrt(2.0 * std::max(r_v0, mu0_env)) / gamma);
      if (!(r_steady <= envelope * (1.0 + kRefutationRelTol))) {
        mismatch(p + ".steady_error_max", Show(r_steady) + " m under a certified verdict",
                 "at most " + Show(envelope) +
                     " m (max(||e_p(0)||, sqrt(2 max(V_T0, mu_0)) / min Gamma_p))");
      }
    }
    if (verdict == "certified" &&
        (!(r_max <= r_bound * (1.0 + kRefutationRelTol)) ||
         !status.is_string() || status.get<std::string>() != "ok")) {
      mismatch(p, "max_V_T " + Show(r_max) + " (status " + status.dump() + ") under a certified verdict",
               "a violation in refutation.violations (max V_T above " + Show(r_bound) +
                   " or a run that stopped)");
    }
  }
  // A checked refutation ran every scenario of the region: one without a run is a claim
  // without its evidence.
  if (t.all_hold) {
    for (const ScenarioSpan& sp : region.scenarios) {
      bool ran = false;
      for (const json& run : runs) {
        ran = ran || (run.is_object() && run.contains("scenario") && run.at("scenario") == sp.name);
      }
      if (!ran) mismatch("refutation.runs", "no run of scenario " + sp.name, "one per scenario of the region");
    }
  }
  const json& claim = Get(j, "", "claim");
  const json& strength = Get(claim, "claim.", "strength");
  if (!strength.is_string()) Malformed("claim.strength", "expected a string");
  if (strength.get<std::string>() != StrengthOf(verdict, evidence, mode)) {
    mismatch("claim.strength", strength.get<std::string>(), StrengthOf(verdict, evidence, mode));
  }
  res.consistent = res.mismatches.empty();
  res.verdict = verdict;
  return res;
}

double CertificateMargin(const Certificate& c) {
  const control::DobDscGains& k = c.gains;
  constexpr double kZetaScale = 9.80665;  // m/s^2: standard gravity, a fixed unit of zeta.
  double margin = kInf;
  // A failing condition with a margin that is not finite (mu0_below_mu2 once c0 <= 0 makes
  // mu_0 infinite, say) counts, at the floor, only when no failing condition has a finite
  // margin. Otherwise it is a consequence of the finite failure, and the finite margin is the
  // distance the gains have to move: the value stays graded for a search instead of sitting
  // at -kMarginFloor wherever one condition fails.
  bool finite_failure = false;
  for (const Condition& cond : c.theorem.conditions) {
    finite_failure = finite_failure || (!cond.holds && std::isfinite(cond.margin));
  }
  for (const Condition& cond : c.theorem.conditions) {
    if (finite_failure && !cond.holds && !std::isfinite(cond.margin)) continue;
    // V_T(0) <= mu_2 counts only when it fails: the mu_2 search takes mu_2 >= V_T(0) whenever
    // it can, so this margin is 0 at most certified points and says nothing about the gains.
    if (cond.name == "VT0_within_mu2" && cond.holds) continue;
    double scale = 1.0;
    if (cond.name == "K1_star" || cond.name == "K2_star" || cond.name == "L1_star" ||
        cond.name == "L2_star") {
      scale = 0.5;
    } else if (cond.name == "K3") {
      scale = k.K3.maxCoeff();
    } else if (cond.name == "zeta_positive_on_set") {
      scale = kZetaScale;
    } else if (cond.name == "Gamma1_star") {
      scale = k.Gamma1.cwiseInverse().minCoeff();
    } else if (cond.name == "Gamma2_star") {
      scale = k.Gamma2.cwiseInverse().minCoeff();
    } else if (cond.name == "mu0_below_mu2" || cond.name == "VT0_within_mu2") {
      scale = c.constants.mu_2;
    }
    double m = cond.margin / scale;
    if (std::isnan(m) || !(scale > 0.0)) m = -kMarginFloor;
    margin = std::min(margin, std::clamp(m, -kMarginFloor, kMarginFloor));
  }
  if (c.theorem.conditions.empty()) margin = -kMarginFloor;
  if (c.verdict == "certified") return std::max(margin, 0.0);
  // Not certified: strictly negative, whatever the margins say (a strict condition at exactly
  // 0, or conditions that hold while the refutation found a violation).
  if (margin > 0.0 && c.verdict == "unknown") return -kUnknownMarginPenalty;
  return std::min(margin, -kNotCertifiedMinMargin);
}

}  // namespace quadtune::certify
