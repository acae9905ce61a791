#include "certify/verify.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace quadtune::certify {

namespace {

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

/// The constants the algebra uses: the suprema times (1 + margin) (y_max stays >= 1).
void SetSuprema(const Suprema& s, TheoremConstants* c, double margin = 0.0) {
  const double f = 1.0 + margin;
  c->beta_1 = s.beta_1.value * f;
  c->beta_2 = s.beta_2.value * f;
  c->psi_max = s.psi_max.value * f;
  c->y_max = std::max(1.0, s.y_max.value * f);
}

/// Unbounded suprema (zeta reaches 0 on the set).
Suprema UnboundedSuprema(const char* evidence) {
  Suprema s;
  for (Supremum* p : {&s.beta_1, &s.beta_2, &s.psi_max, &s.y_max}) {
    p->value = kInf;
    p->evidence = evidence;
    p->found_by = "zeta_bound";
  }
  return s;
}

/// c0 of the gain-only conditions.
double FixedC0(const control::DobDscGains& k) {
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5);
  return std::min({(k.K1 - half).minCoeff(), (k.K2 - half).minCoeff(), k.K3.minCoeff(),
                   (k.L1 - half).minCoeff(), (k.L2 - half).minCoeff()});
}

struct Attempt {
  double mu_2 = 0.0;
  TheoremConstants constants;
  TheoremResult theorem;
  Suprema suprema;
  bool unbounded = false;
  bool has_enclosure = false;
  EnclosureResult enclosure;
};

/// Evaluates the theorem at one mu_2 with set-sampled suprema (or unbounded ones above the
/// tilt ceiling).
Attempt AttemptAt(const VerifyInput& in, const ClassBounds& bounds, const TheoremConstants& base,
                  double mu_2, double V_T0) {
  Attempt a;
  a.mu_2 = mu_2;
  a.constants = base;
  a.constants.mu_2 = mu_2;
  a.unbounded = !(ZetaLowerBound(in.gains, base.zeta_ref_min, base.e_pz0_max, mu_2) > 0.0);
  const bool interval = in.options.evidence == Evidence::kInterval;
  const char* evidence = interval ? "interval" : "set-sampled";
  const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, mu_2);
  a.suprema = a.unbounded ? UnboundedSuprema(evidence)
                          : SetSampledSuprema(in.gains, in.airframe, in.scenarios, bounds, mu_2,
                                              in.options, in.threads, &region);
  if (interval && !a.unbounded) {
    // The sampled values are attained: lower ends. The algebra uses the proved upper ends, so
    // the (mu_2, eps) search runs on enclosures and its final margin is a proved margin.
    EnclosureOptions eo;
    eo.max_boxes = in.options.interval_boxes;
    eo.rel_gap = in.options.interval_gap;
    a.enclosure = EncloseSuprema(in.gains, in.airframe, region, a.suprema.beta_1.value,
                                 a.suprema.beta_2.value, a.suprema.psi_max.value,
                                 a.suprema.y_max.value, eo);
    a.has_enclosure = true;
    a.suprema.beta_1.value = a.enclosure.beta_1.upper;
    a.suprema.beta_2.value = a.enclosure.beta_2.upper;
    a.suprema.psi_max.value = a.enclosure.psi_max.upper;
    a.suprema.y_max.value = a.enclosure.y_max.upper;
    for (Supremum* p : {&a.suprema.beta_1, &a.suprema.beta_2, &a.suprema.psi_max,
                        &a.suprema.y_max}) {
      p->evidence = "interval";
      p->found_by = "interval_enclosure";
      p->samples = a.enclosure.boxes;
    }
  }
  SetSuprema(a.suprema, &a.constants,
             in.options.evidence == Evidence::kSetSampled ? kSampledSupremumMargin : 0.0);
  const double eps = OptimalEps(in.options.mode, in.gains, a.constants);
  a.constants.eps = std::isfinite(eps) ? eps : 1.0;
  a.theorem = EvaluateTheorem(in.options.mode, in.gains, a.constants, V_T0);
  return a;
}

