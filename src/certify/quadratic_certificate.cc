// VerifyQuadratic: the quadratic certificate of certify/quadratic.h end to end (level search,
// shells, starts, refutation by simulation), its certificate_quadratic.json and its check.
#include <algorithm>
#include <cmath>
#include <set>
#include <cstdio>
#include <limits>
#include <string>

#include "certify/interval.h"
#include "certify/json_support.h"
#include "certify/quadratic.h"
#include "certify/suprema.h"
#include "common/text.h"
#include "sim/closed_loop.h"

namespace quadtune::certify {

namespace {

using json_support::Get;
using json_support::json;
using json_support::Malformed;
using json_support::Num;
using json_support::Number;
using json_support::ordered_json;
using json_support::Same;
using json_support::Show;

using ZVec = Eigen::Matrix<double, kQuadStates, 1>;

/// Refutation tolerance on sqrt(V) and |e_p|: the runs integrate with a fixed step (RK4 at
/// the problem's step, local error ~h^5), and V is formed from error coordinates recomputed in
/// double from the state (relative error ~1e-13 times cond(N) ~ 1e-3 at most for the shipped
/// problems): 1e-6 relative plus 1e-9 absolute covers both with three orders to spare, and a
/// real breach of the invariant level is of order 1.
constexpr double kQuadRefutationRelTol = 1e-6;
constexpr double kQuadRefutationAbsTol = 1e-9;

/// z(0) is computed in double from the initial state (alpha_1, alpha_2, atan: ~1e-15 relative
/// per coordinate), so V(z(0)) = |N z(0)|^2 is raised by 1e-9 relative before it is compared
/// with the level: six orders above that rounding times cond(N) of the shipped problems.
constexpr double kStartRelMargin = 1e-9;



std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, a, b, c, d);
  return buf;
}

/// lambda sqrt(s) > 2 G, proved in interval arithmetic.
bool Decreasing(double lambda, double s, double G) {
  if (!(s > 0.0) || !std::isfinite(G)) return false;
  const Interval lhs = Interval(lambda) * sqrt(Interval(s));
  return lhs.lo > (Interval(2.0) * Interval(G)).hi;
}

/// Upper bound of the time to fall from s to next < s when lambda sqrt(next) > 2 G:
/// d sqrt(V)/dt <= -(lambda sqrt(V) - 2 G)/2 <= -(lambda sqrt(next) - 2 G)/2 on the shell.
double ShellTime(double lambda, double s, double next, double G) {
  const Interval drop = sqrt(Interval(s)) - sqrt(Interval(next));
  const Interval rate = (Interval(lambda) * sqrt(Interval(next)) - Interval(2.0) * Interval(G)) /
                        Interval(2.0);
  if (!(rate.lo > 0.0)) return kInf;
  return RoundUp(std::max(0.0, drop.hi) / rate.lo);
}

/// sqrt(s) (|M_i| + rho) for the three e_p rows, rounded up.
Eigen::Vector3d EpBound(const QuadraticLyapunov& q, double s) {
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    Interval row(0.0);
    for (Eigen::Index j = 0; j < q.M.cols(); ++j) row = row + Square(Interval(q.M(i, j)));
    b[i] = (sqrt(Interval(s)) * (sqrt(row) + Interval(q.rho))).hi;
  }
  return b;
}

/// V(z) = |N z|^2, rounded up.
double VUpper(const Eigen::MatrixXd& N, const ZVec& z) {
  Interval v(0.0);
  for (Eigen::Index i = 0; i < N.rows(); ++i) {
    Interval y(0.0);
    for (Eigen::Index j = 0; j < N.cols(); ++j) y = y + Interval(N(i, j)) * Interval(z[j]);
    v = v + Square(y);
  }
  return v.hi;
}

double StartV(const Eigen::MatrixXd& N, const ZVec& z0) {
  return (Interval(VUpper(N, z0)) * Interval(1.0 + kStartRelMargin)).hi;
}

std::string Statement(const QuadraticCertificate& c) {
  if (c.verdict != "certified") return "";
  return Fmt("Proved (quadratic certificate, the paper's plant): every solution of the DOB-DSC "
             "loop with V(z(0)) = |N z(0)|^2 <= c = %.6g, for every reference and disturbance "
             "whose values and rates stay in the recorded box, stays in {V <= c} "
             "(|e_p,i| <= %.6g, %.6g, %.6g m) ",
             c.level, c.e_p_bound[0], c.e_p_bound[1], c.e_p_bound[2]) +
         Fmt("and enters {V <= %.6g} within %.6g s, where |e_p,i| <= %.6g, ", c.ultimate_level,
             c.time_to_ultimate, c.e_p_ultimate_bound[0]) +
         Fmt("%.6g, %.6g m.", c.e_p_ultimate_bound[1], c.e_p_ultimate_bound[2]);
}

}  // namespace

