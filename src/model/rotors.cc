#include "model/rotors.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/LU>
#include <Eigen/SVD>

#include "common/errors.h"

namespace quadtune::model {

std::string_view ToString(RotorLayout layout) {
  switch (layout) {
    case RotorLayout::kQuadPlus: return "quad_plus";
    case RotorLayout::kQuadX: return "quad_x";
    case RotorLayout::kHexaX: return "hexa_x";
    case RotorLayout::kOctaX: return "octa_x";
    case RotorLayout::kCustom: return "custom";
  }
  return "?";
}

bool ParseRotorLayout(std::string_view name, RotorLayout* layout) {
  for (RotorLayout l : {RotorLayout::kQuadPlus, RotorLayout::kQuadX, RotorLayout::kHexaX,
                        RotorLayout::kOctaX, RotorLayout::kCustom}) {
    if (ToString(l) == name) {
      *layout = l;
      return true;
    }
  }
  return false;
}

std::vector<Rotor> PresetRotors(RotorLayout layout, double l, const Rotor& each) {
  QUADTUNE_DEMAND(layout != RotorLayout::kCustom);
  constexpr double kDeg = std::numbers::pi / 180.0;
  std::vector<Rotor> out;
  auto add = [&](double angle_deg, int spin) {
    Rotor r = each;
    if (layout == RotorLayout::kQuadPlus) {
      // Exact axis positions (cos 90 deg is not 0 in double): the "+" preset must be (3) bit
      // for bit.
      const int quarter = static_cast<int>(std::lround(angle_deg / 90.0)) & 3;
      const double cx[4] = {1.0, 0.0, -1.0, 0.0}, sy[4] = {0.0, 1.0, 0.0, -1.0};
      r.position = Eigen::Vector2d(l * cx[quarter], l * sy[quarter]);
    } else {
      r.position = Eigen::Vector2d(l * std::cos(angle_deg * kDeg), l * std::sin(angle_deg * kDeg));
    }
    r.spin = spin;
    out.push_back(r);
  };
  switch (layout) {
    case RotorLayout::kQuadPlus:
      add(0.0, -1), add(270.0, 1), add(180.0, -1), add(90.0, 1);
      break;
    case RotorLayout::kQuadX:
      add(45.0, -1), add(135.0, 1), add(225.0, -1), add(315.0, 1);
      break;
    case RotorLayout::kHexaX:
      for (int k = 0; k < 6; ++k) add(30.0 + 60.0 * k, k % 2 == 0 ? -1 : 1);
      break;
    case RotorLayout::kOctaX:
      for (int k = 0; k < 8; ++k) add(22.5 + 45.0 * k, k % 2 == 0 ? -1 : 1);
      break;
    case RotorLayout::kCustom:
      break;
  }
  return out;
}

EffectivenessMatrix Effectiveness(const std::vector<Rotor>& rotors) {
  EffectivenessMatrix B(4, static_cast<int>(rotors.size()));
  for (std::size_t i = 0; i < rotors.size(); ++i) {
    const Rotor& r = rotors[i];
    // (A1): thrust b w^2 along body z at (x, y, 0) gives torque (y b w^2, -x b w^2, 0); the
    // rotor's drag adds s c w^2 about z.
    B.col(static_cast<int>(i)) << r.b, r.b * r.position.y(), -r.b * r.position.x(),
        static_cast<double>(r.spin) * r.c;
  }
  return B;
}

namespace {

/// P = B' (B B')^-1 (A2); B has full row rank.
AllocationMatrix PseudoInverse(const EffectivenessMatrix& B) {
  const Eigen::Matrix4d BBt = B * B.transpose();
  return B.transpose() * BBt.inverse();
}

}  // namespace

Allocator::Allocator(std::vector<Rotor> rotors) : rotors_(std::move(rotors)) {
  B_ = Effectiveness(rotors_);
  P_ = PseudoInverse(B_);
  const int n = size();
  lo_.resize(n);
  hi_.resize(n);
  for (int i = 0; i < n; ++i) {
    lo_[i] = rotors_[static_cast<std::size_t>(i)].w_min * rotors_[static_cast<std::size_t>(i)].w_min;
    hi_[i] = rotors_[static_cast<std::size_t>(i)].w_max * rotors_[static_cast<std::size_t>(i)].w_max;
  }
  f_ = P_.col(0);
}

Allocation Allocator::Allocate(const Eigen::Vector4d& u) const {
  const int n = size();
  Allocation out;
  // (A3) roll and pitch first: a = P [0, tau_x, tau_y, 0].
  const RotorVector a = P_.col(1) * u[1] + P_.col(2) * u[2];
  // Some k keeps alpha a + k f in [lo, hi] iff for every pair (i, j)
  //   alpha (a_j / f_j - a_i / f_i) <= hi_j / f_j - lo_i / f_i.
  double alpha = 1.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double slope = a[j] / f_[j] - a[i] / f_[i];
      if (slope > 0.0) alpha = std::min(alpha, (hi_[j] / f_[j] - lo_[i] / f_[i]) / slope);
    }
  }
  // (A4) thrust is never raised above the command to make room for roll and pitch (a rotor
  // at its lower limit scales roll and pitch down instead): raising it feeds a saturated
  // controller's torque demand back into thrust (PX4 does the same with airmode off). The
  // command is first brought into the thrust range at zero torque, [k_lo(0), k_hi(0)].
  double k_lo0 = -std::numeric_limits<double>::infinity();
  double k_hi0 = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    k_lo0 = std::max(k_lo0, lo_[i] / f_[i]);
    k_hi0 = std::min(k_hi0, hi_[i] / f_[i]);
  }
  // (max of min, not std::clamp: k_lo0 <= k_hi0 holds for a valid set, but stays defined if a
  // scaled plant's limits cross.)
  const double F = std::max(std::min(u[0], k_hi0), k_lo0);
  // k_lo(alpha) <= F: for every rotor with a_i < 0, alpha <= (F f_i - lo_i) / (-a_i).
  for (int i = 0; i < n; ++i) {
    if (a[i] < 0.0) alpha = std::min(alpha, (F * f_[i] - lo_[i]) / -a[i]);
  }
  alpha = std::max(alpha, 0.0);
  // Then the thrust: F, lowered if the rotors at their upper limit need it.
  double k_lo = -std::numeric_limits<double>::infinity();
  double k_hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    k_lo = std::max(k_lo, (lo_[i] - alpha * a[i]) / f_[i]);
    k_hi = std::min(k_hi, (hi_[i] - alpha * a[i]) / f_[i]);
  }
  const double k = std::max(std::min(F, k_hi), k_lo);
  RotorVector w0 = alpha * a + k * f_;
  // (A5) yaw last, with what is left.
  const RotorVector y = P_.col(3) * u[3];
  double beta = 1.0;
  for (int i = 0; i < n; ++i) {
    if (y[i] > 0.0) beta = std::min(beta, (hi_[i] - w0[i]) / y[i]);
    if (y[i] < 0.0) beta = std::min(beta, (lo_[i] - w0[i]) / y[i]);
  }
  beta = std::max(beta, 0.0);
  out.w_squared = (w0 + beta * y).cwiseMax(lo_).cwiseMin(hi_);  // the clip only absorbs rounding
  out.roll_pitch_scale = alpha;
  out.yaw_scale = beta;
  out.limited = alpha < 1.0 || beta < 1.0 || k != u[0];
  return out;
}

