#include "model/airframe.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>

#include "test_utils/paper_problem.h"

namespace quadtune::model {
namespace {

using ::testing::HasSubstr;

std::vector<std::string> KeyPaths(const std::vector<ValidationError>& errors) {
  std::vector<std::string> keys;
  for (const auto& e : errors) keys.push_back(e.key_path);
  return keys;
}

TEST(AirframeTest, DefaultAndPaperAirframesAreValid) {
  EXPECT_TRUE(Airframe{}.Validate().empty());
  EXPECT_TRUE(quadtune::testing::PaperAirframe().Validate("airframe.").empty());
}

TEST(AirframeTest, HoverAndMaxThrust) {
  Airframe a;
  a.m = 2.0;
  a.g = 9.5;
  a.b = 1e-5;
  a.w_max = 1000.0;
  EXPECT_DOUBLE_EQ(a.HoverThrust(), 19.0);
  EXPECT_DOUBLE_EQ(a.MaxThrust(), 40.0);
}

struct BadField {
  std::string key;
  std::function<void(Airframe*)> spoil;
};

TEST(AirframeTest, ValidateNamesEachBadField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadField> cases = {
      {"airframe.mass", [](Airframe* a) { a->m = 0.0; }},
      {"airframe.mass", [&](Airframe* a) { a->m = nan; }},
      {"airframe.inertia[0]", [](Airframe* a) { a->J[0] = -0.1; }},
      {"airframe.inertia[1]", [&](Airframe* a) { a->J[1] = nan; }},
      {"airframe.inertia[2]", [&](Airframe* a) { a->J[2] = inf; }},
      {"airframe.gravity", [](Airframe* a) { a->g = -9.8; }},
      {"airframe.arm_length", [](Airframe* a) { a->l = 0.0; }},
      {"airframe.lift_coefficient", [](Airframe* a) { a->b = -1e-5; }},
      {"airframe.drag_coefficient", [](Airframe* a) { a->c = 0.0; }},
      {"airframe.rotor_speed_max", [](Airframe* a) { a->w_max = -1.0; }},
  };
  for (const auto& c : cases) {
    Airframe a = quadtune::testing::PaperAirframe();
    c.spoil(&a);
    const auto errors = a.Validate("airframe.");
    ASSERT_EQ(errors.size(), 1u) << c.key;
    EXPECT_EQ(errors[0].key_path, c.key);
    EXPECT_THAT(errors[0].message, HasSubstr("> 0"));
  }
}

TEST(AirframeTest, ValidateReportsEveryBadFieldAtOnce) {
  Airframe a;
  a.m = -1.0;
  a.J[1] = 0.0;
  a.w_max = 0.0;
  EXPECT_EQ(KeyPaths(a.Validate()),
            (std::vector<std::string>{"mass", "inertia[1]", "rotor_speed_max"}));
}

TEST(AirframeTest, RotorLimitBelowHoverIsRejected) {
  Airframe a = quadtune::testing::PaperAirframe();
  // 4 b w^2 = m g at w = sqrt(m g / 4 b); just below it cannot lift the vehicle.
  const double w_hover = std::sqrt(a.m * a.g / (4.0 * a.b));
  a.w_max = 0.99 * w_hover;
  auto errors = a.Validate("airframe.");
  ASSERT_EQ(errors.size(), 1u);
  EXPECT_EQ(errors[0].key_path, "airframe.rotor_speed_max");
  EXPECT_THAT(errors[0].message, HasSubstr("below hover"));
  a.w_max = 1.01 * w_hover;
  EXPECT_TRUE(a.Validate().empty());
}

}  // namespace
}  // namespace quadtune::model
