// ByteWriter/ByteReader (common/bytes.h): every value comes back bit for bit, and bytes that
// do not hold what is read are refused instead of read past their end.
#include "common/bytes.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace quadtune {
namespace {

TEST(Bytes, EveryKindOfValueRoundTripsBitForBit) {
  // A NaN with a payload, -0.0, infinities, the smallest denormal: values that a decimal round
  // trip would lose or merge.
  const double nan_payload = std::bit_cast<double>(std::uint64_t{0x7FF8000000000ABCull});
  const std::vector<double> v = {nan_payload, -0.0, std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::denorm_min(), 1.0 / 3.0};
  const std::string s("a\0b\xff", 4);  // NUL and high bytes inside
  const Eigen::Vector3d e(0.1, -0.0, nan_payload);
  ByteWriter w;
  w.Put(std::int64_t{-7});
  w.Put(true);
  w.Put(v);
  w.Put(s);
  w.Put(e);
  w.Put(std::vector<double>{});
  w.Put(std::string{});

  ByteReader r(w.bytes());
  std::int64_t i = 0;
  bool b = false;
  std::vector<double> v2;
  std::string s2 = "x", empty_s = "x";
  Eigen::Vector3d e2;
  std::vector<double> empty_v = {1.0};
  r.Get(&i);
  r.Get(&b);
  r.Get(&v2);
  r.Get(&s2);
  r.Get(&e2);
  r.Get(&empty_v);
  r.Get(&empty_s);
  r.ExpectEnd();
  EXPECT_EQ(i, -7);
  EXPECT_TRUE(b);
  ASSERT_EQ(v2.size(), v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(v2[k]), std::bit_cast<std::uint64_t>(v[k])) << k;
  }
  EXPECT_EQ(s2, s);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(e2[k]), std::bit_cast<std::uint64_t>(e[k])) << k;
  }
  EXPECT_TRUE(empty_v.empty());
  EXPECT_TRUE(empty_s.empty());
}

TEST(Bytes, BytesThatDoNotHoldWhatIsReadAreRefused) {
  ByteWriter w;
  w.Put(std::vector<double>{1.0, 2.0});
  const std::string full = w.bytes();
  // Cut short inside the values: the length promises 16 bytes that are not there.
  const std::string cut = full.substr(0, full.size() - 1), cut3 = full.substr(0, 3);
  const std::string longer = full + "z";
  ByteReader r1(cut);
  std::vector<double> v;
  EXPECT_THROW(r1.Get(&v), std::logic_error);
  // Cut inside the length itself.
  ByteReader r2(cut3);
  EXPECT_THROW(r2.Get(&v), std::logic_error);
  // A length far beyond the end is refused before anything is allocated.
  ByteWriter huge;
  huge.Put(std::uint64_t{1} << 60);
  ByteReader r3(huge.bytes());
  std::string s;
  EXPECT_THROW(r3.Get(&s), std::logic_error);
  // Bytes left over after everything was read.
  ByteReader r4(longer);
  r4.Get(&v);
  EXPECT_THROW(r4.ExpectEnd(), std::logic_error);
}

}  // namespace
}  // namespace quadtune
