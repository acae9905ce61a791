#include "cost/metrics.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/mixer.h"

namespace quadtune::cost {

MetricsAccumulator::MetricsAccumulator(const model::Airframe& airframe,
                                       const MetricsOptions& options)
    : airframe_(airframe), options_(options) {
  if (airframe.layout != model::RotorLayout::kQuadPlus || airframe.w_min != 0.0) {
    allocator_.emplace(airframe.Rotors());
  }
  realised_ = !airframe.actuation.ideal();
  if (realised_) {
    const std::vector<model::Rotor> rotors = airframe.Rotors();
    w2_max_.resize(static_cast<int>(rotors.size()));
    for (std::size_t i = 0; i < rotors.size(); ++i) {
      w2_max_[static_cast<int>(i)] = rotors[i].w_max * rotors[i].w_max;
    }
  }
}

void MetricsAccumulator::OnSample(std::int64_t /*k*/, const sim::Sample& s) {
  const Eigen::Vector3d e = s.x.p - s.r.p;
  const double F = s.u.F;
  if (n_ == 0) {
    f_min_ = f_max_ = F;
  }
  f_min_ = std::min(f_min_, F);
  f_max_ = std::max(f_max_, F);
  sum_f2_ += F * F;
  tau_max_ = tau_max_.cwiseMax(s.u.tau.cwiseAbs());
  sum_tau2_ += s.u.tau.cwiseAbs2();
  cos_tilt_min_ = std::min(cos_tilt_min_, sim::CosTilt(s.x.q));
  // The command's rotor usage: what the controller asks of each rotor, unclipped.
  double u_max = 0.0, u_min = 0.0;
  bool saturated = false;
  if (!allocator_) {
    const model::RotorCommand rc = model::MixInverse(airframe_, F, s.u.tau);
    const Eigen::Vector4d usage = rc.w_squared / (airframe_.w_max * airframe_.w_max);
    u_max = usage.maxCoeff();
    u_min = usage.minCoeff();
    saturated = rc.saturated();
  } else {
    const model::RotorVector w2 =
        allocator_->Unconstrained(Eigen::Vector4d(F, s.u.tau[0], s.u.tau[1], s.u.tau[2]));
    const model::RotorVector usage = w2.cwiseQuotient(allocator_->upper());
    u_max = usage.maxCoeff();
    u_min = usage.minCoeff();
    saturated = (w2.array() < allocator_->lower().array()).any() ||
                (w2.array() > allocator_->upper().array()).any();
  }
  if (n_ == 0) {
    usage_max_ = u_max;
    usage_min_ = u_min;
  }
  usage_max_ = std::max(usage_max_, u_max);
  usage_min_ = std::min(usage_min_, u_min);
  if (F <= 0.0) ++n_nonpos_;
  if (F <= 0.0 || saturated) {
    if (n_sat_ == 0) t_sat_first_ = s.t;
    t_sat_last_ = s.t;
    ++n_sat_;
  }
  if (realised_) {
    const double dF = std::abs(F - s.realised.F);
    const Eigen::Vector3d dtau = (s.u.tau - s.realised.tau).cwiseAbs();
    unalloc_f_max_ = std::max(unalloc_f_max_, dF);
    unalloc_f2_ += dF * dF;
    unalloc_tau_max_ = unalloc_tau_max_.cwiseMax(dtau);
    unalloc_tau2_ += dtau.cwiseAbs2();
    if (s.allocation_limited) ++n_limited_;
    if (s.rotor_w2.size() > 0) {
      const model::RotorVector usage = s.rotor_w2.cwiseQuotient(w2_max_);
      if (peak_usage_.size() == 0) peak_usage_ = usage;
      peak_usage_ = peak_usage_.cwiseMax(usage);
    }
  }
  Eigen::Vector3d eq = s.x.q - s.s.q_d;
  // Yaw error wrapped to [-pi, pi]; remainder() returns |x| <= pi unchanged, so skip the call.
  if (std::abs(eq[2]) > std::numbers::pi) eq[2] = std::remainder(eq[2], 2.0 * std::numbers::pi);
  const double eq_norm = eq.norm();
  if (n_ == 0) {
    t_first_ = s.t;
    eq_max_ = eq_norm;
  }
  eq_max_ = std::max(eq_max_, eq_norm);
  if (last_out_) t_after_out_ = s.t;
  last_out_ = eq_norm > options_.settling_band;
  any_out_ = any_out_ || last_out_;
  t_last_ = s.t;
  ++n_;
  // The window is [t_ss, T]; the tolerance absorbs k * sample_period rounding.
  if (s.t >= options_.t_ss - 1e-9) {
    if (n_ss_ == 0) {
      f_max_ss_ = F;
    }
    ++n_ss_;
    sum_e2_ += e.squaredNorm();
    sum_e2_axis_ += e.cwiseAbs2();
    err_max_ = std::max(err_max_, e.norm());
    dtilde_max_ = dtilde_max_.cwiseMax((s.d - s.s.d_hat).cwiseAbs());
    tautilde_max_ = tautilde_max_.cwiseMax((s.tau_d - s.s.tau_hat).cwiseAbs());
    f_max_ss_ = std::max(f_max_ss_, F);
    tau_max_ss_ = tau_max_ss_.cwiseMax(s.u.tau.cwiseAbs());
    if (options_.keep_steady_errors) steady_errors_.push_back(e);
  }
}

Metrics MetricsAccumulator::Finish(const sim::SimulationResult& result) const {
  Metrics m;
  m.status = std::string(sim::ToString(result.status));
  m.message = result.message;
  m.sim_seconds = result.t_end;
  m.samples = n_;
  m.steady_samples = n_ss_;
  if (n_ > 0) {
    const double n = static_cast<double>(n_);
    m.thrust_min = f_min_;
    m.thrust_max = f_max_;
    m.thrust_rms = std::sqrt(sum_f2_ / n);
    m.torque_abs_max = tau_max_;
    m.torque_rms = (sum_tau2_ / n).cwiseSqrt();
    m.tilt_max_deg = std::acos(std::clamp(cos_tilt_min_, -1.0, 1.0)) * 180.0 / std::numbers::pi;
    m.saturation_fraction = static_cast<double>(n_sat_) / n;
    m.saturation_first_time = t_sat_first_;
    m.saturation_last_time = t_sat_last_;
    m.thrust_nonpositive_fraction = static_cast<double>(n_nonpos_) / n;
    m.rotor_usage_max = usage_max_;
    m.rotor_usage_min = usage_min_;
    if (realised_) {
      m.actuation.present = true;
      m.actuation.unallocated_thrust_max = unalloc_f_max_;
      m.actuation.unallocated_thrust_rms = std::sqrt(unalloc_f2_ / n);
      m.actuation.unallocated_torque_max = unalloc_tau_max_;
      m.actuation.unallocated_torque_rms = (unalloc_tau2_ / n).cwiseSqrt();
      m.actuation.limited_fraction = static_cast<double>(n_limited_) / n;
      m.actuation.rotor_peak_usage.assign(peak_usage_.data(), peak_usage_.data() + peak_usage_.size());
    }
    m.attitude_error_max = eq_max_;
    // Settling: the first sample time after which the error never leaves the band.
    if (!any_out_) {
      m.settling_time_attitude = t_first_;
      m.attitude_settled = true;
    } else if (!last_out_) {
      m.settling_time_attitude = t_after_out_;
      m.attitude_settled = true;
    } else {
      m.settling_time_attitude = t_last_;
      m.attitude_settled = false;
    }
  }
  if (n_ss_ > 0) {
    const double n = static_cast<double>(n_ss_);
    m.rmse_steady = std::sqrt(sum_e2_ / n);
    m.rmse_steady_axis = (sum_e2_axis_ / n).cwiseSqrt();
    m.err_max_steady = err_max_;
    m.dtilde_max_steady = dtilde_max_;
    m.tautilde_max_steady = tautilde_max_;
    m.input_overshoot_thrust = f_max_ss_ > 0.0 ? (f_max_ - f_max_ss_) / f_max_ss_ : Metrics::kNaN;
    for (int i = 0; i < 3; ++i) {
      m.input_overshoot_torque[i] =
          tau_max_ss_[i] > 0.0 ? (tau_max_[i] - tau_max_ss_[i]) / tau_max_ss_[i] : Metrics::kNaN;
    }
    m.steady_errors = steady_errors_;
  }
  return m;
}

}  // namespace quadtune::cost