/// Why the first failing condition fails and what would change it, one reason per entry, the
/// condition and its margin first (the explanation is them joined by spaces).
std::vector<std::string> FailureReasons(const Certificate& c, const Condition& f) {
  const TheoremConstants& k = c.constants;
  const double kfac = c.mode == Mode::kStrict ? 2.0 : 1.0;
  const char* mu0def = c.mode == Mode::kStrict ? "c1/(2 c0)" : "c1/c0";
  std::vector<std::string> out = {"first failing condition: " + f.name + Fmt(" (margin %.6g).", f.margin)};
  const double c1_0 = (k.delta_d * k.delta_d + k.delta_tau * k.delta_tau +
                       c.gains.eps2 * c.gains.eps2) / 2.0;
  const double c0_fixed = FixedC0(c.gains);
  if (f.name == "K1_star" || f.name == "K2_star" || f.name == "L1_star" || f.name == "L2_star") {
    out.push_back("Every entry of " + f.name.substr(0, 2) + " must exceed 1/2; raise it.");
  } else if (f.name == "K3") {
    out.push_back("Every entry of K3 must be positive.");
  } else if (f.name == "zeta_positive_on_set") {
    out.push_back(Fmt("zeta = eps_1 reaches 0 on {V_T <= mu_2} for every mu_2 >= %.6g (at zero error "
                      "zeta >= %.6g m/s^2, and it falls by sqrt(2 mu_2) sqrt(1 + (k13 + gp3)^2) + gp3^2 R_z), "
                      "so the desired tilt reaches 90 degrees and Psi, Y are unbounded: no finite "
                      "certificate there.",
                      c.mu2_tilt_ceiling, k.zeta_ref_min));
    std::string s = Fmt("A certificate needs mu_2 >= V_T(0) = %.6g and mu_2 > mu_0 >= %.6g", c.V_T0,
                        c.mu0_lower_bound);
    const double dt2 = k.delta_tau * k.delta_tau / 2.0, dd2 = k.delta_d * k.delta_d / 2.0;
    if (dt2 >= dd2 && dt2 > 0.0) {
      s += Fmt(" (delta_tau = %.6g rad/s^3 alone makes c1 >= %.6g; with c0 <= %.6g", k.delta_tau,
               dt2, c0_fixed);
    } else {
      s += Fmt(" (c1 >= %.6g; with c0 <= %.6g", c1_0, c0_fixed);
    }
    s += std::string(", mu_0 = ") + mu0def + Fmt(" >= %.6g)", c1_0 / (kfac * c0_fixed));
    if (c.mu0_lower_bound >= c.mu2_tilt_ceiling) {
      s += ": no mu_2 keeps the tilt below 90 degrees.";
    } else {
      s += Fmt(": V_T(0) = %.6g is above the ceiling %.6g.", c.V_T0, c.mu2_tilt_ceiling);
    }
    out.push_back(s);
    out.push_back("What would change it: smaller disturbance rates (delta_d, delta_tau), larger c0 "
                  "(K, L gains), a smaller initial error, or a reference with less vertical acceleration.");
  } else if (f.name == "Gamma1_star") {
    out.push_back(Fmt("Gamma1^-1 = %.6g must exceed beta_1^2/(2 eps) + Psi_max/2 = %.6g + %.6g; shorten "
                      "the Gamma1 filter time constants or reduce Psi_max (zeta^2 (1 + thetabar^2)).",
                      c.gains.Gamma1.cwiseInverse().minCoeff(), k.beta_1 * k.beta_1 / (2.0 * k.eps),
                      k.psi_max / 2.0));
  } else if (f.name == "Gamma2_star") {
    const double y2 = c.mode == Mode::kStrict ? k.y_max * k.y_max : 1.0;
    out.push_back(Fmt("Gamma2^-1 = %.6g must exceed beta_2^2/(2 eps) + y/2 = %.6g + %.6g; beta_2 grows "
                      "like |w_1|/Gamma1^2, so Gamma2 must be far shorter than Gamma1.",
                      c.gains.Gamma2.cwiseInverse().minCoeff(), k.beta_2 * k.beta_2 / (2.0 * k.eps),
                      y2 / 2.0));
  } else if (f.name == "mu0_below_mu2") {
    std::string s = Fmt("mu_0 = %.6g is not below mu_2 = %.6g: c1 = %.6g (dominant term ", c.theorem.mu_0,
                        k.mu_2, c.theorem.c1);
    s += c.theorem.dominant_c1_term + Fmt(") is too large for c0 = %.6g (binding ", c.theorem.c0);
    s += c.theorem.binding_condition + "); lower the dominant term or raise the binding eigenvalue.";
    out.push_back(s);
  } else if (f.name == "VT0_within_mu2") {
    out.push_back(Fmt("V_T(0) = %.6g exceeds mu_2 = %.6g: start closer to the reference.", c.V_T0, k.mu_2));
  }
  return out;
}

