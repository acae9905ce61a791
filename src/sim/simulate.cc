#include "sim/simulate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "common/trig.h"

namespace quadtune::sim {

std::string_view ToString(LoopType loop) {
  return loop == LoopType::kContinuous ? "continuous" : "sampled";
}

std::string_view ToString(IntegratorType integrator) {
  return integrator == IntegratorType::kRk4 ? "rk4" : "dopri5";
}

std::string_view ToString(SimulationStatus status) {
  switch (status) {
    case SimulationStatus::kNotRun: return "not_run";
    case SimulationStatus::kCompleted: return "ok";
    case SimulationStatus::kNonFinite: return "non_finite";
    case SimulationStatus::kTiltLimit: return "tilt_limit";
    case SimulationStatus::kPositionErrorLimit: return "position_error_limit";
    case SimulationStatus::kStepSizeUnderflow: return "step_size_underflow";
    case SimulationStatus::kMaxSteps: return "max_steps";
  }
  return "unknown";
}

double CosTilt(const Eigen::Vector3d& q) { return SinCos(q[0]).c * SinCos(q[1]).c; }

double Tilt(const Eigen::Vector3d& q) { return std::acos(std::clamp(CosTilt(q), -1.0, 1.0)); }

namespace {

/// True when a / b is an integer >= 1 to within rounding of the decimal inputs.
bool IsMultiple(double a, double b) {
  const double r = a / b;
  return r >= 1.0 - 1e-9 && std::abs(r - std::round(r)) <= 1e-9 * r;
}

std::int64_t Ratio(double a, double b) { return std::llround(a / b); }

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, format, a, b, c);
  return buf;
}

}  // namespace

std::vector<ValidationError> SimulationOptions::Validate(const std::string& prefix) const {
  std::vector<ValidationError> errors;
  auto bad = [&](const std::string& key, const std::string& message) {
    errors.push_back({.key_path = prefix + key, .message = message});
  };
  auto positive = [&](const char* key, double v) {
    if (!(std::isfinite(v) && v > 0.0)) {
      bad(key, Fmt("expected a finite number > 0, got %g", v));
      return false;
    }
    return true;
  };
  const bool ok_duration = positive("duration", duration);
  const bool ok_step = positive("step", step);
  positive("rtol", rtol);
  positive("atol", atol);
  positive("max_step", max_step);
  const bool ok_control = positive("control_period", control_period);
  const bool ok_sample = positive("sample_period", sample_period);
  bool ok_noise = true;
  if (!(std::isfinite(noise_period) && noise_period >= 0.0)) {
    bad("noise_period",
        Fmt("expected a finite number >= 0 (0: one integration step), got %g", noise_period));
    ok_noise = false;
  }
  if (!(tilt_limit > 0.0 && tilt_limit < std::numbers::pi / 2)) {
    bad("tilt_limit_deg", "expected a tilt limit in (0, 90) degrees: tan(phi), tan(theta) of (5) "
                          "are singular at 90");
  }
  positive("position_error_limit", position_error_limit);
  if (max_steps <= 0) bad("max_steps", "expected a positive integer");
  if (!(ok_duration && ok_step && ok_control && ok_sample && ok_noise)) return errors;
  const bool rk4_continuous = loop == LoopType::kContinuous && integrator == IntegratorType::kRk4;
  if (rk4_continuous && !IsMultiple(duration, step)) {
    bad("step", Fmt("the RK4 step %g s must divide the duration %g s", step, duration));
  }
  if (rk4_continuous && !IsMultiple(sample_period, step)) {
    bad("sample_period",
        Fmt("expected a multiple of the RK4 step %g s, got %g s", step, sample_period));
  }
  if (rk4_continuous && !IsMultiple(NoisePeriod(), step)) {
    bad("noise_period",
        Fmt("expected a multiple of the RK4 step %g s, got %g s", step, noise_period));
  }
  if (loop == LoopType::kSampled) {
    if (!IsMultiple(duration, control_period)) {
      // The problem file's key (the loader looks its line up by this name).
      bad("control_rate_hz", Fmt("the control period %g s must divide the duration %g s",
                                 control_period, duration));
    }
    if (!IsMultiple(sample_period, control_period)) {
      bad("sample_period", Fmt("expected a multiple of the control period %g s, got %g s",
                               control_period, sample_period));
    }
  }
  if (sample_period > duration) {
    bad("sample_period", Fmt("expected at most the duration %g s, got %g s", duration,
                             sample_period));
  }
  return errors;
}

