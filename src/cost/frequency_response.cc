#include "cost/frequency_response.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <numbers>

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

#include "common/errors.h"
#include "control/observer_response.h"
#include "cost/metrics.h"
#include "model/rotors.h"
#include "scenario/scenario.h"
#include "sim/closed_loop.h"
#include "sim/trace.h"

namespace quadtune::cost {

namespace {

using Complex = std::complex<double>;
constexpr double kPi = std::numbers::pi;

// How long each frequency is flown. The loop starts at rest on the hover setpoint as the
// disturbance starts, so its transient is of the order of the steady response and decays at
// least as fast as the slowest mode of the hover loop, exp(-sigma t) with sigma the smallest
// decay rate of the loop linearised at hover (HoverDecayRate). The run is
//   duration = kTransientTimeConstants / sigma  (discarded: exp(-7) = 9e-4 of the transient
//                                                is left, below 0.1% of the steady amplitude)
//            + n whole periods 2 pi / w          (fitted),
// n = max(1, ceil(kWindowTimeConstants / sigma / period)): at least one period, and at least
// one slowest time constant so that what is left of the transient averages out; rounded up to
// the step grid the loop needs, and capped at FrequencyResponseOptions::max_duration (fewer
// periods, down to one; a point that needs more is a failure). For quad_450's Section 4 gains
// sigma = 1/s (the position pole -Gamma_p), so a point costs 7 s plus max(1 s, one period):
// 207 s simulated over the default grid, about 40 ms of CPU with its Dormand-Prince at rtol 1e-5.
constexpr double kTransientTimeConstants = 7.0;
constexpr double kWindowTimeConstants = 1.0;
// Sample grid of a run: the problem's sample period, refined to at least this many samples per
// period (on the integrator's or the control loop's grid).
constexpr double kSamplesPerPeriod = 32.0;
// Fewer samples per period than this cannot be fitted reliably (Nyquist is 2).
constexpr double kMinSamplesPerPeriod = 4.0;
// Amplitude scale of a retry after a saturated run.
constexpr double kRetryAmplitudeScale = 0.1;

Complex Jw(double w) { return Complex(0.0, w); }

/// The hover setpoint at the origin, at rest, with d = [A sin wt, 0, A sin wt] and
/// tau_d = [A_tau sin wt, 0, 0].
scenario::Scenario HoverScenario(double w, double force_amplitude, double torque_amplitude) {
  scenario::Scenario s;
  s.name = "frequency_response";
  s.reference = scenario::Reference::Setpoint(Eigen::Vector3d::Zero(), 0.0);
  s.initial = model::RigidState{};
  if (force_amplitude != 0.0) {
    s.d.axes[0].terms.push_back({.amplitude = force_amplitude, .omega = w, .phase = 0.0});
    s.d.axes[2].terms.push_back({.amplitude = force_amplitude, .omega = w, .phase = 0.0});
  }
  if (torque_amplitude != 0.0) {
    s.tau_d.axes[0].terms.push_back({.amplitude = torque_amplitude, .omega = w, .phase = 0.0});
  }
  return s;
}

/// Headroom about hover of the rotors' unconstrained allocation (A2): how far the collective
/// thrust can move up or down [N], and the roll torque either way [N m], before some rotor
/// leaves [w_min^2, w_max^2]. <= 0 when hover itself is out of range.
struct HoverHeadroom {
  double thrust = 0.0;
  double roll_torque = 0.0;
};

HoverHeadroom HeadroomAt(const model::Airframe& a) {
  const model::Allocator alloc(a.Rotors());
  const model::RotorVector hover = alloc.Unconstrained(Eigen::Vector4d(a.HoverThrust(), 0, 0, 0));
  const model::RotorVector& lo = alloc.lower();
  const model::RotorVector& hi = alloc.upper();
  // Largest |k| with hover + k v and hover - k v both within the limits.
  auto reach = [&](const model::RotorVector& v) {
    double k = std::numeric_limits<double>::infinity();
    for (int i = 0; i < v.size(); ++i) {
      if (v[i] == 0.0) continue;
      const double up = (v[i] > 0.0 ? hi[i] - hover[i] : hover[i] - lo[i]) / std::abs(v[i]);
      const double down = (v[i] > 0.0 ? hover[i] - lo[i] : hi[i] - hover[i]) / std::abs(v[i]);
      k = std::min({k, up, down});
    }
    return k;
  };
  HoverHeadroom h;
  h.thrust = reach(alloc.Unconstrained(Eigen::Vector4d(1, 0, 0, 0)));
  h.roll_torque = reach(alloc.Unconstrained(Eigen::Vector4d(0, 1, 0, 0)));
  return h;
}

/// Smallest decay rate -max Re(lambda) of the closed loop linearised at the hover equilibrium
/// (central differences of ClosedLoop::Derivative in every state), or a message when the hover
/// is not asymptotically stable or the Jacobian is not finite. The continuous loop's: the
/// sampled loop's hold and command delay are left out (sigma sets how long the transient is
/// discarded; the run itself is the real loop).
struct DecayRate {
  double sigma = 0.0;  ///< [1/s], > 0 when `failure` is empty.
  std::string failure;
};

DecayRate HoverDecayRate(const sim::ClosedLoop& loop) {
  const sim::State x0 = loop.InitialState();
  const Eigen::Index n = x0.size();
  const sim::Exogenous e = loop.ExogenousAt(0.0);
  Eigen::MatrixXd A(n, n);
  sim::State xp = x0, xm = x0, fp(n), fm(n);
  for (Eigen::Index j = 0; j < n; ++j) {
    // Relative step for the rotor speeds (~1e3 rad/s); the others are ~0 at hover.
    const double h = 1e-6 * std::max(1.0, std::abs(x0[j]));
    xp[j] = x0[j] + h;
    xm[j] = x0[j] - h;
    loop.Derivative(e, xp, sim::NoiseSample{}, &fp, nullptr);
    loop.Derivative(e, xm, sim::NoiseSample{}, &fm, nullptr);
    A.col(j) = (fp - fm) / (2.0 * h);
    xp[j] = xm[j] = x0[j];
  }
  DecayRate r;
  if (!A.allFinite()) {
    r.failure = "the closed loop linearised at hover is not finite";
    return r;
  }
  const Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  if (es.info() != Eigen::Success) {
    r.failure = "the eigenvalues of the closed loop linearised at hover did not converge";
    return r;
  }
  Eigen::Index k = 0;
  const double abscissa = es.eigenvalues().real().maxCoeff(&k);
  if (!(abscissa < 0.0)) {
    r.failure = "hover is not asymptotically stable: the closed loop linearised there has the "
                "eigenvalue " + FormatNumber(abscissa) + " +- " +
                FormatNumber(std::abs(es.eigenvalues()[k].imag())) + " j 1/s";
    return r;
  }
  r.sigma = -abscissa;
  return r;
}

/// The grid a run's duration and sample period must lie on: the RK4 step (continuous RK4), the
/// control period (sampled loop), none (0: Dormand-Prince).
double TimeQuantum(const sim::SimulationOptions& o) {
  if (o.loop == sim::LoopType::kSampled) return o.control_period;
  if (o.integrator == sim::IntegratorType::kRk4) return o.step;
  return 0.0;
}

/// Integrator steps a run with RK4 takes (the continuous loop's steps; the sampled loop's
/// substeps, at most `step` each, of every control period), 0 with Dormand-Prince (adaptive:
/// known only after the run).
double FixedStepCount(const sim::SimulationOptions& o) {
  if (o.integrator != sim::IntegratorType::kRk4) return 0.0;
  if (o.loop == sim::LoopType::kSampled) {
    return std::round(o.duration / o.control_period) *
           std::max(1.0, std::ceil(o.control_period / o.step - 1e-9));
  }
  return std::round(o.duration / o.step);
}

double RoundUpTo(double t, double quantum) {
  return quantum > 0.0 ? std::ceil(t / quantum - 1e-9) * quantum : t;
}

/// Records, from `fit_from` on, the six signals the point fits.
class ChannelRecorder final : public sim::SampleObserver {
 public:
  explicit ChannelRecorder(double fit_from) : fit_from_(fit_from) {}
  void OnSample(std::int64_t /*k*/, const sim::Sample& s) override {
    if (s.t < fit_from_) return;
    t.push_back(s.t);
    e_x.push_back(s.x.p[0] - s.r.p[0]);  // e_p of (8)
    e_z.push_back(s.x.p[2] - s.r.p[2]);
    e_phi.push_back(s.x.q[0] - s.s.q_d[0]);  // q_d = atan(alphabar_1) (Remark 3)
    dtilde_x.push_back(s.d[0] - s.s.d_hat[0]);  // dtilde of (17)
    dtilde_z.push_back(s.d[2] - s.s.d_hat[2]);
    tautilde_phi.push_back(s.tau_d[0] - s.s.tau_hat[0]);  // tautilde_d of (29)
  }
  std::vector<double> t, e_x, e_z, e_phi, dtilde_x, dtilde_z, tautilde_phi;

