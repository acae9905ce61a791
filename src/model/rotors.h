// Rotor geometry and control allocation (docs/actuation.md). The paper's plant takes the
// controller's collective thrust and torque exactly (`actuation: ideal`). A real multirotor has
// n rotors, each giving thrust b w^2 along the body z axis and drag torque c w^2 about it:
//
//   [F, tau_x, tau_y, tau_z]' = B [w_1^2 .. w_n^2]',
//   column i of B = [b_i, b_i y_i, -b_i x_i, s_i c_i]'                       (A1)
//
// with (x_i, y_i) the rotor's position in the body frame and s_i = +1 for a rotor turning
// clockwise seen from above (its reaction torque on the body is +c w^2 about body z), -1 for
// counter-clockwise. The "+" preset reproduces the paper's mixer (3) exactly.
//
// Allocation (`actuation: rotors`): w^2 = P [F, tau] with P = B' (B B')^-1 (minimum norm, (A2)),
// then desaturation into [w_min^2, w_max^2] in the priority roll and pitch torque first, then
// thrust (lowered only), then yaw (A3)-(A5).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace quadtune::model {

/// Largest rotor count an airframe may declare (octo-X has 8; coaxial X8 and dodeca fit too).
inline constexpr int kMaxRotors = 12;
/// One number per rotor (squared speeds, speeds, usages): fixed capacity, no allocation.
using RotorVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRotors, 1>;
/// B of (A1): 4 x n.
using EffectivenessMatrix = Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, kMaxRotors>;
/// P of (A2): n x 4.
using AllocationMatrix = Eigen::Matrix<double, Eigen::Dynamic, 4, 0, kMaxRotors, 4>;

/// One rotor: where it sits, which way it turns, what it gives and how fast it can turn.
struct Rotor {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [x, y] in the body frame [m].
  int spin = 1;             ///< +1 clockwise seen from above (yaw torque +c w^2), -1 counter.
  double b = 1e-5;          ///< Lift coefficient [N s^2/rad^2], > 0.
  double c = 1e-7;          ///< Drag-torque coefficient [N m s^2/rad^2], > 0.
  double w_min = 0.0;       ///< Slowest speed [rad/s], >= 0 (idle of a spinning ESC).
  double w_max = 1000.0;    ///< Fastest speed [rad/s], > w_min.
  double time_constant = 0.0;  ///< First-order motor lag T [s] on the speed, >= 0 (0: none).

  bool operator==(const Rotor&) const = default;
};

/// The named layouts; kCustom means an explicit list of rotors.
enum class RotorLayout { kQuadPlus, kQuadX, kHexaX, kOctaX, kCustom };

/// "quad_plus", "quad_x", "hexa_x", "octa_x", "custom".
[[nodiscard]] std::string_view ToString(RotorLayout layout);
/// Inverse of ToString; false for an unknown name.
[[nodiscard]] bool ParseRotorLayout(std::string_view name, RotorLayout* layout);

/// The rotors of a preset with arm length l, every rotor with the same coefficients and limits.
///   quad_plus: rotor i at angle -(i - 1) 90 deg from +x (front, right, back, left with y to the
///              left), spins -, +, -, +: the order and signs of the paper's mixer (3).
///   quad_x:    rotors at 45, 135, 225, 315 deg (front-left, rear-left, rear-right,
///              front-right), spins -, +, -, + (diagonal pairs turn the same way).
///   hexa_x:    rotors at 30 + 60 k deg, k = 0..5, spins alternating starting with -.
///   octa_x:    rotors at 22.5 + 45 k deg, k = 0..7, spins alternating starting with -.
/// @pre layout != kCustom.
[[nodiscard]] std::vector<Rotor> PresetRotors(RotorLayout layout, double l, const Rotor& each);

/// B of (A1).
[[nodiscard]] EffectivenessMatrix Effectiveness(const std::vector<Rotor>& rotors);

