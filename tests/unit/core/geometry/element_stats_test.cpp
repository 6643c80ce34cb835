#include "core/geometry/element_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "core/demo/demo_scenes.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

TEST(ElementStats, StraightTubeLengthsAreItsLength) {
  Element e = straight_tube(7, 40, 3, 1.5, 9);
  e.phi_min = -2;
  e.phi_max = 5;
  const ElementStats s = element_stats(e);
  EXPECT_EQ(s.id, 7u);
  EXPECT_EQ(s.samples, 9u);
  EXPECT_NEAR(s.linear_length, 40, 1e-12);
  EXPECT_NEAR(s.centre_line_length, 40, 1e-12);
  EXPECT_EQ(s.scalar_difference, 7);
  EXPECT_EQ(scalar_difference(e), 7);
}

TEST(ElementStats, HelixCentreLineIsLongerThanItsChord) {
  // Two full turns of radius 10 and pitch 5: the chord is the rise 10, the centre line about
  // the helix length 2·sqrt((2π·10)² + 5²) (a little less: the polyline cuts corners).
  const Element e = helix(1, 10, 5, 2, 1, 0.5, 0, 401);
  EXPECT_NEAR(linear_length(e), 10, 1e-9);
  const double exact = 2 * std::hypot(2 * std::numbers::pi * 10, 5);
  EXPECT_LT(centre_line_length(e), exact);
  EXPECT_GT(centre_line_length(e), exact * (1 - 1e-4));
}

TEST(ElementStats, CurvatureOfSamplesOnACircleIsOneOverItsRadius) {
  // Fresh random circles (radius, spacing, plane, far from the origin): the Menger curvature of
  // three points on a circle is 1/R whatever their spacing; long double reference of 1/R.
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> unit(0, 1);
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const double radius = std::pow(10.0, -2 + 5 * unit(rng));  // 0.01 to 1000 cells
    const Vec3d centre{1e4 * unit(rng), -1e4 * unit(rng), 50 * unit(rng)};
    const Vec3d a = normalize(Vec3d{unit(rng) - 0.5, unit(rng) - 0.5, unit(rng) - 0.5});
    const Vec3d b = normalize(cross(a, any_perpendicular(a)));
    Element e;
    double angle = 0;
    for (int k = 0; k < 6; ++k) {
      angle += 0.05 + 0.5 * unit(rng);
      Sample s;
      s.c = centre + radius * std::cos(angle) * a + radius * std::sin(angle) * b;
      e.samples.push_back(s);
    }
    const std::vector<double> kappa = centre_line_curvatures(e);
    ASSERT_EQ(kappa.size(), 6u);
    const long double expected = 1.0L / (long double)radius;
    for (const double k : kappa) worst = std::max(worst, double(std::fabs(k - expected) / expected));
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_relative_error", text);
  // The centres carry |centre|·ε of rounding (10⁴ × 1.1e-16) against chords of ≥ 0.05 rad ×
  // 0.01 cells: about 1e-8 seen.
  EXPECT_LT(worst, 1e-6);
}

TEST(ElementStats, CurvatureOfAStraightOrTwoSampleCentreLineIsZero) {
  EXPECT_EQ(centre_line_curvatures(straight_tube(1, 40, 3, 1.5, 9)), std::vector<double>(9, 0.0));
  EXPECT_EQ(centre_line_curvatures(straight_tube(1, 40, 3, 1.5, 2)), std::vector<double>(2, 0.0));
  Element back;  // folding back onto its own line: no finite circle, reported as 0, not NaN
  for (const double x : {0.0, 1.0, 0.5}) {
    Sample s;
    s.c = {x, 0, 0};
    back.samples.push_back(s);
  }
  for (const double k : centre_line_curvatures(back)) EXPECT_EQ(k, 0.0);
}

TEST(ElementStats, SectionEccentricityMatchesItsFormulaAndItsExtremes) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> unit(0, 1);
  double worst = 0;
  for (int trial = 0; trial < 10000; ++trial) {
    Sample s;
    s.r1 = std::pow(10.0, -6 + 9 * unit(rng));
    s.r2 = std::pow(10.0, -6 + 9 * unit(rng));
    const long double lo = std::min(s.r1, s.r2), hi = std::max(s.r1, s.r2);
    const long double expected = std::sqrt(1.0L - (lo / hi) * (lo / hi));
    worst = std::max(worst, double(std::fabs(section_eccentricity(s) - expected)));
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", worst);
  RecordProperty("worst_absolute_error", text);
  EXPECT_LT(worst, 1e-12);
  const auto section = [](double r1, double r2) {
    Sample s;
    s.r1 = r1;
    s.r2 = r2;
    return s;
  };
  EXPECT_EQ(section_eccentricity(section(2, 2)), 0.0);  // a circle
  EXPECT_EQ(section_eccentricity(section(2, 0)), 1.0);  // a line
  EXPECT_EQ(section_eccentricity(section(0, 0)), 0.0);  // a point
  // Nearly round: 1 − ratio² would cancel (an error of 3.5e-11 here); (1 − ratio)(1 + ratio)
  // keeps the digits.
  const double near_one = 1.0 - 1e-12;
  const long double exact = std::sqrt((1.0L - near_one) * (1.0L + near_one));
  EXPECT_NEAR(section_eccentricity(section(1.0, near_one)), double(exact), 1e-18);
}

}  // namespace
}  // namespace de