 private:
  double fit_from_;
};

/// What a run gives: the fitted gains, or why not.
struct RunResult {
  std::string failure;
  bool out_of_steps = false;  // stopped by the step budget: a smaller amplitude will not help
  bool saturated = false;
  double rotor_usage_max = std::numeric_limits<double>::quiet_NaN();
  std::optional<double> force_x_observer, force_x_error, force_z_observer, force_z_error,
      torque_observer, torque_error;
};

RunResult RunAt(const model::Airframe& airframe, const control::Controller& controller,
                const sim::SimulationOptions& options, double w, double fit_from,
                double force_amplitude, double torque_amplitude) {
  const scenario::Scenario scenario = HoverScenario(w, force_amplitude, torque_amplitude);
  const sim::ClosedLoop loop(airframe, controller, scenario);
  MetricsAccumulator metrics(loop.plant_airframe(), MetricsOptions{});
  ChannelRecorder rec(fit_from - 1e-9 * options.duration);
  sim::ObserverList both({&metrics, &rec});
  const sim::SimulationResult sim = sim::Simulate(loop, options, &both);
  const Metrics m = metrics.Finish(sim);
  RunResult r;
  r.saturated = m.saturation_fraction > 0.0;
  r.rotor_usage_max = m.rotor_usage_max;
  if (!sim.ok()) {
    r.out_of_steps = sim.status == sim::SimulationStatus::kMaxSteps;
    r.failure = "the run stopped at t = " + FormatNumber(sim.t_end) + " s (" +
                std::string(sim::ToString(sim.status)) + "): " + sim.message;
    return r;
  }
  auto gain = [&](const std::vector<double>& y, double amplitude) -> std::optional<double> {
    if (amplitude == 0.0) return std::nullopt;
    const SinusoidFit f = FitSinusoid(rec.t, y, w);
    if (!std::isfinite(f.amplitude)) return std::nullopt;
    return f.amplitude / amplitude;
  };
  r.force_x_observer = gain(rec.dtilde_x, force_amplitude);
  r.force_x_error = gain(rec.e_x, force_amplitude);
  r.force_z_observer = gain(rec.dtilde_z, force_amplitude);
  r.force_z_error = gain(rec.e_z, force_amplitude);
  r.torque_observer = gain(rec.tautilde_phi, torque_amplitude);
  r.torque_error = gain(rec.e_phi, torque_amplitude);
  const bool any = r.force_x_observer || r.torque_observer;
  if (!any) {
    r.failure = "the steady sinusoid could not be fitted (" + std::to_string(rec.t.size()) +
                " samples in the window)";
  }
  return r;
}

/// The closed forms of a point.
void FillModels(const control::DobDscGains& g, FrequencyPoint* p) {
  const double w = p->w;
  p->force_x.model = ForceObserverResidualGain(g.K1[0], g.L1[0], w);
  p->force_x.bound = ObserverCouplingBound(g.K1[0], g.L1[0], w);
  p->force_z.model = ForceObserverResidualGain(g.K1[2], g.L1[2], w);
  p->force_z.bound = 0.0;
  p->force_z.error_model = VerticalPositionErrorGain(g.Gamma_p[2], g.K1[2], g.L1[2], w);
  p->torque_roll.model = control::TorqueObserverResidualGain(g.K3[0], g.L2[0], w);
  p->torque_roll.bound = ObserverCouplingBound(g.K3[0], g.L2[0], w);
}

std::string FirstError(const std::vector<ValidationError>& errors) {
  return errors.empty() ? std::string() : errors.front().ToString();
}

}  // namespace

double ForceObserverResidualGain(double K1, double L1, double w) {
  const Complex s = Jw(w);
  return std::abs(s * (s + K1) / (s * s + (K1 + L1) * s + (K1 * L1 + 1.0)));  // (16)-(17)
}

double VerticalPositionErrorGain(double gp3, double K13, double L13, double w) {
  const Complex s = Jw(w);
  // (8): e_13 = e_z' + gp3 e_z; e_13 = dtilde_3 / (s + K13) by (12), (15); dtilde_3 by (17).
  return std::abs(s / ((s + gp3) * (s * s + (K13 + L13) * s + (K13 * L13 + 1.0))));
}

double ObserverCouplingBound(double K, double L, double w) {
  const double inv_k = 1.0 / K;
  const double num = inv_k + 1.0 / std::abs(Jw(w) + K);
  const double den = std::max(L, std::abs(Jw(w) + L) - inv_k);
  return num / den;
}

SinusoidFit FitSinusoid(const std::vector<double>& t, const std::vector<double>& y, double w) {
  SinusoidFit f;
  if (t.size() != y.size() || t.size() < 3 || !(std::isfinite(w) && w > 0.0)) return f;
  // Normal equations of y ~ c + a sin wt + b cos wt at the samples' own times (the phase is
  // that of sin(w t) from t = 0, the disturbance's). Over whole periods the three regressors are
  // orthogonal and harmonics of w drop out; over any other window the fit is still exact for
  // a pure sinusoid with an offset.
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Eigen::Vector3d phi(1.0, std::sin(w * t[i]), std::cos(w * t[i]));
    N += phi * phi.transpose();
    rhs += phi * y[i];
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(N);
  // Degenerate regressors (a window much shorter than a period, or all samples at one phase):
  // the smallest pivot of N is tiny against the largest.
  const Eigen::Vector3d pivots = ldlt.vectorD().cwiseAbs();
  if (ldlt.info() != Eigen::Success || !(pivots.minCoeff() > 1e-10 * pivots.maxCoeff())) return f;
  const Eigen::Vector3d x = ldlt.solve(rhs);
  if (!x.allFinite()) return f;
  f.offset = x[0];
  f.amplitude = std::hypot(x[1], x[2]);
  f.phase = std::atan2(x[2], x[1]);  // a sin + b cos = A sin(wt + phase), a = A cos, b = A sin
  double ss = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double r = y[i] - (x[0] + x[1] * std::sin(w * t[i]) + x[2] * std::cos(w * t[i]));
    ss += r * r;
  }
  f.residual_rms = std::sqrt(ss / static_cast<double>(t.size()));
  return f;
}