namespace {

// Dormand-Prince 5(4) tableau [DormandPrince1980], with Shampine's 4th-order dense output as in
// Hairer's DOPRI5 (contd5).
constexpr double c2 = 1.0 / 5, c3 = 3.0 / 10, c4 = 4.0 / 5, c5 = 8.0 / 9;
constexpr double a21 = 1.0 / 5;
constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                 a54 = -212.0 / 729;
constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                 a65 = -5103.0 / 18656;
constexpr double a71 = 35.0 / 384, a73 = 500.0 / 1113, a74 = 125.0 / 192, a75 = -2187.0 / 6784,
                 a76 = 11.0 / 84;
constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                 e6 = 22.0 / 525, e7 = -1.0 / 40;
constexpr double d1 = -12715105075.0 / 11282082432, d3 = 87487479700.0 / 32700410799,
                 d4 = -10690763975.0 / 1880347072, d5 = 701980252875.0 / 199316789632,
                 d6 = -1453857185.0 / 822651844, d7 = 69997945.0 / 29380423;

/// Dense output of one accepted step: x(t0 + theta h). Its coefficients are formed on the first
/// call of At() (most steps of a coarse sample grid have no sample in them), from the stages the
/// step left in place: valid until the integrator takes its next step.
class DenseStep {
 public:
  double t0 = 0.0, h = 0.0;
  void Reset(double t_start, double step, const State& x_old, const State& x_new, const State& k1,
             const State& k3, const State& k4, const State& k5, const State& k6,
             const State& k7) {
    t0 = t_start;
    h = step;
    x_old_ = &x_old, x_new_ = &x_new, k1_ = &k1, k3_ = &k3, k4_ = &k4, k5_ = &k5, k6_ = &k6;
    k7_ = &k7;
    formed_ = false;
  }
  [[nodiscard]] State At(double t) {
    if (!formed_) Form();
    const double th = (t - t0) / h, th1 = 1.0 - th;
    return r1_ + th * (r2_ + th1 * (r3_ + th * (r4_ + th1 * r5_)));
  }