/// The reasons as one text, as certificate.json's `explanation` has always said them.
std::string JoinReasons(const std::vector<std::string>& reasons) {
  std::string s;
  for (const std::string& r : reasons) s += (s.empty() ? "" : " ") + r;
  return s;
}

}  // namespace

Certificate Verify(const VerifyInput& input) {
  // Theorem 1 is about the paper's plant (1)-(2), which takes (F, tau) exactly: every run of the
  // certificate uses it, whatever actuation the caller's airframe declares (docs/actuation.md).
  // The certifier's states are the 23 of that plant and DOB-DSC.
  VerifyInput ideal = input;
  ideal.airframe.actuation = model::Actuation{};
  const VerifyInput& in = ideal;
  std::vector<ValidationError> errors = in.gains.Validate("controller.gains.");
  for (const auto& e : in.options.Validate("certify.")) errors.push_back(e);
  for (const auto& e : in.simulation.Validate("simulation.")) errors.push_back(e);
  if (in.scenarios.empty()) errors.push_back({.key_path = "scenarios", .message = "no scenarios"});
  ThrowIfAny(errors);

  Certificate c;
  c.mode = in.options.mode;
  c.evidence = in.options.evidence;
  c.gains = in.gains;
  c.problem = in.problem_name;
  c.version = QUADTUNE_CERTIFY_VERSION;
  c.bounds = ComputeClassBounds(in.airframe, in.scenarios, in.options, in.simulation);
  // A declared bound must not be below what the problem's own scenarios reach (Assumption 1
  // for delta_d, delta_tau; Assumption 2 for mu_1): a false premise is refuted, not believed.
  const std::pair<const char*, const BoundValue*> declared[] = {
      {"delta_d", &c.bounds.delta_d}, {"delta_tau", &c.bounds.delta_tau},
      {"mu_1", &c.bounds.mu_1}};
  for (const auto& [name, b] : declared) {
    if (b->evidence != "declared" ||
        !(b->value < b->sampled_value * (1.0 - kDeclaredBoundRelTol))) {
      continue;
    }
    std::string where = "scenario " + b->sampled_scenario;
    if (std::string(name) != "mu_1") where += Fmt(" at t = %.6g s", b->sampled_time);
    c.violations.push_back(
        "declared " + std::string(name) + Fmt(" = %.6g is below ", b->value) +
        Fmt("%.6g, reached by ", b->sampled_value) + where +
        " (a lower bound of the supremum): the certificate's premise is false for the "
        "problem's own scenarios");
  }
  c.V_T0 = -1.0;
  for (const auto& s : in.scenarios) {
    const double v = InitialVT(in.gains, in.airframe, s);
    if (v > c.V_T0) {
      c.V_T0 = v;
      c.V_T0_scenario = s.name;
    }
    if (s.noise.enabled()) {
      c.notes.push_back("scenario " + s.name +
                        " has measurement noise, which Theorem 1 does not model; its run is "
                        "still checked");
    }
  }
  c.runs = RunScenarios(in.gains, in.airframe, in.scenarios, in.simulation, in.metrics,
                        in.threads);

  TheoremConstants base;
  base.delta_d = c.bounds.delta_d.value;
  base.delta_tau = c.bounds.delta_tau.value;
  base.zeta_ref_min = c.bounds.zeta_ref_min;
  base.e_pz0_max = c.bounds.e_p0_abs[2];
  c.mu2_tilt_ceiling = Mu2TiltCeiling(in.gains, base.zeta_ref_min, base.e_pz0_max);
  const double kfac = in.options.mode == Mode::kStrict ? 2.0 : 1.0;
  const double c1_0 = (base.delta_d * base.delta_d + base.delta_tau * base.delta_tau +
                       in.gains.eps2 * in.gains.eps2) / 2.0;
  const double c0_fixed = FixedC0(in.gains);
  c.mu0_lower_bound = c0_fixed > 0.0 ? c1_0 / (kfac * c0_fixed) : kInf;

  if (in.options.evidence == Evidence::kTrajectory) {
    c.suprema = TrajectorySuprema(c.runs);
    c.constants = base;
    SetSuprema(c.suprema, &c.constants);
    const double eps = OptimalEps(in.options.mode, in.gains, c.constants);
    c.constants.eps = std::isfinite(eps) ? eps : 1.0;
    const double mu0 = Mu0OfEps(in.options.mode, in.gains, c.constants, c.constants.eps);
    double mu_2 = std::max(c.V_T0, in.options.mu2_min);
    if (std::isfinite(mu0)) mu_2 = std::max(mu_2, mu0 * (1.0 + kMu2RelMargin));
    c.constants.mu_2 = mu_2;
    c.theorem = EvaluateTheorem(in.options.mode, in.gains, c.constants, c.V_T0);
    c.trials.push_back({mu_2, c.constants.eps, c.theorem.mu_0, c.theorem.all_hold,
                        c.theorem.FirstFailure() ? c.theorem.FirstFailure()->name : ""});
  } else {
    // Candidates: log grid over [lo, hi]; mu_2 >= V_T(0) and mu_2 > mu_0 >= mu0_lower_bound are
    // necessary, and above the tilt ceiling the suprema are unbounded.
    const double lo = std::max({in.options.mu2_min, c.V_T0,
                                std::isfinite(c.mu0_lower_bound) ? c.mu0_lower_bound : 0.0});
    const double hi = std::min(in.options.mu2_max, c.mu2_tilt_ceiling * (1.0 - 1e-9));
    std::vector<Attempt> attempts;
    auto record = [&](const Attempt& a) {
      c.trials.push_back({a.mu_2, a.constants.eps, a.theorem.mu_0, a.theorem.all_hold,
                          a.theorem.FirstFailure() ? a.theorem.FirstFailure()->name : ""});
    };
    const bool gains_ok = c0_fixed > 0.0;
    int best = -1;
    if (!(lo <= hi) || !gains_ok) {
      attempts.push_back(AttemptAt(in, c.bounds, base, std::max(lo, in.options.mu2_min), c.V_T0));
      record(attempts.back());
    } else {
      const int n = in.options.mu2_grid;
      double prev = -1.0;
      for (int i = 0; i < n; ++i) {
        const double mu_2 = n == 1 || hi == lo
                                ? lo
                                : lo * std::pow(hi / lo, static_cast<double>(i) / (n - 1));
        if (mu_2 == prev) continue;
        attempts.push_back(AttemptAt(in, c.bounds, base, mu_2, c.V_T0));
        record(attempts.back());
        if (attempts.back().theorem.all_hold) {
          best = static_cast<int>(attempts.size()) - 1;
          break;
        }
        prev = mu_2;
      }
      if (best > 0) {
        // Bisection (in log mu_2) between the last failing and the first certifying candidate.
        double fail = attempts[static_cast<std::size_t>(best) - 1].mu_2;
        for (int i = 0; i < in.options.mu2_refine; ++i) {
          const double mid = std::sqrt(fail * attempts[static_cast<std::size_t>(best)].mu_2);
          attempts.push_back(AttemptAt(in, c.bounds, base, mid, c.V_T0));
          record(attempts.back());
          if (attempts.back().theorem.all_hold) {
            best = static_cast<int>(attempts.size()) - 1;
          } else {
            fail = mid;
          }
        }
      }
    }
    if (best < 0) {
      // Nothing certifies: report the attempt that came closest (largest relative margin of
      // mu_0 < mu_2; ties: the smaller mu_2).
      best = 0;
      auto score = [](const Attempt& a) {
        return std::isfinite(a.theorem.mu_0) ? (a.mu_2 - a.theorem.mu_0) / a.mu_2 : -kInf;
      };
      for (std::size_t i = 1; i < attempts.size(); ++i) {
        if (score(attempts[i]) > score(attempts[static_cast<std::size_t>(best)])) {
          best = static_cast<int>(i);
        }
      }
    }
    const Attempt& a = attempts[static_cast<std::size_t>(best)];
    c.constants = a.constants;
    c.theorem = a.theorem;
    c.suprema = a.suprema;
    c.suprema_unbounded = a.unbounded;
    c.has_enclosure = a.has_enclosure;
    c.enclosure = a.enclosure;
    if (in.options.evidence == Evidence::kSetSampled) c.sampled_margin = kSampledSupremumMargin;
  }
  c.region = RegionOf(in.gains, in.airframe, in.scenarios, c.constants.mu_2);
  for (const std::string& o : c.region.Outside()) {
    c.notes.push_back("outside the certified region: " + o);
  }

  // Refutation: what the certificate claims about every run. With V_T' <= -k c0 V_T + c1
  // (k = 2 strict, 1 paper: (34)), V_T(t) <= Vb(t) = mu_0 + (V_T(0) - mu_0)^+ e^{-k c0 t}, and
  // d||e_p||/dt <= -gamma ||e_p|| + |e_1| <= -gamma ||e_p|| + sqrt(2 Vb(t)) (gamma = min gamma_p)
  // gives a finite-time bound b(t) on ||e_p|| that tends to b_inf = sqrt(2 mu_0')/gamma. The
  // steady window is checked against position_bound + (b(t) - b_inf)^+: the certified ultimate
  // bound plus what is left of the transient (the window of a short run need not have settled).
  c.max_V_T = 0.0;
  for (const RunRecord& r : c.runs) c.max_V_T = std::max(c.max_V_T, r.max_V_T);
  // A sampled certificate needs settled estimates: the two local-maximisation routes agree.
  if (c.theorem.all_hold && c.evidence == Evidence::kSetSampled && !c.suprema_unbounded) {
    const std::pair<const char*, const Supremum*> sups[] = {{"beta_1", &c.suprema.beta_1},
                                                           {"beta_2", &c.suprema.beta_2},
                                                           {"psi_max", &c.suprema.psi_max},
                                                           {"y_max", &c.suprema.y_max}};
    for (const auto& [name, s] : sups) {
      if (s->converged) continue;
      const double hi = std::max(s->route_samples, s->route_directions);
      const double lo = std::min(s->route_samples, s->route_directions);
      std::string why = lo > 0.0 ? Fmt("the best local maxima from the worst samples (%.6g) and "
                                       "from the steepest directions (%.6g) differ by %.3g%%",
                                       s->route_samples, s->route_directions,
                                       100.0 * (hi - lo) / hi)
                                 : std::string("no local maximisation ran on both routes");
      c.violations.push_back("set-sampled " + std::string(name) + " has not converged: " + why +
                             Fmt(" (more than %.3g%%, half the safety margin): the estimate is "
                                 "not settled; raise certify.samples, local_starts or "
                                 "local_evaluations",
                                 100.0 * kSampledAgreement));
    }
  }
  if (c.theorem.all_hold) {
    const double rate = kfac * c.theorem.c0;
    const double mu0_env = c.theorem.c1 / rate;
    const double gamma = in.gains.Gamma_p.minCoeff();
    const double b_inf = std::sqrt(2.0 * mu0_env) / gamma;
    for (const RunRecord& r : c.runs) {
      const std::string tag = r.noisy ? " [noisy run: noise is outside Theorem 1's model]" : "";
      const double bound = std::max(r.V_T0, c.constants.mu_2);
      if (r.status != "ok") {
        c.violations.push_back("scenario " + r.scenario + ": the run stopped (" + r.status + ": " +
                               r.message + ") although the certificate bounds it" + tag);
      }
      if (r.max_V_T > bound * (1.0 + kRefutationRelTol)) {
        c.violations.push_back("scenario " + r.scenario +
                               Fmt(": V_T(t = %.6g s) = %.9g exceeds max(V_T(0), mu_2) = %.9g",
                                   r.t_max_V_T, r.max_V_T, bound) + tag);
      }
      auto envelope = [&](double t) {
        return mu0_env + std::max(0.0, r.V_T0 - mu0_env) * std::exp(-rate * t);
      };
      double b = r.e_p.empty() ? 0.0 : r.e_p.front();
      double worst_v = -kInf, worst_v_t = 0.0, worst_p = -kInf, worst_p_t = 0.0, worst_p_b = 0.0;
      for (std::size_t i = 0; i < r.t.size(); ++i) {
        if (i > 0) {
          const double dt = r.t[i] - r.t[i - 1], decay = std::exp(-gamma * dt);
          const double f = std::sqrt(2.0 * std::max(envelope(r.t[i - 1]), envelope(r.t[i])));
          b = decay * b + f * (1.0 - decay) / gamma;
        }
        const double ev = r.V_T[i] - envelope(r.t[i]) * (1.0 + kRefutationRelTol);
        if (ev > worst_v) {
          worst_v = ev;
          worst_v_t = r.t[i];
        }
        if (r.t[i] >= in.metrics.t_ss) {
          const double pb = c.theorem.position_bound + std::max(0.0, b - b_inf);
          if (r.e_p[i] - pb * (1.0 + kRefutationRelTol) > worst_p) {
            worst_p = r.e_p[i] - pb * (1.0 + kRefutationRelTol);
            worst_p_t = r.t[i];
            worst_p_b = pb;
          }
        }
      }
      if (worst_v > 0.0) {
        c.violations.push_back("scenario " + r.scenario +
                               Fmt(": V_T(t = %.6g s) exceeds the envelope (34) by %.6g",
                                   worst_v_t, worst_v) + tag);
      }
      if (worst_p > 0.0) {
        c.violations.push_back(
            "scenario " + r.scenario +
            Fmt(": ||p - p_r||(t = %.6g s) exceeds the certified bound %.6g m (ultimate %.6g m "
                "+ transient) by %.6g m",
                worst_p_t, worst_p_b, c.theorem.position_bound, worst_p) + tag);
      }
    }
  }
  if (c.theorem.all_hold) {
    c.verdict = c.violations.empty() ? "certified" : "unknown";
  } else {
    c.verdict = "not_certified";
  }
  if (c.has_enclosure && !c.theorem.all_hold && !c.suprema_unbounded) {
    // Undecided when the attained (lower) ends would satisfy the conditions at this mu_2: the
    // enclosure is too loose to decide; the gap is the reason.
    TheoremConstants lower = c.constants;
    lower.beta_1 = c.enclosure.beta_1.lower;
    lower.beta_2 = c.enclosure.beta_2.lower;
    lower.psi_max = c.enclosure.psi_max.lower;
    lower.y_max = std::max(1.0, c.enclosure.y_max.lower);
    const double eps = OptimalEps(in.options.mode, in.gains, lower);
    if (std::isfinite(eps)) lower.eps = eps;
    if (EvaluateTheorem(in.options.mode, in.gains, lower, c.V_T0).all_hold) {
      c.verdict = "unknown";
      c.undecided = true;
    }
  }
  c.strength = StrengthOf(c.verdict, c.evidence, c.mode);
  c.statement = StatementOf(c);
  if (const Condition* f = c.theorem.FirstFailure()) {
    c.reasons = FailureReasons(c, *f);
    if (c.has_enclosure) {
      const EnclosureResult& e = c.enclosure;
      c.reasons.push_back(
          Fmt("Interval enclosures at mu_2 = %.6g: beta_1 in [%.6g, %.6g], ", c.constants.mu_2,
              e.beta_1.lower, e.beta_1.upper) +
          Fmt("beta_2 in [%.6g, %.6g], psi_max in [%.6g, ", e.beta_2.lower, e.beta_2.upper,
              e.psi_max.lower) +
          Fmt("%.6g], y_max in [%.6g, %.6g]", e.psi_max.upper, e.y_max.lower, e.y_max.upper) +
          Fmt(" (%.0f boxes, %.0f pruned; ", static_cast<double>(e.boxes),
              static_cast<double>(e.pruned)) +
          (e.converged ? "gaps within interval_gap)." : "budget spent before the gaps closed)."));
      if (c.undecided) {
        c.reasons.push_back("UNDECIDED: the attained (sampled) values would satisfy the conditions; "
                            "the upper ends do not. Raise certify.interval_boxes or accept the "
                            "sampled level.");
      }
    }
  } else {
    c.reasons.push_back(
        Fmt("every condition holds: mu_2 = %.6g with eps = %.6g, c0 = %.6g, c1 = %.6g, ",
            c.constants.mu_2, c.constants.eps, c.theorem.c0, c.theorem.c1) +
        Fmt("mu_0 = %.6g, position bound %.6g m", c.theorem.mu_0, c.theorem.position_bound));
    if (!c.violations.empty()) {
      c.reasons.back() += ";";
      c.reasons.push_back("BUT it is refuted or unsupported (see refutation.violations): a "
                          "declared bound below what the scenarios reach, a sampled supremum that "
                          "has not converged, or a bug in the certificate or the simulation");
    }
  }
  c.explanation = JoinReasons(c.reasons);
  return c;
}

}  // namespace quadtune::certify