std::vector<double> DefaultFrequencyGrid(const control::DobDscGains& g,
                                         const FrequencyResponseOptions& options, int points) {
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  auto corner = [&](double c) {
    if (!(std::isfinite(c) && c > 0.0)) return;
    lo = std::min(lo, c);
    hi = std::max(hi, c);
  };
  for (int i = 0; i < 3; ++i) {
    for (double c : {g.Gamma_p[i], g.K1[i], g.K2[i], g.K3[i], g.L1[i], g.L2[i],
                     std::sqrt(g.K1[i] * g.L1[i] + 1.0), std::sqrt(g.K3[i] * g.L2[i] + 1.0)}) {
      corner(c);
    }
  }
  if (!(lo <= hi)) lo = hi = 1.0;  // no valid gain: around 1 rad/s
  double w0 = 0.1 * lo;
  const double w1 = 10.0 * hi;
  // One period within half the cap, leaving the other half to the transient.
  if (std::isfinite(options.max_duration) && options.max_duration > 0.0) {
    w0 = std::max(w0, 2.0 * kPi / (0.5 * options.max_duration));
  }
  points = std::max(points, 2);
  std::vector<double> w(static_cast<std::size_t>(points));
  if (!(w0 < w1)) w0 = w1 / 10.0;
  const double step = std::log(w1 / w0) / (points - 1);
  for (int k = 0; k < points; ++k) w[static_cast<std::size_t>(k)] = w0 * std::exp(step * k);
  w.back() = w1;
  return w;
}

