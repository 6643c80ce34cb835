// The polynomial solvers against roots known by construction (coefficients expanded in long
// double from chosen roots), on fresh random inputs plus the degenerate cases.
#include "core/geometry/cubic_solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

struct Cubic {
  double a3, a2, a1, a0;
};

// a·(x − r0)(x − r1)(x − r2), expanded in long double, rounded once to double.
Cubic from_roots(long double a, long double r0, long double r1, long double r2) {
  return {double(a), double(-a * (r0 + r1 + r2)), double(a * (r0 * r1 + r1 * r2 + r0 * r2)), double(-a * r0 * r1 * r2)};
}

TEST(QuadraticSolver, NoCancellationForTinyRoot) {
  // x² − (1e8 + 1e-8) x + 1 = 0 has roots 1e-8 and 1e8; the textbook formula loses the small one.
  double r[2];
  ASSERT_EQ(solve_quadratic(1.0, -(1e8 + 1e-8), 1.0, r), 2);
  EXPECT_NEAR(r[0], 1e-8, 1e-22);
  EXPECT_NEAR(r[1], 1e8, 1e-6);
}

// The half form the kernel's quadrics use (a·x² + 2h·x + c), against long double on fresh
// random inputs over twelve decades, and the same roots as the full form.
TEST(QuadraticSolver, HalfFormAgreesWithLongDoubleAndTheFullForm) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> mantissa(-1, 1), decade(-6, 6);
  double worst = 0;
  int solved = 0;
  for (int i = 0; i < 100000; ++i) {
    const double a = mantissa(rng) * std::pow(10.0, decade(rng)), h = mantissa(rng) * std::pow(10.0, decade(rng)),
                 c = mantissa(rng) * std::pow(10.0, decade(rng));
    double r[2], full[2];
    const int n = solve_half_quadratic(a, h, c, r);
    ASSERT_EQ(n, solve_quadratic(a, 2 * h, c, full));
    const long double disc = (long double)h * h - (long double)a * c;
    ASSERT_EQ(n == 2, disc >= 0) << a << " " << h << " " << c;
    if (n == 0) continue;
    ++solved;
    EXPECT_EQ(r[0], full[0]);
    EXPECT_EQ(r[1], full[1]);
    const long double s = std::sqrt(disc), q = -(h + (h < 0 ? -s : s));
    long double lo = q / a, hi = q != 0 ? c / q : lo;
    if (lo > hi) std::swap(lo, hi);
    for (const auto& [got, want] : {std::pair{r[0], lo}, std::pair{r[1], hi}})
      if (want != 0) worst = std::max(worst, double(std::fabs((got - want) / want)));
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_error", text);
  EXPECT_GT(solved, 30000);
  EXPECT_LT(worst, 1e-14);
}

TEST(QuadraticSolver, DegreesDrop) {
  double r[2];
  EXPECT_EQ(solve_quadratic(0.0, 2.0, -4.0, r), 1);
  EXPECT_DOUBLE_EQ(r[0], 2.0);
  EXPECT_EQ(solve_quadratic(0.0, 0.0, 1.0, r), 0);
  EXPECT_EQ(solve_quadratic(1.0, 0.0, 1.0, r), 0);
}

TEST(CubicBlinn, ThreeSeparatedRootsOnFreshRandomInputs) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(-10, 10), scale(-3, 3);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    double r0 = u(rng), r1 = u(rng), r2 = u(rng);
    if (std::fabs(r0 - r1) < 0.1 || std::fabs(r1 - r2) < 0.1 || std::fabs(r0 - r2) < 0.1) continue;
    const Cubic c = from_roots(std::pow(10.0, scale(rng)), r0, r1, r2);
    double r[3];
    ASSERT_EQ(solve_cubic_blinn(c.a3, c.a2, c.a1, c.a0, r), 3) << r0 << " " << r1 << " " << r2;
    double want[3] = {r0, r1, r2};
    std::sort(want, want + 3);
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(r[k] - want[k]) / 10);
  }
  EXPECT_LT(worst, 1e-11) << "largest root error relative to the root range";
}

TEST(CubicBlinn, OneRealRoot) {
  std::mt19937_64 rng(test_seed() + 1);
  std::uniform_real_distribution<double> u(-10, 10), pos(0.1, 10);
  for (int i = 0; i < 100000; ++i) {
    // (x − r)(x² + p x + q) with p² < 4q.
    const long double r = u(rng), p = u(rng), q = p * p / 4 + pos(rng);
    const Cubic c{1.0, double(p - r), double(q - r * p), double(-r * q)};
    double roots[3];
    ASSERT_EQ(solve_cubic_blinn(c.a3, c.a2, c.a1, c.a0, roots), 1);
    EXPECT_NEAR(polish_cubic_root(c.a3, c.a2, c.a1, c.a0, roots[0]), double(r), 1e-9 * (1 + std::fabs(double(r))));
  }
}

