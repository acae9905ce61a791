// Trace: the samples of a run decimated to a trace period, and its CSV form (SI units, one
// column per signal, a header row). Most names end in their unit (x_m, phi_dot_radps, tau1_Nm);
// the header is an interface (golden files, users' scripts), so these keep unit-less names:
//   d*, dhat*, dtilde*            force disturbance d, d-hat, d - d-hat          [m/s^2]
//   tau_d*, tauhat*, tautilde*    torque disturbance tau_d = J^-1 torque, ...    [rad/s^2]
//   w*_sq, w*_sq_flown            squared rotor speed commanded, flown           [rad^2/s^2]
#pragma once

#include <cstdint>
#include <ostream>
#include <vector>

#include "model/airframe.h"
#include "sim/simulate.h"

namespace quadtune::sim {

/// Keeps every `decimation`-th sample.
class TraceRecorder final : public SampleObserver {
 public:
  explicit TraceRecorder(std::int64_t decimation) : decimation_(decimation) {}
  void OnSample(std::int64_t k, const Sample& sample) override {
    if (k % decimation_ == 0) samples_.push_back(sample);
  }
  [[nodiscard]] const std::vector<Sample>& samples() const { return samples_; }

 private:
  std::int64_t decimation_;
  std::vector<Sample> samples_;
};

/// Forwards each sample to several observers, in order.
class ObserverList final : public SampleObserver {
 public:
  explicit ObserverList(std::vector<SampleObserver*> observers) : observers_(std::move(observers)) {}
  void OnSample(std::int64_t k, const Sample& sample) override {
    for (SampleObserver* o : observers_) o->OnSample(k, sample);
  }

 private:
  std::vector<SampleObserver*> observers_;
};

/// Header of trace.csv for the paper's airframe ("+" layout, ideal plant); the names carry
/// their units.
[[nodiscard]] std::vector<std::string> TraceColumns();
/// Header of trace.csv for `airframe`: w1_sq .. wn_sq for its n rotors, and with
/// `actuation: rotors` the realised F_real_N, tau*_real_Nm, w*_sq_flown, allocation_limited.
[[nodiscard]] std::vector<std::string> TraceColumns(const model::Airframe& airframe);

/// Writes the CSV (header + one row per sample); `airframe` gives the rotor speeds.
void WriteTraceCsv(const std::vector<Sample>& samples, const model::Airframe& airframe,
                   std::ostream& out);

}  // namespace quadtune::sim
