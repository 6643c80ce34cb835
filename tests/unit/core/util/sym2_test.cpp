#include "core/util/sym2.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

// Long-double residual |M v − λ v| / max|λ| of an eigenpair, v = (cos θ, sin θ).
long double residual(const Sym2<double>& m, long double lambda, long double theta) {
  const long double c = std::cos(theta), s = std::sin(theta);
  const long double rx = (long double)m.a * c + (long double)m.b * s - lambda * c;
  const long double ry = (long double)m.b * c + (long double)m.c * s - lambda * s;
  return std::sqrt(rx * rx + ry * ry);
}

void expect_eigenpairs(const Sym2<double>& m) {
  const Eigen2 e = eigen(m);
  // Relative to the larger eigenvalue (the zero matrix: absolute).
  const long double scale = std::max({std::fabs((long double)e.large), std::fabs((long double)e.small), 1e-300L});
  EXPECT_GE(e.large, e.small);
  EXPECT_LE(residual(m, e.large, e.theta) / scale, 1e-14L) << m.a << " " << m.b << " " << m.c;
  EXPECT_LE(residual(m, e.small, e.theta + std::numbers::pi_v<long double> / 2) / scale, 1e-14L);
  // Invariants in long double: trace and determinant.
  const long double tr = (long double)m.a + m.c, det = (long double)m.a * m.c - (long double)m.b * m.b;
  EXPECT_LE(std::fabs((long double)e.large + e.small - tr), 1e-14L * scale);
  EXPECT_LE(std::fabs((long double)e.large * e.small - det), 1e-13L * scale * scale);
}

TEST(Eigen2, RandomFormsAgainstALongDoubleResidual) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 10000; ++i) {
    const double s = std::pow(10.0, 6 * u(rng));
    expect_eigenpairs({s * u(rng), s * u(rng), s * u(rng)});
  }
}

TEST(Eigen2, ExtremeCases) {
  expect_eigenpairs({1, 0, 1});       // isotropic: any direction
  expect_eigenpairs({1e8, 0, 1e-8});  // axis-aligned, ratio 1e16
  expect_eigenpairs({1e-8, 0, 1e8});
  expect_eigenpairs({1, 1e-300, 1});          // a tiny coupling decides the axes
  expect_eigenpairs({1e4, 1e4 - 1e-4, 1e4});  // nearly singular
  expect_eigenpairs({0, 0, 0});
  const Eigen2 e = eigen(Sym2<double>{4, 0, 1});
  EXPECT_EQ(e.large, 4);
  EXPECT_EQ(e.small, 1);
  EXPECT_EQ(e.theta, 0);
}

}  // namespace
}  // namespace de