std::vector<RotorSetError> RotorSetErrors(const std::vector<Rotor>& rotors,
                                          const std::string& prefix) {
  std::vector<RotorSetError> errors;
  const std::size_t n = rotors.size();
  if (n < 4 || n > static_cast<std::size_t>(kMaxRotors)) {
    errors.push_back({prefix, "expected 4 to " + std::to_string(kMaxRotors) +
                                  " rotors (thrust, roll, pitch and yaw need 4), got " +
                                  std::to_string(n)});
    return errors;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Rotor& r = rotors[i];
    const std::string at = prefix + "[" + std::to_string(i) + "].";
    auto positive = [&](const char* key, double v) {
      if (!(std::isfinite(v) && v > 0.0)) {
        errors.push_back({at + key, "expected a finite number > 0, got " + FormatNumber(v)});
      }
    };
    if (!(r.position.allFinite() && r.position.norm() <= 1e3)) {
      errors.push_back({at + "position", "expected finite coordinates within 1000 m"});
    }
    if (r.spin != 1 && r.spin != -1) errors.push_back({at + "spin", "expected cw or ccw"});
    positive("lift_coefficient", r.b);
    positive("drag_coefficient", r.c);
    positive("rotor_speed_max", r.w_max);
    if (!(std::isfinite(r.w_min) && r.w_min >= 0.0 && r.w_min < r.w_max)) {
      errors.push_back({at + "rotor_speed_min", "expected a speed >= 0 and below rotor_speed_max = " +
                                                   FormatNumber(r.w_max) + ", got " +
                                                   FormatNumber(r.w_min)});
    }
    if (!(std::isfinite(r.time_constant) && r.time_constant >= 0.0 && r.time_constant <= 10.0)) {
      errors.push_back({at + "motor_time_constant",
                        "expected a time constant in [0, 10] s, got " + FormatNumber(r.time_constant)});
    }
  }
  if (!errors.empty()) return errors;
  const EffectivenessMatrix B = Effectiveness(rotors);
  // Full row rank, judged on B with rows scaled to unit norm (thrust and torque rows differ by
  // orders of magnitude): the smallest singular value against the largest.
  EffectivenessMatrix Bn = B;
  bool zero_row = false;
  for (int r = 0; r < 4; ++r) {
    const double norm = Bn.row(r).norm();
    if (norm > 0.0) Bn.row(r) /= norm;
    zero_row = zero_row || !(norm > 0.0);
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Bn);
  const auto& sv = svd.singularValues();
  constexpr double kRankRel = 1e-9;  // far above rounding (1e-16), far below any real airframe
  if (zero_row || !(sv[3] > kRankRel * sv[0])) {
    errors.push_back({prefix, "the rotors cannot produce independent thrust, roll, pitch and yaw "
                              "torque (the effectiveness matrix is rank deficient): check "
                              "positions and spins"});
    return errors;
  }
  const AllocationMatrix P = PseudoInverse(B);
  for (std::size_t i = 0; i < n; ++i) {
    if (!(P(static_cast<int>(i), 0) > 0.0)) {
      errors.push_back({prefix + "[" + std::to_string(i) + "]",
                        "this rotor gets no share of the collective thrust in the minimum-norm "
                        "allocation: move it or change its spin"});
    }
  }
  if (!errors.empty()) return errors;
  double k_lo = 0.0, k_hi = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    const double f = P(static_cast<int>(i), 0);
    k_lo = std::max(k_lo, rotors[i].w_min * rotors[i].w_min / f);
    k_hi = std::min(k_hi, rotors[i].w_max * rotors[i].w_max / f);
  }
  if (!(k_lo <= k_hi)) {
    errors.push_back({prefix, "no collective thrust keeps every rotor within [rotor_speed_min, "
                              "rotor_speed_max] at zero torque"});
  }
  return errors;
}

}  // namespace quadtune::model