std::vector<FrequencyPoint> DisturbanceFrequencyResponse(const model::Airframe& airframe,
                                                         const control::ControllerSpec& controller,
                                                         const sim::SimulationOptions& simulation,
                                                         const std::vector<double>& w,
                                                         const FrequencyResponseOptions& options) {
  std::vector<FrequencyPoint> points(w.size());
  for (std::size_t i = 0; i < w.size(); ++i) points[i].w = w[i];
  // Failures that hold for every point: the first one found.
  std::string common;
  if (controller.type != "dob_dsc") {
    common = "the disturbance frequency response needs a dob_dsc controller, got '" +
             controller.type + "'";
  }
  for (const std::vector<ValidationError>& errors :
       {controller.dob_dsc.Validate("controller.gains."), airframe.Validate("airframe."),
        simulation.Validate("simulation.")}) {
    if (common.empty()) common = FirstError(errors);
  }
  if (common.empty() &&
      !(std::isfinite(options.force_amplitude) && options.force_amplitude >= 0.0 &&
        std::isfinite(options.torque_amplitude) && options.torque_amplitude >= 0.0)) {
    common = "expected finite disturbance amplitudes >= 0";
  }
  if (common.empty() && !(std::isfinite(options.max_duration) && options.max_duration > 0.0)) {
    common = "expected a finite max_duration > 0, got " + FormatNumber(options.max_duration);
  }
  if (common.empty() && !(options.max_steps > 0 && options.saturation_retries >= 0)) {
    common = "expected max_steps > 0 and saturation_retries >= 0";
  }
  if (controller.type == "dob_dsc") {
    for (FrequencyPoint& p : points) FillModels(controller.dob_dsc, &p);
  }
  if (!common.empty()) {
    for (FrequencyPoint& p : points) p.failure = common;
    return points;
  }

  // Amplitudes: given, or a share of the hover headroom.
  double force_amplitude = options.force_amplitude, torque_amplitude = options.torque_amplitude;
  const HoverHeadroom headroom = HeadroomAt(airframe);
  if (force_amplitude == 0.0) {
    force_amplitude = kDefaultAmplitudeShare * headroom.thrust / airframe.m;
  }
  if (torque_amplitude == 0.0) {
    torque_amplitude = kDefaultAmplitudeShare * headroom.roll_torque / airframe.J[0];
  }
  if (!(headroom.thrust > 0.0 && headroom.roll_torque > 0.0 && std::isfinite(force_amplitude) &&
        std::isfinite(torque_amplitude))) {
    for (FrequencyPoint& p : points) {
      p.failure = "the rotors cannot hold hover with thrust and roll torque to spare";
    }
    return points;
  }

  const std::unique_ptr<control::Controller> law = control::MakeController(controller, airframe);
  // The decay rate of the hover loop (independent of w: the disturbance enters additively).
  const scenario::Scenario at_rest = HoverScenario(1.0, 0.0, 0.0);
  const DecayRate decay = HoverDecayRate(sim::ClosedLoop(airframe, *law, at_rest));
  const double quantum = TimeQuantum(simulation);

  for (FrequencyPoint& p : points) {
    if (!(std::isfinite(p.w) && p.w > 0.0)) {
      p.failure = "expected a finite angular frequency > 0, got " + FormatNumber(p.w);
      continue;
    }
    if (!decay.failure.empty()) {
      p.failure = decay.failure;
      continue;
    }
    const double period = 2.0 * kPi / p.w;
    const double transient = kTransientTimeConstants / decay.sigma;
    double periods = std::max(1.0, std::ceil(kWindowTimeConstants / decay.sigma / period));
    if (transient + period > options.max_duration) {
      p.failure = "needs " + FormatNumber(transient + period) + " s (a transient of " +
                  FormatNumber(transient) + " s and one period), above max_duration " +
                  FormatNumber(options.max_duration) + " s";
      continue;
    }
    periods = std::min(periods, std::floor((options.max_duration - transient) / period));
    sim::SimulationOptions o = simulation;
    o.duration = RoundUpTo(transient + periods * period, quantum);
    // Samples are bounded like steps: an adaptive integrator's dense output samples (and
    // evaluates the law) every dt whatever its step count, and the recorder keeps the fit
    // window's samples, so a problem's very fine sample_period must not set dt alone.
    const double max_samples = static_cast<double>(options.max_steps);
    double dt = std::min(simulation.sample_period, period / kSamplesPerPeriod);
    if (quantum > 0.0) dt = quantum * std::max(1.0, std::floor(dt / quantum + 1e-9));
    if (o.duration / dt > max_samples) {
      dt = o.duration / max_samples;
      if (quantum > 0.0) dt = quantum * std::max(1.0, std::ceil(dt / quantum - 1e-9));
    }
    o.sample_period = dt;
    if (period / dt < kMinSamplesPerPeriod) {
      p.failure = "the " + FormatNumber(dt) + " s step of the loop gives fewer than " +
                  FormatNumber(kMinSamplesPerPeriod) + " samples per period";
      continue;
    }
    if (const std::string e = FirstError(o.Validate("simulation.")); !e.empty()) {
      p.failure = e;
      continue;
    }
    // Fixed-step loops: the step count is known before the run.
    const double steps = FixedStepCount(o);
    if (steps > static_cast<double>(options.max_steps)) {
      p.failure = "needs " + FormatNumber(std::ceil(steps)) + " RK4 steps of at most " +
                  FormatNumber(o.step) + " s for " + FormatNumber(o.duration) +
                  " s, above max_steps " + FormatNumber(static_cast<double>(options.max_steps));
      continue;
    }
    o.max_steps = std::min(o.max_steps, options.max_steps);
    const double fit_from = o.duration - periods * period;
    double a_f = force_amplitude, a_tau = torque_amplitude;
    RunResult r;
    for (int attempt = 0;; ++attempt) {
      r = RunAt(airframe, *law, o, p.w, fit_from, a_f, a_tau);
      if (!r.saturated || r.out_of_steps || attempt >= options.saturation_retries) break;
      a_f *= kRetryAmplitudeScale;
      a_tau *= kRetryAmplitudeScale;
    }
    p.force_amplitude = a_f;
    p.torque_amplitude = a_tau;
    p.duration = o.duration;
    p.fit_from = fit_from;
    p.saturated = r.saturated;
    p.rotor_usage_max = r.rotor_usage_max;
    p.failure = r.failure;
    if (!p.failure.empty()) continue;
    p.force_x.observer = r.force_x_observer;
    p.force_x.error = r.force_x_error;
    p.force_z.observer = r.force_z_observer;
    p.force_z.error = r.force_z_error;
    p.torque_roll.observer = r.torque_observer;
    p.torque_roll.error = r.torque_error;
  }
  return points;
}

}  // namespace quadtune::cost