 private:
  void Form() {
    r1_ = *x_old_;
    r2_ = *x_new_ - *x_old_;
    r3_ = h * *k1_ - r2_;
    r4_ = r2_ - h * *k7_ - r3_;
    r5_ = h * (d1 * *k1_ + d3 * *k3_ + d4 * *k4_ + d5 * *k5_ + d6 * *k6_ + d7 * *k7_);
    formed_ = true;
  }
  const State *x_old_ = nullptr, *x_new_ = nullptr, *k1_ = nullptr, *k3_ = nullptr,
              *k4_ = nullptr, *k5_ = nullptr, *k6_ = nullptr, *k7_ = nullptr;
  bool formed_ = false;
  State r1_, r2_, r3_, r4_, r5_;
};

/// Outcome of a callback or an integration: keep going, or stop with a status.
struct Verdict {
  SimulationStatus status = SimulationStatus::kCompleted;
  std::string message;
  double t = 0.0;  ///< When it stopped.
  [[nodiscard]] bool stop() const { return status != SimulationStatus::kCompleted; }
};

/// Integrates x' = f(t, x) from t0 to t1 adaptively. `f0` holds f(t0, x) on entry and
/// f(t1, x(t1)) on exit (FSAL); `h` carries the step size between calls. `on_step(dense, x_new)`
/// runs after every accepted step and may stop the integration.
template <typename F, typename OnStep>
Verdict Dopri5(F&& f, double t0, double t1, State* x, State* f0, double* h,
               const SimulationOptions& o, SimulationResult* res, OnStep&& on_step) {
  const int n = static_cast<int>(x->size());
  State k2 = State::Zero(n), k3 = k2, k4 = k2, k5 = k2, k6 = k2, k7 = k2, y = k2, x_new = k2,
        err = k2;
  DenseStep dense;
  State& k1 = *f0;
  double t = t0;
  bool last_rejected = false;
  // The last trial step was rejected because a stage was NaN or Inf (x and f(t, x) finite).
  bool last_non_finite = false;
  while (t < t1) {
    if (res->steps + res->rejected_steps >= o.max_steps) {
      return {SimulationStatus::kMaxSteps, Fmt("step budget exhausted at t = %.6g s", t), t};
    }
    double hs = std::min({*h, o.max_step, t1 - t});
    const bool hits_end = hs >= t1 - t;
    if (!(hs > 1e-12 * std::max(1.0, std::abs(t)))) {
      // A step shrunk to nothing by non-finite trials: the right-hand side itself is NaN or Inf
      // just after t (a command that turns NaN, say), which a smaller step cannot cure. Every
      // accepted step stays short of that time, so t creeps up to it and stops here.
      if (last_non_finite) {
        return {SimulationStatus::kNonFinite,
                Fmt("non-finite right-hand side just after t = %.6g s (every trial step down "
                    "to %.3g s gave NaN or Inf)",
                    t, hs),
                t};
      }
      return {SimulationStatus::kStepSizeUnderflow,
              Fmt("step size %.3g s underflowed at t = %.6g s", hs, t), t};
    }
    y = *x + hs * a21 * k1;
    f(t + c2 * hs, y, &k2);
    y = *x + hs * (a31 * k1 + a32 * k2);
    f(t + c3 * hs, y, &k3);
    y = *x + hs * (a41 * k1 + a42 * k2 + a43 * k3);
    f(t + c4 * hs, y, &k4);
    y = *x + hs * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    f(t + c5 * hs, y, &k5);
    y = *x + hs * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    const double t_new = hits_end ? t1 : t + hs;
    f(t_new, y, &k6);
    x_new = *x + hs * (a71 * k1 + a73 * k3 + a74 * k4 + a75 * k5 + a76 * k6);
    f(t_new, x_new, &k7);
    res->rhs_evaluations += 6;
    err = hs * (e1 * k1 + e3 * k3 + e4 * k4 + e5 * k5 + e6 * k6 + e7 * k7);
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double sc = o.atol + o.rtol * std::max(std::abs((*x)[i]), std::abs(x_new[i]));
      const double r = err[i] / sc;
      sum += r * r;
    }
    const double e = std::sqrt(sum / n);
    if (!std::isfinite(e)) {
      // A non-finite trial: if the state itself or f(t, x) is non-finite, stop. Otherwise the
      // step may just be too long (a stage overflowing far from x): shrink hard and retry; if
      // that goes on down to the smallest step, the check above stops with kNonFinite.
      if (!x->allFinite() || !k1.allFinite()) {
        return {SimulationStatus::kNonFinite, Fmt("non-finite state at t = %.6g s", t), t};
      }
      *h = hs * 0.1;
      ++res->rejected_steps;
      last_rejected = true;
      last_non_finite = true;
      continue;
    }
    last_non_finite = false;
    double factor = 0.9 * std::pow(std::max(e, 1e-10), -0.2);
    factor = std::clamp(factor, 0.2, 5.0);
    if (e <= 1.0) {
      dense.Reset(t, hs, *x, x_new, k1, k3, k4, k5, k6, k7);
      t = t_new;
      ++res->steps;
      if (last_rejected) factor = std::min(factor, 1.0);
      last_rejected = false;
      *h = hs * factor;
      const Verdict v = on_step(dense, x_new);
      *x = x_new;  // after on_step: the dense output reads the step's start and stages
      k1 = k7;
      if (v.stop()) return v;
    } else {
      ++res->rejected_steps;
      last_rejected = true;
      *h = hs * std::min(factor, 1.0);
    }
  }
  return {};
}

/// The stop conditions of a run, with the cosine of the tilt limit computed once.
struct StopLimits {
  double tilt = 0.0, cos_tilt = 1.0, position_error = 0.0;
  explicit StopLimits(const SimulationOptions& o)
      : tilt(o.tilt_limit), cos_tilt(std::cos(o.tilt_limit)),
        position_error(o.position_error_limit) {}
};

