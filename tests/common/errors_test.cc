#include "common/errors.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace quadtune {
namespace {

TEST(ValidationErrorTest, ToStringHasFileLineColumnKeyAndMessage) {
  const ValidationError e{.file = "p.yaml",
                          .line = 3,
                          .column = 7,
                          .key_path = "airframe.mass",
                          .message = "expected > 0"};
  EXPECT_EQ(e.ToString(), "p.yaml:3:7: airframe.mass: expected > 0");
}

TEST(ValidationErrorTest, ToStringLeavesUnknownPartsOut) {
  EXPECT_EQ((ValidationError{.file = "p.yaml", .line = 3, .message = "m"}).ToString(),
            "p.yaml:3: m");
  EXPECT_EQ((ValidationError{.file = "p.yaml", .message = "m"}).ToString(), "p.yaml: m");
  // A column without a line is meaningless and is dropped with it.
  EXPECT_EQ((ValidationError{.file = "p.yaml", .column = 4, .message = "m"}).ToString(),
            "p.yaml: m");
  EXPECT_EQ((ValidationError{.key_path = "a.b", .message = "m"}).ToString(), "a.b: m");
  EXPECT_EQ((ValidationError{.message = "m"}).ToString(), "m");
}

TEST(InputErrorTest, WhatJoinsAllErrorsOnePerLineAndKeepsThem) {
  const std::vector<ValidationError> errors = {{.key_path = "a", .message = "x"},
                                               {.key_path = "b", .message = "y"}};
  const InputError e(errors);
  EXPECT_STREQ(e.what(), "a: x\nb: y");
  ASSERT_EQ(e.errors().size(), 2u);
  EXPECT_EQ(e.errors()[1].key_path, "b");
}

TEST(InputErrorTest, FromMessageHoldsOneError) {
  const InputError e("bad input");
  EXPECT_STREQ(e.what(), "bad input");
  ASSERT_EQ(e.errors().size(), 1u);
  EXPECT_EQ(e.errors()[0].message, "bad input");
}

TEST(ThrowIfAnyTest, ThrowsOnlyWhenThereAreErrors) {
  EXPECT_NO_THROW(ThrowIfAny({}));
  try {
    ThrowIfAny({{.key_path = "k", .message = "m"}});
    FAIL() << "ThrowIfAny did not throw";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "k: m");
  }
}

}  // namespace
}  // namespace quadtune
