#include "core/util/random.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // SplitMix64 seeded with 0: its first outputs (Steele, Lea and Flood's reference code).
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);
  EXPECT_EQ(splitmix64(kGoldenGamma), 0x6E789E6AA1B965F4ull);
}

TEST(CounterRandom, DependsOnlyOnItsCounters) {
  const std::uint64_t seed = test_seed();
  CounterRandom a(seed, 3, 77), b(seed, 3, 77), c(seed, 3, 78), d(seed + 1, 3, 77);
  const float first = a.next_float();
  EXPECT_EQ(first, b.next_float());
  EXPECT_NE(first, c.next_float());
  EXPECT_NE(first, d.next_float());
}

TEST(CounterRandom, IsUniformInTheUnitInterval) {
  CounterRandom r(test_seed(), 0, 0);
  constexpr int n = 200000;
  double sum = 0, sq = 0;
  for (int i = 0; i < n; ++i) {
    const float x = r.next_float();
    ASSERT_GE(x, 0.0f);
    ASSERT_LT(x, 1.0f);
    sum += x;
    sq += double(x) * x;
  }
  // Mean 1/2 and variance 1/12, each within 5 standard errors.
  EXPECT_NEAR(sum / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sq / n - (sum / n) * (sum / n), 1.0 / 12, 5 * std::sqrt(1.0 / 180 / n));
}

TEST(UnitDouble, CoversTheHalfOpenInterval) {
  EXPECT_EQ(unit_double(0), 0.0);
  EXPECT_LT(unit_double(~0ull), 1.0);
  EXPECT_EQ(unit_float(~0ull), 1.0f - 1.0f / 16777216.0f);
}

}  // namespace
}  // namespace de