/// Runs the checks that stop a run; `t` and plant state from `x`.
Verdict CheckState(double t, const State& x, const Eigen::Vector3d& p_r, const StopLimits& o) {
  if (!x.allFinite()) {
    return {SimulationStatus::kNonFinite, Fmt("non-finite state at t = %.6g s", t), t};
  }
  const Eigen::Vector3d q = x.segment<3>(6);
  // cos(tilt) = cos(phi) cos(theta); compared without acos on the hot path.
  if (CosTilt(q) < o.cos_tilt || std::abs(q[0]) > o.tilt ||
      std::abs(q[1]) > o.tilt) {
    const double tilt = Tilt(q);
    return {SimulationStatus::kTiltLimit,
            Fmt("tilt %.2f deg (phi %.2f deg) exceeded the limit at t = %.6g s",
                tilt * 180.0 / std::numbers::pi, q[0] * 180.0 / std::numbers::pi, t),
            t};
  }
  const double e = (x.segment<3>(0) - p_r).norm();
  if (e > o.position_error) {
    return {SimulationStatus::kPositionErrorLimit,
            Fmt("position error %.4g m exceeded the limit %.4g m at t = %.6g s", e,
                o.position_error, t),
            t};
  }
  return {};
}

NoiseSample NoiseAt(const scenario::MeasurementNoise& noise, std::int64_t k) {
  NoiseSample n;
  if (noise.enabled()) noise.Sample(static_cast<std::uint64_t>(k), &n.q, &n.q_dot);
  return n;
}

void Finish(const Verdict& v, double t, SimulationResult* res) {
  res->status = v.status;
  res->t_end = t;
  res->message = v.stop() ? v.message : Fmt("completed at t = %.6g s", t);
}

SimulationResult ContinuousRk4(const ClosedLoop& loop, const SimulationOptions& o,
                               SampleObserver* obs) {
  SimulationResult res;
  const StopLimits limits(o);
  const double h = o.step;
  const std::int64_t steps = Ratio(o.duration, h);
  const std::int64_t per_sample = Ratio(o.sample_period, h);
  const std::int64_t per_noise = Ratio(o.NoisePeriod(), h);
  const bool noisy = loop.scenario().noise.enabled();
  const int n = loop.size();
  State x = loop.InitialState(), k1(n), k2(n), k3(n), k4(n), y(n);
  NoiseSample noise;
  Sample sample;
  Exogenous e0 = loop.ExogenousAt(0.0);
  for (std::int64_t i = 0; i < steps; ++i) {
    const double t = static_cast<double>(i) * h;
    if (Verdict v = CheckState(t, x, e0.r.p, limits); v.stop()) {
      Finish(v, t, &res);
      return res;
    }
    if (res.steps >= o.max_steps) {
      Finish({SimulationStatus::kMaxSteps, Fmt("step budget exhausted at t = %.6g s", t), t}, t,
             &res);
      return res;
    }
    if (noisy && i % per_noise == 0) noise = NoiseAt(loop.scenario().noise, i / per_noise);
    const bool record = obs != nullptr && i % per_sample == 0;
    // Stages 2 and 3 share t + h/2; stage 4's t + h is the next step's t.
    const Exogenous e_half = loop.ExogenousAt(t + 0.5 * h);
    Exogenous e_next = loop.ExogenousAt(static_cast<double>(i + 1) * h);
    loop.Derivative(e0, x, noise, &k1, record ? &sample : nullptr);
    if (record) obs->OnSample(i / per_sample, sample);
    y = x + (0.5 * h) * k1;
    loop.Derivative(e_half, y, noise, &k2, nullptr);
    y = x + (0.5 * h) * k2;
    loop.Derivative(e_half, y, noise, &k3, nullptr);
    y = x + h * k3;
    loop.Derivative(e_next, y, noise, &k4, nullptr);
    x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    e0 = std::move(e_next);
    res.rhs_evaluations += 4;
    ++res.steps;
  }
  const double t_end = static_cast<double>(steps) * h;
  Verdict v = CheckState(t_end, x, e0.r.p, limits);
  if (!v.stop() && obs != nullptr && steps % per_sample == 0) {
    if (noisy && steps % per_noise == 0) noise = NoiseAt(loop.scenario().noise, steps / per_noise);
    loop.Derivative(e0, x, noise, &k1, &sample);
    obs->OnSample(steps / per_sample, sample);
  }
  Finish(v, t_end, &res);
  return res;
}

