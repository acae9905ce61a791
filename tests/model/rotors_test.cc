// Rotor geometry and allocation (model/rotors.h): every preset's effectiveness matrix against
// one written out by hand, allocation that returns the command exactly when nothing saturates,
// and desaturation that never leaves a limit and keeps the stated priority.
#include "model/rotors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "model/airframe.h"
#include "model/mixer.h"
#include "test_utils/matrices_near.h"

namespace quadtune::model {
namespace {

using quadtune::testing::MatricesNear;

/// cos and sin of the preset angles against the square roots written below: a few ulp of
/// l b (<= 1e-5 here), so 1e-18 absolute is 1e-13 relative to the entries.
constexpr double kPresetAbsTol = 1e-18;
/// B P = I and allocation round trips: P comes from a 4 x 4 inverse of B B' whose condition
/// number is about (b / (l b))^2 ~ 1e2..1e4 here; 1e-10 relative leaves room for that and
/// is far below any realised difference a test looks for (>= 1e-3 relative).
constexpr double kAllocationRelTol = 1e-10;

Rotor Each() {
  Rotor r;
  r.b = 1.2e-5;
  r.c = 2.0e-7;
  r.w_min = 0.0;
  r.w_max = 1200.0;
  return r;
}

EffectivenessMatrix HandMatrix(const std::vector<std::pair<double, double>>& xy,
                               const std::vector<int>& spin, double b, double c) {
  EffectivenessMatrix B(4, static_cast<int>(xy.size()));
  for (std::size_t i = 0; i < xy.size(); ++i) {
    B.col(static_cast<int>(i)) << b, b * xy[i].second, -b * xy[i].first, spin[i] * c;
  }
  return B;
}

TEST(RotorPresets, QuadPlusIsThePapersMixerBitForBit) {
  Airframe a;
  a.l = 0.315;
  a.b = 5e-5;
  a.c = 4.002e-8;
  a.w_max = 900.0;
  const EffectivenessMatrix B = Effectiveness(a.Rotors());
  ASSERT_EQ(B.cols(), 4);
  EXPECT_TRUE(MatricesNear(B, MixerMatrix(a), 0.0));
}

TEST(RotorPresets, QuadXByHand) {
  const double l = 0.25, h = l / std::sqrt(2.0);
  const Rotor e = Each();
  // Front-left, rear-left, rear-right, front-right; diagonal pairs turn the same way.
  const EffectivenessMatrix hand =
      HandMatrix({{h, h}, {-h, h}, {-h, -h}, {h, -h}}, {-1, 1, -1, 1}, e.b, e.c);
  EXPECT_TRUE(MatricesNear(Effectiveness(PresetRotors(RotorLayout::kQuadX, l, e)), hand,
                           kPresetAbsTol));
}

TEST(RotorPresets, HexaXByHand) {
  const double l = 0.5, s3 = std::sqrt(3.0) / 2.0;
  const Rotor e = Each();
  const EffectivenessMatrix hand = HandMatrix(
      {{l * s3, l * 0.5}, {0.0, l}, {-l * s3, l * 0.5}, {-l * s3, -l * 0.5}, {0.0, -l},
       {l * s3, -l * 0.5}},
      {-1, 1, -1, 1, -1, 1}, e.b, e.c);
  EXPECT_TRUE(MatricesNear(Effectiveness(PresetRotors(RotorLayout::kHexaX, l, e)), hand,
                           kPresetAbsTol));
}

TEST(RotorPresets, OctaXByHand) {
  const double l = 0.6;
  const double c1 = std::sqrt(2.0 + std::sqrt(2.0)) / 2.0;  // cos 22.5 deg
  const double s1 = std::sqrt(2.0 - std::sqrt(2.0)) / 2.0;  // sin 22.5 deg
  const Rotor e = Each();
  const EffectivenessMatrix hand = HandMatrix(
      {{l * c1, l * s1}, {l * s1, l * c1}, {-l * s1, l * c1}, {-l * c1, l * s1},
       {-l * c1, -l * s1}, {-l * s1, -l * c1}, {l * s1, -l * c1}, {l * c1, -l * s1}},
      {-1, 1, -1, 1, -1, 1, -1, 1}, e.b, e.c);
  EXPECT_TRUE(MatricesNear(Effectiveness(PresetRotors(RotorLayout::kOctaX, l, e)), hand,
                           kPresetAbsTol));
}

class AllocatorTest : public ::testing::TestWithParam<RotorLayout> {
 protected:
  Allocator Make() const { return Allocator(PresetRotors(GetParam(), 0.3, Each())); }
  /// Hover-ish thrust of this layout: half of what the rotors can give.
  static double MidThrust(const Allocator& a) { return 0.5 * a.B().row(0).dot(a.upper().transpose()); }
};

TEST_P(AllocatorTest, PseudoInverseIsARightInverse) {
  const Allocator a = Make();
  const Eigen::Matrix4d BP = a.B() * a.P();
  EXPECT_TRUE(MatricesNear(BP, Eigen::Matrix4d::Identity(), kAllocationRelTol));
}

TEST_P(AllocatorTest, FlyableCommandsAreRealisedExactly) {
  const Allocator a = Make();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double F0 = MidThrust(a);
  int flyable = 0;
  for (int trial = 0; trial < 200; ++trial) {
    // Small torques around mid thrust: most of these are inside the limits.
    const Eigen::Vector4d u(F0 * (1.0 + 0.3 * unit(rng)), 0.05 * F0 * 0.3 * unit(rng),
                            0.05 * F0 * 0.3 * unit(rng), 0.05 * F0 * 0.02 * unit(rng));
    const RotorVector free = a.Unconstrained(u);
    const bool inside = (free.array() >= a.lower().array()).all() &&
                        (free.array() <= a.upper().array()).all();
    if (!inside) continue;
    ++flyable;
    const Allocation al = a.Allocate(u);
    EXPECT_FALSE(al.limited);
    EXPECT_EQ(al.roll_pitch_scale, 1.0);
    EXPECT_EQ(al.yaw_scale, 1.0);
    const Eigen::Vector4d back = a.Realise(al.w_squared);
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(back[i], u[i], kAllocationRelTol * F0) << "trial " << trial << " row " << i;
    }
  }
  EXPECT_GT(flyable, 100);  // the test must exercise the flyable case, not skip it
}

TEST_P(AllocatorTest, NeverLeavesALimit) {
  const Allocator a = Make();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const double F0 = MidThrust(a);
  for (int trial = 0; trial < 500; ++trial) {
    // Anything, up to three times what the rotors can do, negative thrust included.
    const Eigen::Vector4d u(3.0 * F0 * unit(rng), F0 * unit(rng), F0 * unit(rng),
                            0.05 * F0 * unit(rng));
    const Allocation al = a.Allocate(u);
    EXPECT_TRUE((al.w_squared.array() >= a.lower().array()).all()) << "trial " << trial;
    EXPECT_TRUE((al.w_squared.array() <= a.upper().array()).all()) << "trial " << trial;
    EXPECT_GE(al.roll_pitch_scale, 0.0);
    EXPECT_LE(al.roll_pitch_scale, 1.0);
    EXPECT_GE(al.yaw_scale, 0.0);
    EXPECT_LE(al.yaw_scale, 1.0);
    // What is realised is the command with roll and pitch scaled together and yaw scaled: the
    // direction of the roll-pitch torque is kept.
    const Eigen::Vector4d r = a.Realise(al.w_squared);
    const double scale_tol = kAllocationRelTol * F0;
    EXPECT_NEAR(r[1], al.roll_pitch_scale * u[1], scale_tol) << "trial " << trial;
    EXPECT_NEAR(r[2], al.roll_pitch_scale * u[2], scale_tol) << "trial " << trial;
    EXPECT_NEAR(r[3], al.yaw_scale * u[3], scale_tol) << "trial " << trial;
  }
}

TEST_P(AllocatorTest, YawGivesWayBeforeThrustAndRollPitch) {
  const Allocator a = Make();
  const double F0 = MidThrust(a);
  // A flyable roll and thrust with a yaw torque far beyond what the drag torques can give.
  const Eigen::Vector4d u(F0, 0.02 * F0 * 0.3, 0.0, 10.0 * F0);
  const Allocation al = a.Allocate(u);
  const Eigen::Vector4d r = a.Realise(al.w_squared);
  EXPECT_TRUE(al.limited);
  EXPECT_EQ(al.roll_pitch_scale, 1.0);
  EXPECT_LT(al.yaw_scale, 1.0);
  EXPECT_GT(al.yaw_scale, 0.0);
  EXPECT_NEAR(r[0], u[0], kAllocationRelTol * F0);
  EXPECT_NEAR(r[1], u[1], kAllocationRelTol * F0);
  // And the yaw kept is the most the limits allow: some rotor sits at a limit.
  const bool at_limit = ((al.w_squared - a.upper()).cwiseAbs().array() <= 1e-9 * a.upper().array()).any() ||
                        ((al.w_squared - a.lower()).cwiseAbs().array() <= 1e-9 * a.upper().array()).any();
  EXPECT_TRUE(at_limit);
}

TEST_P(AllocatorTest, ThrustGivesWayBeforeRollPitch) {
  const Allocator a = Make();
  const double F_max = a.B().row(0).dot(a.upper().transpose());
  // Full thrust with a roll torque: roll is kept, thrust drops to make room for it.
  const double roll = 0.1 * F_max * 0.3;
  const Eigen::Vector4d u(F_max, roll, 0.0, 0.0);
  const Allocation al = a.Allocate(u);
  const Eigen::Vector4d r = a.Realise(al.w_squared);
  EXPECT_TRUE(al.limited);
  EXPECT_EQ(al.roll_pitch_scale, 1.0);
  EXPECT_NEAR(r[1], roll, kAllocationRelTol * F_max);
  EXPECT_LT(r[0], F_max * (1.0 - 1e-3));
  // A roll torque no thrust can carry is scaled down, and thrust stays flyable.
  const Eigen::Vector4d v(0.5 * F_max, 10.0 * F_max, 5.0 * F_max, 0.0);
  const Allocation bl = a.Allocate(v);
  EXPECT_LT(bl.roll_pitch_scale, 1.0);
  EXPECT_GT(bl.roll_pitch_scale, 0.0);
}

TEST_P(AllocatorTest, ThrustIsNeverRaisedToMakeRoomForRollPitch) {
  // Low thrust with a roll torque that needs some rotor below zero: roll is scaled down and the
  // thrust stays at the command (raising it would feed a saturated torque demand into thrust).
  const Allocator a = Make();
  const double F0 = MidThrust(a);
  const Eigen::Vector4d u(0.2 * F0, 0.5 * F0, -0.3 * F0, 0.0);
  const Allocation al = a.Allocate(u);
  const Eigen::Vector4d r = a.Realise(al.w_squared);
  EXPECT_TRUE(al.limited);
  EXPECT_LT(al.roll_pitch_scale, 1.0);
  EXPECT_NEAR(r[0], u[0], kAllocationRelTol * F0);
  // A negative thrust command is flown as the least the rotors give (zero here).
  const Allocation bl = a.Allocate(Eigen::Vector4d(-F0, 0.1 * F0, 0.0, 0.0));
  EXPECT_NEAR(a.Realise(bl.w_squared)[0], 0.0, kAllocationRelTol * F0);
  EXPECT_EQ(bl.roll_pitch_scale, 0.0);
}

TEST_P(AllocatorTest, ThrustAboveWhatTheRotorsGiveIsClampedToIt) {
  const Allocator a = Make();
  const double F_max = a.B().row(0).dot(a.upper().transpose());
  const Allocation al = a.Allocate(Eigen::Vector4d(2.0 * F_max, 0.0, 0.0, 0.0));
  EXPECT_NEAR(a.Realise(al.w_squared)[0], F_max, kAllocationRelTol * F_max);
  const Allocation bl = a.Allocate(Eigen::Vector4d(-F_max, 0.0, 0.0, 0.0));
  EXPECT_NEAR(a.Realise(bl.w_squared)[0], 0.0, kAllocationRelTol * F_max);
}

INSTANTIATE_TEST_SUITE_P(Presets, AllocatorTest,
                         ::testing::Values(RotorLayout::kQuadPlus, RotorLayout::kQuadX,
                                           RotorLayout::kHexaX, RotorLayout::kOctaX),
                         [](const auto& p) { return std::string(ToString(p.param)); });

TEST(AllocatorIdle, AnIdleSpeedIsALowerLimitTheAllocationKeeps) {
  Rotor e = Each();
  e.w_min = 300.0;
  const Allocator a(PresetRotors(RotorLayout::kQuadX, 0.3, e));
  const Allocation al = a.Allocate(Eigen::Vector4d(0.0, 0.0, 0.0, 0.0));
  for (int i = 0; i < a.size(); ++i) EXPECT_GE(al.w_squared[i], 300.0 * 300.0);
  EXPECT_TRUE(al.limited);
}

TEST(RotorSetErrors, RefusesSetsThatCannotFly) {
  const Rotor e = Each();
  std::vector<Rotor> three = PresetRotors(RotorLayout::kQuadX, 0.3, e);
  three.pop_back();
  EXPECT_FALSE(RotorSetErrors(three, "airframe.rotors").empty());
  // Every rotor on the x axis: no roll torque.
  std::vector<Rotor> line = PresetRotors(RotorLayout::kQuadX, 0.3, e);
  for (std::size_t i = 0; i < line.size(); ++i) line[i].position = Eigen::Vector2d(0.1 * (i + 1.0), 0.0);
  const auto rank = RotorSetErrors(line, "airframe.rotors");
  ASSERT_FALSE(rank.empty());
  EXPECT_NE(rank[0].message.find("rank deficient"), std::string::npos) << rank[0].message;
  // Every rotor turning the same way: no yaw torque.
  std::vector<Rotor> same = PresetRotors(RotorLayout::kQuadX, 0.3, e);
  for (Rotor& r : same) r.spin = 1;
  EXPECT_FALSE(RotorSetErrors(same, "airframe.rotors").empty());
  // A bad field is named.
  std::vector<Rotor> bad = PresetRotors(RotorLayout::kQuadX, 0.3, e);
  bad[2].b = -1.0;
  const auto field = RotorSetErrors(bad, "airframe.rotors");
  ASSERT_EQ(field.size(), 1U);
  EXPECT_EQ(field[0].key_path, "airframe.rotors[2].lift_coefficient");
  // And the presets pass.
  for (RotorLayout l : {RotorLayout::kQuadPlus, RotorLayout::kQuadX, RotorLayout::kHexaX,
                        RotorLayout::kOctaX}) {
    EXPECT_TRUE(RotorSetErrors(PresetRotors(l, 0.3, e), "r").empty()) << ToString(l);
  }
}

TEST(AirframeRotors, IdleTooHighForHoverIsRefused) {
  Airframe a;
  a.m = 1.0;
  a.b = 1e-5;
  a.w_max = 1000.0;
  a.w_min = 900.0;  // 4 b w_min^2 = 32 N > m g
  a.layout = RotorLayout::kQuadX;
  const auto errors = a.Validate("airframe.");
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].key_path, "airframe.rotor_speed_min");
}