TEST(CubicBlinn, RootsSpanningTwelveOrders) {
  const Cubic c = from_roots(1.0L, 1e-6L, 1.0L, 1e6L);
  double r[3];
  ASSERT_EQ(solve_cubic_blinn(c.a3, c.a2, c.a1, c.a0, r), 3);
  EXPECT_NEAR(r[0], 1e-6, 1e-6 * 1e-9);
  EXPECT_NEAR(r[1], 1.0, 1e-9);
  EXPECT_NEAR(r[2], 1e6, 1e6 * 1e-12);
}

TEST(CubicBlinn, MultipleRoots) {
  double r[3];
  const Cubic triple = from_roots(2.0L, 1.5L, 1.5L, 1.5L);
  ASSERT_EQ(solve_cubic_blinn(triple.a3, triple.a2, triple.a1, triple.a0, r), 3);
  for (double x : r) EXPECT_NEAR(x, 1.5, 1e-5);
  const Cubic dbl = from_roots(1.0L, -2.0L, 3.0L, 3.0L);
  const int n = solve_cubic_blinn(dbl.a3, dbl.a2, dbl.a1, dbl.a0, r);
  ASSERT_GE(n, 1);
  EXPECT_NEAR(r[0], -2.0, 1e-9);
  if (n == 3) {
    EXPECT_NEAR(r[1], 3.0, 1e-6);
    EXPECT_NEAR(r[2], 3.0, 1e-6);
  }
}

TEST(CubicBlinn, LeadingCoefficientZeroIsQuadratic) {
  double r[3];
  ASSERT_EQ(solve_cubic_blinn(0.0, 1.0, -3.0, 2.0, r), 2);
  EXPECT_DOUBLE_EQ(r[0], 1.0);
  EXPECT_DOUBLE_EQ(r[1], 2.0);
  ASSERT_EQ(solve_cubic_blinn(0.0, 0.0, 4.0, -2.0, r), 1);
  EXPECT_DOUBLE_EQ(r[0], 0.5);
}

TEST(CubicBlinn, TinyLeadingCoefficientKeepsFiniteRoots) {
  // 1e-12 x³ + x² − 3x + 2: two roots near 1 and 2, one near −1e12.
  double r[3];
  const int n = solve_cubic_blinn(1e-12, 1.0, -3.0, 2.0, r);
  ASSERT_EQ(n, 3);
  EXPECT_NEAR(r[0], -1e12, 1e3);
  EXPECT_NEAR(r[1], 1.0, 1e-9);
  EXPECT_NEAR(r[2], 2.0, 1e-9);
}

TEST(CubicBracketed, FindsTheSmallestRootInTheInterval) {
  const Cubic c = from_roots(1.0L, -1.0L, 2.0L, 5.0L);
  double root = 0;
  ASSERT_TRUE(first_root_bracketed(c.a3, c.a2, c.a1, c.a0, -3.0, 10.0, 1e-14, root));
  EXPECT_NEAR(root, -1.0, 1e-12);
  ASSERT_TRUE(first_root_bracketed(c.a3, c.a2, c.a1, c.a0, 0.0, 10.0, 1e-14, root));
  EXPECT_NEAR(root, 2.0, 1e-12);
  ASSERT_TRUE(first_root_bracketed(c.a3, c.a2, c.a1, c.a0, 2.5, 10.0, 1e-14, root));
  EXPECT_NEAR(root, 5.0, 1e-12);
  EXPECT_FALSE(first_root_bracketed(c.a3, c.a2, c.a1, c.a0, 2.5, 4.5, 1e-14, root));
  EXPECT_FALSE(first_root_bracketed(c.a3, c.a2, c.a1, c.a0, 4.0, 3.0, 1e-14, root));
}

TEST(CubicBracketed, AgreesWithBlinnOnFreshRandomCubics) {
  std::mt19937_64 rng(test_seed() + 2);
  std::uniform_real_distribution<double> u(-10, 10);
  for (int i = 0; i < 100000; ++i) {
    const Cubic c{u(rng), u(rng), u(rng), u(rng)};
    const double lo = -5, hi = 5;
    double roots[3], first = 0;
    const int n = solve_cubic_blinn(c.a3, c.a2, c.a1, c.a0, roots);
    double want = std::numeric_limits<double>::infinity();
    for (int k = 0; k < n; ++k) {
      const double x = polish_cubic_root(c.a3, c.a2, c.a1, c.a0, roots[k]);
      if (x >= lo && x <= hi) want = std::min(want, x);
    }
    const bool found = first_root_bracketed(c.a3, c.a2, c.a1, c.a0, lo, hi, 1e-13, first);
    // Near-double roots may be seen by one method and not the other; skip those.
    double crit[2];
    bool near_double = false;
    for (int k = 0, m = solve_quadratic(3 * c.a3, 2 * c.a2, c.a1, crit); k < m; ++k)
      near_double = near_double || std::fabs(cubic_value(c.a3, c.a2, c.a1, c.a0, crit[k])) < 1e-6;
    if (near_double) continue;
    ASSERT_EQ(found, want < std::numeric_limits<double>::infinity()) << c.a3 << " " << c.a2 << " " << c.a1 << " " << c.a0;
    if (found) {
      EXPECT_NEAR(first, want, 1e-9 * (1 + std::fabs(want)));
    }
  }
}

}  // namespace
}  // namespace de
