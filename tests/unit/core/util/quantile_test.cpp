#include "core/util/quantile.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

TEST(Quantile, IsTheNearestRankOfTheSortedSamples) {
  std::mt19937_64 rng(test_seed());
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 1 + int(rng() % 100);
    std::vector<double> v(static_cast<std::size_t>(n));
    for (double& x : v) x = std::normal_distribution<double>(0, 1)(rng);
    std::vector<double> sorted = v;
    std::sort(sorted.begin(), sorted.end());
    const double q = std::uniform_real_distribution<double>(0, 1)(rng);
    const long double rank = (long double)q * (n - 1);
    const auto k = std::size_t(std::llround(rank));
    EXPECT_EQ(quantile(v, q), sorted[k]) << "n " << n << " q " << q;
  }
}

TEST(Quantile, EndsAreMinimumAndMaximumAndEmptyIsZero) {
  std::vector<float> v{3, -1, 7, 2};
  EXPECT_EQ(quantile(v, 0.0), -1.0);
  EXPECT_EQ(quantile(v, 1.0), 7.0);
  EXPECT_EQ(quantile(v, 2.0), 7.0) << "q is clamped to [0, 1]";
  std::vector<float> none;
  EXPECT_EQ(quantile(none, 0.5), 0.0);
  EXPECT_EQ(median(std::vector<int>{5, 1, 9}), 5.0);
}

}  // namespace
}  // namespace de