TEST(AirframeRotors, ARotorTooWeakForHoverWhereItSitsIsRefused) {
  // Enough thrust in all, but one rotor far out on an arm gets more than its share of hover in
  // the minimum-norm allocation and would have to turn past its top speed.
  Airframe a;
  a.m = 1.0;
  a.layout = RotorLayout::kCustom;
  Rotor e = Each();  // 4 b w_max^2 = 69 N against m g = 9.81 N
  a.custom_rotors = PresetRotors(RotorLayout::kQuadX, 0.3, e);
  ASSERT_TRUE(a.Validate("airframe.").empty());
  a.custom_rotors[0].w_max = 200.0;  // its share of hover needs about 450 rad/s
  const auto errors = a.Validate("airframe.");
  ASSERT_FALSE(errors.empty());
  EXPECT_EQ(errors[0].key_path, "airframe.rotors");
  EXPECT_NE(errors[0].message.find("above its fastest speed"), std::string::npos) << errors[0].message;
}

TEST(AirframeRotors, MaxThrustSumsEveryRotor) {
  Airframe a;
  a.b = 1e-5;
  a.w_max = 1000.0;
  a.layout = RotorLayout::kHexaX;
  EXPECT_DOUBLE_EQ(a.MaxThrust(), 6.0 * 1e-5 * 1e6);
  a.layout = RotorLayout::kCustom;
  a.custom_rotors = PresetRotors(RotorLayout::kOctaX, 0.4, Each());
  EXPECT_DOUBLE_EQ(a.MaxThrust(), 8.0 * Each().b * Each().w_max * Each().w_max);
}

}  // namespace
}  // namespace quadtune::model