SimulationResult ContinuousDopri5(const ClosedLoop& loop, const SimulationOptions& o,
                                  SampleObserver* obs) {
  SimulationResult res;
  const StopLimits limits(o);
  const bool noisy = loop.scenario().noise.enabled();
  const double T = o.duration, ts = o.sample_period;
  const double eps_t = 1e-9 * std::min(ts, o.step);
  const std::int64_t segments = noisy ? static_cast<std::int64_t>(std::ceil(T / o.NoisePeriod() - 1e-9)) : 1;
  const int n = loop.size();
  State x = loop.InitialState(), f0(n), scratch(n);
  NoiseSample noise;
  Sample sample;
  std::int64_t next_k = 0;  // next sample index
  double h = o.step;
  auto sample_time = [&](std::int64_t k) { return static_cast<double>(k) * ts; };
  // Reference and disturbances at the last time asked for: stages 6 and 7 of a step share
  // t + h, and the step's checks use it again (ExogenousAt is a function of t alone).
  Exogenous exo_cache = loop.ExogenousAt(0.0);
  auto exogenous = [&](double t) -> const Exogenous& {
    if (t != exo_cache.t) exo_cache = loop.ExogenousAt(t);
    return exo_cache;
  };
  control::ControlOutput u_sample;
  control::ControllerState z_dot_sample(loop.controller().state_size());
  const bool states_only = obs != nullptr && !obs->needs_controller();
  Sample state_sample;
  for (std::int64_t s = 0; s < segments; ++s) {
    const double t0 = noisy ? static_cast<double>(s) * o.NoisePeriod() : 0.0;
    const double t1 = noisy ? std::min(T, static_cast<double>(s + 1) * o.NoisePeriod()) : T;
    const Exogenous e_start = exogenous(t0);
    if (Verdict v = CheckState(t0, x, e_start.r.p, limits); v.stop()) {
      Finish(v, t0, &res);
      return res;
    }
    if (noisy) noise = NoiseAt(loop.scenario().noise, s);
    const bool record = obs != nullptr && std::abs(sample_time(next_k) - t0) <= eps_t;
    loop.Derivative(e_start, x, noise, &f0, record ? &sample : nullptr);
    ++res.rhs_evaluations;
    if (record) obs->OnSample(next_k++, sample);
    auto on_step = [&](DenseStep& dense, const State& x_new) -> Verdict {
      const double t_new = dense.t0 + dense.h;
      if (Verdict v = CheckState(t_new, x_new, exogenous(t_new).r.p, limits); v.stop()) return v;
      if (obs == nullptr) return {};
      // Samples strictly inside this step, and at its end unless that is the segment's end
      // (those are taken at the next segment's start, with its noise).
      while (true) {
        const double tk = sample_time(next_k);
        if (tk > t_new + eps_t || std::abs(tk - t1) <= eps_t) break;
        scratch = dense.At(tk);
        if (states_only) {
          // Its own Sample: u, s, d, tau_d stay at their defaults, never a previous sample's.
          state_sample.t = tk;
          state_sample.x = PlantPart(scratch);
          state_sample.r = loop.scenario().reference.Sample(tk);
          obs->OnSample(next_k++, state_sample);
          continue;
        }
        // A sample needs the controller only (command, signals), not the plant's derivative.
        loop.EvaluateController(loop.ExogenousAt(tk), scratch, noise, &u_sample, &z_dot_sample,
                                &sample);
        loop.FillRealised(scratch, u_sample, &sample);
        ++res.rhs_evaluations;
        obs->OnSample(next_k++, sample);
      }
      return {};
    };
    Verdict v = Dopri5(
        [&](double t, const State& xx, State* dx) {
          loop.Derivative(exogenous(t), xx, noise, dx, nullptr);
        },
        t0, t1, &x, &f0, &h, o, &res, on_step);
    if (v.stop()) {
      Finish(v, v.t, &res);
      return res;
    }
  }
  Verdict v = CheckState(T, x, loop.scenario().reference.Sample(T).p, limits);
  if (!v.stop() && obs != nullptr && std::abs(sample_time(next_k) - T) <= eps_t) {
    // t = T lies in hold period floor(T / hold) (periods are [k hold, (k+1) hold)): number
    // `segments` when T is a multiple of the hold period, where the last segment's noise
    // (number segments - 1) no longer applies; as ContinuousRk4 and Sampled draw it.
    if (noisy) {
      noise = NoiseAt(loop.scenario().noise,
                      static_cast<std::int64_t>(std::floor(T / o.NoisePeriod() + 1e-9)));
    }
    loop.Derivative(T, x, noise, &f0, &sample);
    obs->OnSample(next_k++, sample);
  }
  Finish(v, T, &res);
  return res;
}