QuadraticCertificate VerifyQuadratic(const VerifyInput& input, const QuadraticOptions& options) {
  // Like Theorem 1, the quadratic certificate is about the paper's plant (1)-(2).
  VerifyInput in = input;
  in.airframe.actuation = model::Actuation{};
  std::vector<ValidationError> errors = in.gains.Validate("controller.gains.");
  for (const auto& e : options.Validate("quadratic.")) errors.push_back(e);
  for (const auto& e : in.simulation.Validate("simulation.")) errors.push_back(e);
  if (in.scenarios.empty()) errors.push_back({.key_path = "scenarios", .message = "no scenarios"});
  ThrowIfAny(errors);

  QuadraticCertificate c;
  c.problem = in.problem_name;
  c.version = QUADTUNE_CERTIFY_VERSION;
  c.gains = in.gains;
  c.options = options;
  // The exogenous box: the hull of every scenario's values and rates (formula ranges).
  const CertifiedRegion region = RegionOf(in.gains, in.airframe, in.scenarios, 1.0);
  c.box.values = region.exo;
  c.box.rates = DisturbanceRateRanges(in.scenarios);
  for (const ScenarioSpan& s : region.scenarios) {
    if (s.mass_scale != 1.0 || s.other_plant_scales) {
      c.uncovered.push_back("scenario " + s.name +
                            " flies a plant other than the controller's model (mass, inertia or "
                            "rotor scales): the certificate is about the paper's plant");
    }
  }
  for (const auto& s : in.scenarios) {
    if (s.noise.enabled()) {
      c.notes.push_back("scenario " + s.name +
                        " has measurement noise, which the certificate does not model; its run "
                        "is still checked");
    }
  }
  // Initial error states.
  std::vector<ZVec> starts;
  for (const auto& s : in.scenarios) {
    const control::DobDscController controller(in.gains, in.airframe);
    const sim::ClosedLoop loop(in.airframe, controller, s);
    starts.push_back(ErrorStateOf(in.gains, in.airframe, loop.InitialState(),
                                  s.reference.Sample(0.0), s.d.Value(0.0), s.tau_d.Value(0.0)));
  }
  bool finite_box = true;
  for (const auto& r : c.box.rates) finite_box = finite_box && std::isfinite(r.lo) && std::isfinite(r.hi);
  std::array<double, kExoDims> w_c{};
  std::array<double, kRateDims> r_c{};
  for (int i = 0; i < kExoDims; ++i) {
    const ValueRange& v = c.box.values[static_cast<std::size_t>(i)];
    w_c[static_cast<std::size_t>(i)] = v.lo + (v.hi - v.lo) / 2.0;
  }
  for (int i = 0; i < kRateDims; ++i) {
    const ValueRange& v = c.box.rates[static_cast<std::size_t>(i)];
    r_c[static_cast<std::size_t>(i)] = finite_box ? v.lo + (v.hi - v.lo) / 2.0 : 0.0;
  }
  const Eigen::MatrixXd A = LinearisedErrorDynamics(in.gains, in.airframe, w_c, r_c);
  c.lyap.A = A;
  bool proved_linear = false;
  if (!finite_box) {
    c.explanation = "A disturbance jumps (a step with rise_time 0): its rate is unbounded, and "
                    "the certificate needs d' and tau_d' in a bounded box. Give the step a rise "
                    "time.";
  } else if (!A.allFinite()) {
    c.explanation = "The linearisation at zero error is not finite (zeta = 0 at the centre of "
                    "the exogenous box: the reference asks for free fall).";
  } else {
    int evaluations = 0;
    c.lyap = options.search_evaluations > 0
                 ? SearchLyapunov(in.gains, in.airframe, A, c.box,
                                  options.require_starts ? starts : std::vector<ZVec>{}, options,
                                  &evaluations)
                 : BuildLyapunov(A, -options.decay_fraction * [&] {
                     QuadraticLyapunov probe = BuildLyapunov(A, 0.0);
                     return probe.spectral_abscissa;
                   }());
    c.search_evaluations = evaluations;
    if (!(c.lyap.spectral_abscissa < 0.0)) {
      c.explanation = Fmt("The linearisation at zero error is not Hurwitz (max Re eig A = %.6g "
                          "1/s): no quadratic Lyapunov function exists for it.",
                          c.lyap.spectral_abscissa);
    } else if (!(c.lyap.lambda > 0.0) || !std::isfinite(c.lyap.rho)) {
      c.explanation = "The decay of V on the linearisation could not be proved (verified "
                      "eigenvalue bound failed): the Lyapunov equation is too ill-conditioned.";
    } else {
      proved_linear = true;
    }
  }
  c.best_ratio = kInf;
  double V0_max = 0.0;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const double v = proved_linear ? StartV(c.lyap.N, starts[k]) : kInf;
    c.starts.emplace_back(in.scenarios[k].name, v);
    c.start_states.push_back(starts[k]);
    V0_max = std::max(V0_max, v);
  }
  const double lambda = c.lyap.lambda;
  auto G_of = [&](double s) {
    const RemainderBound b = BoundRemainder(in.gains, in.airframe, c.lyap, c.box, s,
                                            options.max_boxes,
                                            proved_linear ? lambda * std::sqrt(s) / 2.0 / options.kappa : 0.0);
    c.boxes += b.boxes;
    return b.G;
  };
  if (proved_linear) {
    // The largest invariant level on the grid (from the top), then log bisection upward.
    const int n = options.level_grid;
    const double lo = std::max(options.level_min, options.require_starts ? V0_max : 0.0);
    double pass = -1.0, pass_G = kInf, fail = -1.0, best_ratio = kInf, best_ratio_level = 0.0;
    for (int k = n - 1; k >= 0 && lo <= options.level_max; --k) {
      const double s = lo * std::pow(options.level_max / lo, static_cast<double>(k) / (n - 1));
      const double G = G_of(s);
      const double ratio = 2.0 * G / (lambda * std::sqrt(s));
      if (ratio < best_ratio) {
        best_ratio = ratio;
        best_ratio_level = s;
      }
      if (Decreasing(lambda, s, G)) {
        pass = s;
        pass_G = G;
        break;
      }
      fail = s;
    }
    if (pass > 0.0 && fail > 0.0) {
      for (int i = 0; i < options.level_refine; ++i) {
        const double mid = std::sqrt(pass * fail);
        const double G = G_of(mid);
        if (Decreasing(lambda, mid, G)) {
          pass = mid;
          pass_G = G;
        } else {
          fail = mid;
        }
      }
    }
    c.best_ratio = pass > 0.0 ? 2.0 * pass_G / (lambda * std::sqrt(pass)) : best_ratio;
    if (pass > 0.0) {
      c.level = pass;
      c.G_level = pass_G;
      double s = pass, G = pass_G, prev_ratio = kInf;
      for (int j = 0; j < options.max_shells; ++j) {
        // sqrt(next) = (2 G / lambda) min(kappa, (1/ratio + 1)/2): a kappa margin where it
        // fits, else halfway between sqrt(s) and the level where V' may be 0.
        const double ratio = 2.0 * G / (lambda * std::sqrt(s));
        const double f = std::min(options.kappa, (1.0 / ratio + 1.0) / 2.0);
        const double next = std::max(std::pow(f * 2.0 * G / lambda, 2.0), s * 1e-6);
        if (!(next < s) || !Decreasing(lambda, next, G)) break;
        // Past the bottom of ratio(s) with less than 1% progress: the forcing floor is reached.
        if (ratio > prev_ratio && next > s * 0.99) break;
        const double t = ShellTime(lambda, s, next, G);
        if (!std::isfinite(t)) break;
        c.shells.push_back({s, G, next, t});
        c.time_to_ultimate = RoundUp(c.time_to_ultimate + t);
        prev_ratio = ratio;
        s = next;
        G = G_of(s);
      }
      c.ultimate_level = s;
      c.e_p_bound = EpBound(c.lyap, c.level);
      c.e_p_ultimate_bound = EpBound(c.lyap, c.ultimate_level);
    } else {
      if (std::isfinite(best_ratio)) {
        c.explanation =
            (options.require_starts ? Fmt("No level c >= V(z(0)) = %.6g is proved invariant: ", V0_max)
                                    : std::string("No level c is proved invariant: ")) +
            Fmt("lambda sqrt(c) > 2 G(c) fails at every level tried in [%.3g, %.3g]; ", lo,
                options.level_max) +
            Fmt("closest at c = %.6g, where 2 G(c) / (lambda sqrt(c)) = %.6g (lambda = %.6g "
                "1/s). ",
                best_ratio_level, best_ratio, lambda) +
            "G is the remainder of the linearisation plus the forcing of the reference and "
            "disturbance rates; smaller disturbance rates, a smaller initial error or faster "
            "slowest modes (K, L, Gamma_p) lower it.";
      } else if (options.require_starts && lo > options.level_max) {
        c.explanation = Fmt("A scenario starts at V(z(0)) = %.6g, above the largest level tried "
                            "(%.3g): the start is too far from the reference for this proof. "
                            "Start closer, or see --any-start.",
                            V0_max, options.level_max);
      } else {
        c.explanation =
            Fmt("No level c >= %.6g is proved invariant: the remainder is unbounded "
                "on every level tried in [%.3g, %.3g] (zeta, the thrust per unit mass, may "
                "reach 0 on the level set, so the desired tilt is undefined). The start is too "
                "far from the reference for a local proof: start closer, or see --any-start.",
                lo, lo, options.level_max);
      }
    }
  }
  for (std::size_t k = 0; k < c.starts.size() && c.level > 0.0; ++k) {
    if (!(c.starts[k].second <= c.level)) {
      const std::string what = "scenario " + c.starts[k].first +
                               Fmt(": V(z(0)) = %.6g above c = %.6g", c.starts[k].second, c.level);
      if (options.require_starts) {
        c.uncovered.push_back(what);
      } else {
        c.notes.push_back(what + " (require_starts off: its run is not checked against the claim)");
      }
    }
  }

  // Refutation: every run against what the certificate claims.
  for (const auto& s : in.scenarios) {
    QuadraticRun run;
    run.scenario = s.name;
    run.tail_max_V = -1.0;
    run.tail_max_e_p = -1.0;
    const sim::SimulationResult res = VisitRunStates(
        in.gains, in.airframe, s, in.simulation,
        [&](const sim::Sample& smp, const LoopState& x) {
          const ZVec z = ErrorStateOf(in.gains, in.airframe, x, smp.r, smp.d, smp.tau_d);
          const double V = proved_linear ? (c.lyap.N * z).squaredNorm() : 0.0;
          const double ep = z.head<3>().cwiseAbs().maxCoeff();
          if (!std::isfinite(V) || !z.allFinite()) run.non_finite = true;
          if (run.samples == 0) run.V0 = V;
          run.max_V = std::max(run.max_V, V);
          run.max_e_p = std::max(run.max_e_p, ep);
          run.max_e_p_axis = run.max_e_p_axis.cwiseMax(z.head<3>().cwiseAbs());
          if (c.level > 0.0 && smp.t >= c.time_to_ultimate) {
            run.tail_max_V = std::max(run.tail_max_V, V);
            run.tail_max_e_p = std::max(run.tail_max_e_p, ep);
            run.tail_e_p_axis = run.tail_e_p_axis.cwiseMax(z.head<3>().cwiseAbs());
          }
          ++run.samples;
        });
    run.status = std::string(sim::ToString(res.status));
    run.ok = res.ok();
    run.start_inside = c.level > 0.0 && c.starts[c.runs.size()].second <= c.level;
    run.message = res.message;
    c.runs.push_back(run);
  }
  const bool claimed = c.level > 0.0 && c.uncovered.empty();
  if (claimed) {
    auto above = [](double value, double bound) {
      return std::sqrt(value) > std::sqrt(bound) * (1.0 + kQuadRefutationRelTol) + kQuadRefutationAbsTol;
    };
    for (const QuadraticRun& r : c.runs) {
      if (!r.start_inside) continue;
      if (r.non_finite) {
        c.violations.push_back("scenario " + r.scenario +
                               ": the error state or V is not finite at some sample of the run");
      }
      if (!r.ok) {
        c.violations.push_back("scenario " + r.scenario + ": the run ended with " + r.status +
                               " (" + r.message + ") inside the certified region");
      }
      if (above(r.max_V, c.level)) {
        c.violations.push_back("scenario " + r.scenario +
                               Fmt(": V reached %.9g above the invariant level %.9g", r.max_V, c.level));
      }
      auto beyond = [](double value, double bound) {
        return value > bound * (1.0 + kQuadRefutationRelTol) + kQuadRefutationAbsTol;
      };
      for (int i = 0; i < 3; ++i) {
        if (beyond(r.max_e_p_axis[i], c.e_p_bound[i])) {
          c.violations.push_back("scenario " + r.scenario +
                                 Fmt(": |e_p| on axis %.0f reached %.9g m above the proved %.9g m", i,
                                     r.max_e_p_axis[i], c.e_p_bound[i]));
        }
        if (r.tail_max_e_p >= 0.0 && beyond(r.tail_e_p_axis[i], c.e_p_ultimate_bound[i])) {
          c.violations.push_back("scenario " + r.scenario +
                                 Fmt(": after the proved time, |e_p| on axis %.0f reached %.9g m "
                                     "above the proved %.9g m", i, r.tail_e_p_axis[i],
                                     c.e_p_ultimate_bound[i]));
        }
      }
      if (r.tail_max_V >= 0.0 && above(r.tail_max_V, c.ultimate_level)) {
        c.violations.push_back("scenario " + r.scenario +
                               Fmt(": after %.6g s V reached %.9g above the ultimate level %.9g",
                                   c.time_to_ultimate, r.tail_max_V, c.ultimate_level));
      }
    }
  }
  if (claimed && c.violations.empty()) {
    c.verdict = "certified";
    c.strength = "proved";
  } else if (claimed) {
    c.verdict = "unknown";
    c.explanation = "The proof's conclusion is contradicted by a simulated run (see violations): "
                    "a defect of quadtune, to be reported.";
  } else if (c.level > 0.0) {
    c.explanation = "A level is proved invariant, but the problem's scenarios are not all in "
                    "the claim (see uncovered).";
  }
  c.statement = Statement(c);
  return c;
}