/// What the allocator made of one command.
struct Allocation {
  RotorVector w_squared;   ///< Squared speeds within [w_min^2, w_max^2] [rad^2/s^2].
  double roll_pitch_scale = 1.0;  ///< alpha of (A3): share of the roll and pitch torque kept.
  double yaw_scale = 1.0;         ///< beta of (A5): share of the yaw torque kept.
  bool limited = false;  ///< The command was not flyable as given (some rotor at a limit).
};

/// Allocation of (F, tau) to squared rotor speeds, with a fixed desaturation priority.
class Allocator {
 public:
  /// @pre rotors is a valid set (RotorSetErrors() empty).
  explicit Allocator(std::vector<Rotor> rotors);

  [[nodiscard]] int size() const { return static_cast<int>(rotors_.size()); }
  [[nodiscard]] const std::vector<Rotor>& rotors() const { return rotors_; }
  [[nodiscard]] const EffectivenessMatrix& B() const { return B_; }
  [[nodiscard]] const AllocationMatrix& P() const { return P_; }
  [[nodiscard]] const RotorVector& lower() const { return lo_; }  ///< w_min^2.
  [[nodiscard]] const RotorVector& upper() const { return hi_; }  ///< w_max^2.

  /// P u of (A2), unclipped: what the command asks of each rotor (may leave the limits).
  [[nodiscard]] RotorVector Unconstrained(const Eigen::Vector4d& u) const { return P_ * u; }

  /// Desaturated allocation (A3)-(A5). u = [F, tau_x, tau_y, tau_z].
  ///   0. F is clamped to the thrusts the rotors give at zero torque;
  ///   1. roll and pitch: a = P [0, tau_x, tau_y, 0]; alpha in [0, 1] the largest for which some
  ///      thrust k <= F keeps alpha a + k f within the limits, f = P e_F (the collective
  ///      direction): thrust may be lowered to keep roll and pitch, never raised (PX4's
  ///      allocation with airmode off);
  ///   2. thrust: k = F, lowered to the largest such k at alpha;
  ///   3. yaw: y = P [0, 0, 0, tau_z]; beta in [0, 1] the largest keeping alpha a + k f + beta y
  ///      within the limits (yaw never moves thrust or roll and pitch).
  /// B w^2 = [k, alpha tau_x, alpha tau_y, beta tau_z] up to rounding: nothing saturates means
  /// alpha = beta = 1, k = F and B w^2 = u.
  [[nodiscard]] Allocation Allocate(const Eigen::Vector4d& u) const;

  /// B w^2: the thrust and torques that squared speeds produce (A1).
  [[nodiscard]] Eigen::Vector4d Realise(const RotorVector& w_squared) const { return B_ * w_squared; }

 private:
  std::vector<Rotor> rotors_;
  EffectivenessMatrix B_;
  AllocationMatrix P_;
  RotorVector lo_, hi_;
  RotorVector f_;  // P e_F, every entry > 0
};

/// Every reason a rotor set cannot be flown, each naming its field under `prefix`
/// ("airframe.rotors[2].b"): fewer than 4 or more than kMaxRotors rotors, ranges, a B without
/// full row rank (no independent roll, pitch and yaw), a rotor the collective thrust does not
/// use (P e_F <= 0), and limits under which no thrust in [0, sum b w_max^2] keeps every rotor
/// within its limits at zero torque.
struct RotorSetError {
  std::string key_path;
  std::string message;
};
[[nodiscard]] std::vector<RotorSetError> RotorSetErrors(const std::vector<Rotor>& rotors,
                                                        const std::string& prefix);

/// First-order motor lag on the speed, w' = (w_cmd - w) / T    (A6)
/// exact over a step h with w_cmd held: w(t + h) = w_cmd + (w(t) - w_cmd) exp(-h / T).
[[nodiscard]] inline double MotorLagDerivative(double w, double w_cmd, double T) {
  return (w_cmd - w) / T;
}

}  // namespace quadtune::model