/// The command acting in each control period when the rotor chain delays commands by D
/// (actuation.delay): with D = m Tc + delta, 0 <= delta < Tc, period k runs command k - m - 1
/// over [t_k, t_k + delta) and command k - m over [t_k + delta, t_k + Tc). Before a command
/// exists the first one acts (the vehicle holds the command it started with).
class DelayLine {
 public:
  DelayLine(double delay, double Tc) {
    m_ = static_cast<std::int64_t>(std::floor(delay / Tc + 1e-9));
    delta_ = delay - static_cast<double>(m_) * Tc;
    if (delta_ < 1e-9 * Tc) delta_ = 0.0;  // a whole number of periods, up to rounding
    // Period k pushes command k and reads k - m - 1 and k - m: the last m + 2 commands. One
    // allocation here, none per period.
    ring_.resize(static_cast<std::size_t>(m_ + 2));
  }
  void Push(const control::ControlOutput& u) {
    ring_[static_cast<std::size_t>(count_ % Size())] = u;
    ++count_;
  }
  /// Command number j, clamped to the first; j must be one of the last m + 2 pushed.
  [[nodiscard]] const control::ControlOutput& At(std::int64_t j) const {
    return ring_[static_cast<std::size_t>(std::max<std::int64_t>(j, 0) % Size())];
  }
  [[nodiscard]] std::int64_t whole_periods() const { return m_; }
  [[nodiscard]] double delta() const { return delta_; }

 private:
  [[nodiscard]] std::int64_t Size() const { return static_cast<std::int64_t>(ring_.size()); }
  std::int64_t m_ = 0;
  double delta_ = 0.0;
  std::int64_t count_ = 0;
  std::vector<control::ControlOutput> ring_;
};