double QuadraticMargin(const QuadraticCertificate& c) {
  const QuadraticLyapunov& q = c.lyap;
  // Certified: in [0, kQuadRatioCap] (a ratio of 0, G = 0, is the cap, not +inf).
  if (c.verdict == "certified") return std::clamp(-std::log(c.best_ratio), 0.0, kQuadRatioCap);
  // Not certified: strictly negative, graded by the first hypothesis that fails.
  constexpr double kStrict = 1e-9;  // below 0 though a level passed (uncovered, violations)
  bool finite_box = true;
  for (const auto& r : c.box.rates) finite_box = finite_box && std::isfinite(r.lo) && std::isfinite(r.hi);
  if (!finite_box || q.A.size() == 0 || !q.A.allFinite() || q.N.size() == 0 ||
      !std::isfinite(q.spectral_abscissa)) {
    return -kQuadRatioCap - 2000.0;
  }
  if (!(q.spectral_abscissa < 0.0)) {
    return -kQuadRatioCap - 30.0 - std::min(q.spectral_abscissa, 1e3);
  }
  if (!(q.lambda > 0.0) || !std::isfinite(q.rho)) return -kQuadRatioCap - 20.0;
  // A start above every level of the grid: no level was tried; graded by how far above.
  double V0_max = 0.0;
  for (const auto& s : c.starts) V0_max = std::max(V0_max, s.second);
  if (c.options.require_starts && V0_max > c.options.level_max) {
    return -kQuadRatioCap - 5.0 - std::min(std::log(V0_max / c.options.level_max), 4.0);
  }
  if (!std::isfinite(c.best_ratio)) return -kQuadRatioCap - 10.0;
  return std::min(-kStrict, std::max(-std::log(c.best_ratio), -kQuadRatioCap));
}

