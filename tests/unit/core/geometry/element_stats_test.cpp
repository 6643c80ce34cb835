#include "core/geometry/element_stats.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/demo/demo_scenes.h"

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

}  // namespace
}  // namespace de