SimulationResult Sampled(const ClosedLoop& loop, const SimulationOptions& o,
                         SampleObserver* obs) {
  SimulationResult res;
  const StopLimits limits(o);
  const double Tc = o.control_period;
  const std::int64_t periods = Ratio(o.duration, Tc);
  const std::int64_t per_sample = Ratio(o.sample_period, Tc);
  const int n = loop.size(), nz = loop.controller().state_size();
  const bool noisy = loop.scenario().noise.enabled();
  State x = loop.InitialState(), k1(n), k2(n), k3(n), k4(n), y(n), f0(n);
  k1.setZero(); k2.setZero(); k3.setZero(); k4.setZero(); f0.setZero();
  control::ControlOutput u;
  control::ControllerState z_dot(nz);
  Sample sample;
  // RK4 substeps of at most `step` inside each control period.
  const std::int64_t substeps =
      std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(Tc / o.step - 1e-9)));
  const double hs = Tc / static_cast<double>(substeps);
  double h = o.step;
  const double delay = loop.plant_airframe().actuation.delay;
  DelayLine line(delay, Tc);
  control::ControlOutput applied;  // the command acting on the rotors now
  auto plant = [&](double t, const State& xx, State* dx) {
    loop.PlantDerivative(t, xx, applied, dx);
  };
  // Integrates the plant over [ta, tb] with `applied` held: RK4 substeps of at most `step`
  // (exactly `substeps` of hs when the piece is the whole period), or Dormand-Prince.
  auto integrate = [&](double ta, double tb, std::int64_t pieces, double hp) -> Verdict {
    if (o.integrator == IntegratorType::kRk4) {
      for (std::int64_t i = 0; i < pieces; ++i) {
        const double ti = ta + static_cast<double>(i) * hp;
        if (res.steps >= o.max_steps) {
          return {SimulationStatus::kMaxSteps, Fmt("step budget exhausted at t = %.6g s", ti), ti};
        }
        plant(ti, x, &k1);
        y = x + (0.5 * hp) * k1;
        plant(ti + 0.5 * hp, y, &k2);
        y = x + (0.5 * hp) * k2;
        plant(ti + 0.5 * hp, y, &k3);
        y = x + hp * k3;
        plant(ti + hp, y, &k4);
        x += (hp / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        res.rhs_evaluations += 4;
        ++res.steps;
      }
      return {};
    }
    plant(ta, x, &f0);
    ++res.rhs_evaluations;
    auto on_step = [&](DenseStep& dense, const State& x_new) {
      const double t_new = dense.t0 + dense.h;
      return CheckState(t_new, x_new, loop.scenario().reference.Sample(t_new).p, limits);
    };
    return Dopri5(plant, ta, tb, &x, &f0, &h, o, &res, on_step);
  };
  auto pieces_of = [&](double span) {
    return std::max<std::int64_t>(1, static_cast<std::int64_t>(std::ceil(span / o.step - 1e-9)));
  };
  for (std::int64_t k = 0; k < periods; ++k) {
    const double t = static_cast<double>(k) * Tc;
    const Exogenous e_k = loop.ExogenousAt(t);
    if (Verdict v = CheckState(t, x, e_k.r.p, limits); v.stop()) {
      Finish(v, t, &res);
      return res;
    }
    // Zero-order hold: one controller evaluation per period, noise drawn per period.
    const NoiseSample noise = noisy ? NoiseAt(loop.scenario().noise, k) : NoiseSample{};
    const bool record = obs != nullptr && k % per_sample == 0;
    loop.EvaluateController(e_k, x, noise, &u, &z_dot, record ? &sample : nullptr);
    Verdict v;
    if (delay == 0.0) {
      applied = u;
      if (record) loop.FillRealised(x, applied, &sample);
      if (record) obs->OnSample(k / per_sample, sample);
      // The plant's controller entries have zero derivative inside a period.
      v = integrate(t, t + Tc, substeps, hs);
    } else {
      line.Push(u);
      const std::int64_t j = k - line.whole_periods();
      const double delta = line.delta();
      applied = line.At(delta > 0.0 ? j - 1 : j);
      if (record) loop.FillRealised(x, applied, &sample);
      if (record) obs->OnSample(k / per_sample, sample);
      if (delta > 0.0) {
        v = integrate(t, t + delta, pieces_of(delta), delta / static_cast<double>(pieces_of(delta)));
        if (!v.stop()) {
          applied = line.At(j);
          const double rest = Tc - delta;
          v = integrate(t + delta, t + Tc, pieces_of(rest),
                        rest / static_cast<double>(pieces_of(rest)));
        }
      } else {
        v = integrate(t, t + Tc, substeps, hs);
      }
    }
    if (v.stop()) {
      Finish(v, v.t, &res);
      return res;
    }
    // The controller's internal state advances once per period (forward Euler, as an
    // autopilot's discrete update would).
    x.segment(kPlantStates, nz) += Tc * z_dot;
  }
  const double t_end = static_cast<double>(periods) * Tc;
  const Exogenous e_end = loop.ExogenousAt(t_end);
  Verdict v = CheckState(t_end, x, e_end.r.p, limits);
  if (!v.stop() && obs != nullptr && periods % per_sample == 0) {
    const NoiseSample noise = noisy ? NoiseAt(loop.scenario().noise, periods) : NoiseSample{};
    loop.EvaluateController(e_end, x, noise, &u, &z_dot, &sample);
    if (delay == 0.0) {
      applied = u;
    } else {
      line.Push(u);
      const std::int64_t j = periods - line.whole_periods();
      applied = line.At(line.delta() > 0.0 ? j - 1 : j);
    }
    loop.FillRealised(x, applied, &sample);
    obs->OnSample(periods / per_sample, sample);
  }
  Finish(v, t_end, &res);
  return res;
}

}  // namespace

SimulationResult Simulate(const ClosedLoop& loop, const SimulationOptions& options,
                          SampleObserver* observer) {
  QUADTUNE_DEMAND(options.Validate().empty());
  // A delay needs the zero-order hold (the problem loader refuses it in the continuous loop).
  QUADTUNE_DEMAND(loop.plant_airframe().actuation.delay == 0.0 || options.loop == LoopType::kSampled);
  if (options.loop == LoopType::kSampled) return Sampled(loop, options, observer);
  if (options.integrator == IntegratorType::kRk4) return ContinuousRk4(loop, options, observer);
  return ContinuousDopri5(loop, options, observer);
}

}  // namespace quadtune::sim