std::string QuadraticCertificateJson(const QuadraticCertificate& c) {
  ordered_json j;
  j["theorem"] = "quadratic";
  j["verdict"] = c.verdict;
  j["strength"] = c.strength;
  j["statement"] = c.statement;
  j["explanation"] = c.explanation;
  j["problem"] = c.problem;
  j["version"] = c.version;
  j["gains"] = json_support::GainsJson(c.gains);
  ordered_json o;
  o["decay_fraction"] = c.options.decay_fraction;
  o["level_min"] = c.options.level_min;
  o["level_max"] = c.options.level_max;
  o["level_grid"] = c.options.level_grid;
  o["level_refine"] = c.options.level_refine;
  o["kappa"] = c.options.kappa;
  o["max_shells"] = c.options.max_shells;
  o["max_boxes"] = c.options.max_boxes;
  o["search_evaluations"] = c.options.search_evaluations;
  o["search_per_state"] = c.options.search_per_state;
  o["require_starts"] = c.options.require_starts;
  j["options"] = o;
  auto matrix = [](const Eigen::MatrixXd& m) {
    ordered_json a = ordered_json::array();
    for (Eigen::Index i = 0; i < m.rows(); ++i) {
      ordered_json row = ordered_json::array();
      for (Eigen::Index k = 0; k < m.cols(); ++k) row.push_back(Num(m(i, k)));
      a.push_back(row);
    }
    return a;
  };
  ordered_json l;
  l["states"] = {"e_p_x", "e_p_y", "e_p_z", "e_11", "e_12", "e_13", "e_21", "e_22", "e_23",
                 "e_31", "e_32", "e_33", "w_11", "w_12", "w_21", "w_22", "w_23",
                 "dtilde_x", "dtilde_y", "dtilde_z", "tautilde_x", "tautilde_y", "tautilde_z"};
  l["alpha"] = Num(c.lyap.alpha);
  l["spectral_abscissa"] = Num(c.lyap.spectral_abscissa);
  l["residual"] = Num(c.lyap.residual);
  l["rho"] = Num(c.lyap.rho);
  l["lambda"] = Num(c.lyap.lambda);
  l["search_evaluations"] = c.search_evaluations;
  l["A"] = matrix(c.lyap.A);
  l["N"] = matrix(c.lyap.N);
  l["M"] = matrix(c.lyap.M);
  j["lyapunov"] = l;
  ordered_json box;
  const auto& names = ExoNames();
  for (int i = 0; i < kExoDims; ++i) {
    const ValueRange& v = c.box.values[static_cast<std::size_t>(i)];
    box[names[static_cast<std::size_t>(i)]] = {Num(v.lo), Num(v.hi)};
  }
  const char* rate_names[kRateDims] = {"d_dot_x", "d_dot_y", "d_dot_z",
                                       "tau_d_dot_x", "tau_d_dot_y", "tau_d_dot_z"};
  for (int i = 0; i < kRateDims; ++i) {
    const ValueRange& v = c.box.rates[static_cast<std::size_t>(i)];
    box[rate_names[i]] = {Num(v.lo), Num(v.hi)};
  }
  j["exogenous_box"] = box;
  j["level"] = Num(c.level);
  j["G_level"] = Num(c.G_level);
  ordered_json shells = ordered_json::array();
  for (const ShellStep& s : c.shells) {
    ordered_json e;
    e["level"] = Num(s.level);
    e["G"] = Num(s.G);
    e["next"] = Num(s.next);
    e["time"] = Num(s.time);
    shells.push_back(e);
  }
  j["shells"] = shells;
  j["ultimate_level"] = Num(c.ultimate_level);
  j["time_to_ultimate"] = Num(c.time_to_ultimate);
  j["e_p_bound"] = json_support::Vec(c.e_p_bound);
  j["e_p_ultimate_bound"] = json_support::Vec(c.e_p_ultimate_bound);
  ordered_json starts = ordered_json::array();
  for (std::size_t k = 0; k < c.starts.size(); ++k) {
    ordered_json z0 = ordered_json::array();
    for (int i = 0; i < kQuadStates; ++i) z0.push_back(Num(c.start_states[k][i]));
    starts.push_back({{"scenario", c.starts[k].first}, {"V0", Num(c.starts[k].second)}, {"z0", z0}});
  }
  j["starts"] = starts;
  ordered_json runs = ordered_json::array();
  for (const QuadraticRun& r : c.runs) {
    ordered_json e;
    e["scenario"] = r.scenario;
    e["status"] = r.status;
    e["start_inside"] = r.start_inside;
    e["V0"] = Num(r.V0);
    e["max_V"] = Num(r.max_V);
    e["tail_max_V"] = r.tail_max_V >= 0.0 ? Num(r.tail_max_V) : ordered_json(nullptr);
    e["max_e_p"] = Num(r.max_e_p);
    e["max_e_p_axis"] = json_support::Vec(r.max_e_p_axis);
    e["tail_e_p_axis"] =
        r.tail_max_e_p >= 0.0 ? json_support::Vec(r.tail_e_p_axis) : ordered_json(nullptr);
    e["tail_max_e_p"] = r.tail_max_e_p >= 0.0 ? Num(r.tail_max_e_p) : ordered_json(nullptr);
    e["samples"] = r.samples;
    runs.push_back(e);
  }
  j["refutation"] = {{"runs", runs}, {"violations", c.violations}};
  j["uncovered"] = c.uncovered;
  j["notes"] = c.notes;
  j["boxes"] = c.boxes;
  return j.dump(2) + "\n";
}

std::string QuadraticSummary(const QuadraticCertificate& c) {
  std::string s = "quadratic certificate: " + c.verdict;
  if (c.verdict == "certified") s += " (proved)";
  s += Fmt("\n  lambda = %.6g 1/s (decay of V on the linearisation, proved), rho = %.3g\n",
           c.lyap.lambda, c.lyap.rho);
  if (c.level > 0.0) {
    s += Fmt("  invariant level c = %.6g (G(c) = %.6g); |e_p| <= [%.4g, ", c.level, c.G_level,
             c.e_p_bound[0]) +
         Fmt("%.4g, %.4g] m on it\n", c.e_p_bound[1], c.e_p_bound[2]);
    s += Fmt("  ultimate level %.6g after %.6g s through %.0f shells; ", c.ultimate_level,
             c.time_to_ultimate, static_cast<double>(c.shells.size())) +
         Fmt("|e_p| <= [%.4g, %.4g, %.4g] m there\n", c.e_p_ultimate_bound[0],
             c.e_p_ultimate_bound[1], c.e_p_ultimate_bound[2]);
  }
  for (const auto& [name, v] : c.starts) s += "  start " + name + Fmt(": V(z(0)) = %.6g\n", v);
  for (const QuadraticRun& r : c.runs) {
    s += "  run " + r.scenario + " (" + r.status + ")" +
         Fmt(": max V %.6g, max |e_p|_inf %.6g m", r.max_V, r.max_e_p);
    if (r.tail_max_e_p >= 0.0) s += Fmt(", after the proved time %.6g m", r.tail_max_e_p);
    s += "\n";
  }
  if (!c.explanation.empty()) s += "  " + c.explanation + "\n";
  for (const std::string& u : c.uncovered) s += "  not covered: " + u + "\n";
  for (const std::string& v : c.violations) s += "  !!! VIOLATION: " + v + "\n";
  // No line wider than the terminal's 100 columns: each long one continues, indented, below.
  return WrapLines(s);
}

namespace {
/// Every key path QuadraticCertificateJson can write (one element in each list, the tail
/// numbers both present and null), generated from the writer.
const std::set<std::string>& QuadraticKeyPaths() {
  static const std::set<std::string> paths = [] {
    std::set<std::string> out;
    for (const double tail : {-1.0, 1.0}) {
      QuadraticCertificate c;
      c.shells.push_back({});
      c.starts.emplace_back("", 0.0);
      c.start_states.push_back(ZVec::Zero());
      QuadraticRun run;
      run.tail_max_V = run.tail_max_e_p = tail;
      c.runs.push_back(run);
      c.uncovered.push_back("");
      c.violations.push_back("");
      c.notes.push_back("");
      json_support::KeyPaths(json::parse(QuadraticCertificateJson(c)), "", &out);
    }
    return out;
  }();
  return paths;
}
}  // namespace

CheckResult CheckQuadraticCertificateJson(const std::string& text) {
  const json j = json_support::ParseCertificate(text);
  const json& theorem = Get(j, "", "theorem");
  if (!theorem.is_string() || theorem.get<std::string>() != "quadratic") {
    Malformed("theorem", "expected \"quadratic\"");
  }
  const json& verdict_j = Get(j, "", "verdict");
  if (!verdict_j.is_string()) Malformed("verdict", "expected a string");
  (void)json_support::GainsFrom(Get(j, "", "gains"));
  CheckResult r;
  for (const std::string& k : json_support::UnknownKeys(j, QuadraticKeyPaths())) {
    r.mismatches.push_back(k + ": unknown key (not one that quadtune verify writes)");
  }
  const double nan = std::nan("");
  const json& l = Get(j, "", "lyapunov");
  auto matrix = [&](const char* key) {
    const json& m = Get(l, "lyapunov.", key);
    const std::string k = std::string("lyapunov.") + key;
    if (!m.is_array() || m.size() != static_cast<std::size_t>(kQuadStates)) {
      Malformed(k, "expected 23 rows");
    }
    Eigen::MatrixXd out(kQuadStates, kQuadStates);
    for (int i = 0; i < kQuadStates; ++i) {
      const json& row = m[static_cast<std::size_t>(i)];
      if (!row.is_array() || row.size() != static_cast<std::size_t>(kQuadStates)) {
        Malformed(k, "expected 23 numbers per row");
      }
      for (int c = 0; c < kQuadStates; ++c) {
        out(i, c) = Number(row[static_cast<std::size_t>(c)], k, nan);
        if (!std::isfinite(out(i, c))) Malformed(k, "expected finite numbers");
      }
    }
    return out;
  };
  QuadraticLyapunov q;
  q.A = matrix("A");
  q.N = matrix("N");
  q.M = matrix("M");
  const double rho_rec = Number(Get(l, "lyapunov.", "rho"), "lyapunov.rho", kInf);
  const double lambda_rec = Number(Get(l, "lyapunov.", "lambda"), "lyapunov.lambda", nan);
  auto mismatch = [&](const std::string& key, double recorded, double recomputed) {
    r.mismatches.push_back(key + ": recorded " + Show(recorded) + ", recomputed " + Show(recomputed));
  };
  ProveLinearPart(&q);
  if (!Same(rho_rec, q.rho)) mismatch("lyapunov.rho", rho_rec, q.rho);
  if (!Same(lambda_rec, q.lambda)) mismatch("lyapunov.lambda", lambda_rec, q.lambda);
  const double lambda = q.lambda;
  const double level = Number(Get(j, "", "level"), "level", nan);
  const double G_level = Number(Get(j, "", "G_level"), "G_level", nan);
  const double ultimate = Number(Get(j, "", "ultimate_level"), "ultimate_level", nan);
  const double time = Number(Get(j, "", "time_to_ultimate"), "time_to_ultimate", nan);
  const json& o = Get(j, "", "options");
  const double kappa = Number(Get(o, "options.", "kappa"), "options.kappa", nan);
  if (!(kappa > 1.0)) Malformed("options.kappa", "expected a number > 1");
  bool holds = level > 0.0 && Decreasing(lambda, level, G_level);
  if (level > 0.0 && !Decreasing(lambda, level, G_level)) {
    r.mismatches.push_back("level: lambda sqrt(c) > 2 G(c) does not hold for the recorded c and G(c)");
  }
  // One-sided where the recorded number is a bound: it may not be tighter than what the
  // recorded evidence proves (JSON round-trips doubles exactly, so no tolerance is needed).
  auto below = [&](const std::string& key, double recorded, double recomputed) {
    if (!(recorded >= recomputed)) mismatch(key + " (tighter than proved)", recorded, recomputed);
  };
  const json& shells = Get(j, "", "shells");
  if (!shells.is_array()) Malformed("shells", "expected a list");
  double s = level, t_sum = 0.0;
  for (std::size_t k = 0; k < shells.size(); ++k) {
    const std::string key = "shells[" + std::to_string(k) + "]";
    const json& e = shells[k];
    const double sl = Number(Get(e, key + ".", "level"), key + ".level", nan);
    const double G = Number(Get(e, key + ".", "G"), key + ".G", nan);
    const double next = Number(Get(e, key + ".", "next"), key + ".next", nan);
    const double t = Number(Get(e, key + ".", "time"), key + ".time", nan);
    // The shell must start at or above the level the previous one delivers into (its G is
    // over {V <= sl}, which then holds every state there).
    below(key + ".level", sl, s);
    if (k == 0) below(key + ".G", G, G_level);
    if (!(next < sl) || !Decreasing(lambda, next, G)) {
      r.mismatches.push_back(key + ": lambda sqrt(next) > 2 G does not hold (or next >= level)");
      holds = false;
    }
    const double t_re = ShellTime(lambda, sl, next, G);
    below(key + ".time", t, t_re);
    t_sum = RoundUp(t_sum + t_re);
    s = next;
  }
  QuadraticCertificate re;  // what the statement is made of, recomputed
  if (level > 0.0) {
    below("ultimate_level", ultimate, s);
    below("time_to_ultimate", time, t_sum);
    q.rho = std::isfinite(q.rho) ? q.rho : kInf;
    const Eigen::Vector3d b = EpBound(q, level), bu = EpBound(q, ultimate);
    const Eigen::Vector3d rec = json_support::Vector<3>(Get(j, "", "e_p_bound"), "e_p_bound");
    const Eigen::Vector3d recu =
        json_support::Vector<3>(Get(j, "", "e_p_ultimate_bound"), "e_p_ultimate_bound");
    for (int i = 0; i < 3; ++i) {
      below("e_p_bound[" + std::to_string(i) + "]", rec[i], b[i]);
      below("e_p_ultimate_bound[" + std::to_string(i) + "]", recu[i], bu[i]);
    }
    re.level = level;
    re.ultimate_level = ultimate;
    re.time_to_ultimate = time;
    re.e_p_bound = rec;
    re.e_p_ultimate_bound = recu;
  }
  const json& starts = Get(j, "", "starts");
  if (!starts.is_array()) Malformed("starts", "expected a list");
  bool inside = true;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::string key = "starts[" + std::to_string(k) + "]";
    const double V0 = Number(Get(starts[k], key + ".", "V0"), key + ".V0", kInf);
    const json& z0j = Get(starts[k], key + ".", "z0");
    if (!z0j.is_array() || z0j.size() != static_cast<std::size_t>(kQuadStates)) {
      Malformed(key + ".z0", "expected 23 numbers");
    }
    ZVec z0;
    for (int i = 0; i < kQuadStates; ++i) {
      z0[i] = Number(z0j[static_cast<std::size_t>(i)], key + ".z0", nan);
    }
    const double V0_re = z0.allFinite() ? StartV(q.N, z0) : kInf;
    below(key + ".V0", V0, V0_re);
    inside = inside && V0 <= level && V0_re <= level;
  }
  const json& uncovered = Get(j, "", "uncovered");
  const json& refutation = Get(j, "", "refutation");
  const json& violations = Get(refutation, "refutation.", "violations");
  if (!uncovered.is_array()) Malformed("uncovered", "expected a list");
  if (!violations.is_array()) Malformed("refutation.violations", "expected a list");
  const json& require = Get(o, "options.", "require_starts");
  if (!require.is_boolean()) Malformed("options.require_starts", "expected true or false");
  const bool claimed = holds && lambda > 0.0 && std::isfinite(q.rho) &&
                       (inside || !require.get<bool>()) && uncovered.empty();
  r.verdict = !claimed ? "not_certified" : violations.empty() ? "certified" : "unknown";
  if (r.verdict != verdict_j.get<std::string>()) {
    r.mismatches.push_back("verdict: recorded " + verdict_j.get<std::string>() + ", recomputed " +
                           r.verdict);
  }
  // The statement a reader sees is the one the checked numbers make.
  re.verdict = r.verdict;
  const json& statement = Get(j, "", "statement");
  if (!statement.is_string()) Malformed("statement", "expected a string");
  if (statement.get<std::string>() != Statement(re)) {
    r.mismatches.push_back("statement: not the text of the recorded numbers (expected \"" +
                           Statement(re) + "\")");
  }
  r.consistent = r.mismatches.empty();
  return r;
}

}  // namespace quadtune::certify
