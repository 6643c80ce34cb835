// The moving frame's scale and quality from measured frame times (moving_quality.h).
#include "server/domain/moving_quality.h"

#include <gtest/gtest.h>

#include <cmath>

namespace de {
namespace {

SessionSettings budget(double ms, double largest = 1.0) {
  SessionSettings s;
  s.moving_budget_ms = ms;
  s.moving_scale = largest;
  return s;
}

TEST(MovingQuality, NothingMeasuredMeansTheLargestScale) {
  const MovingQuality q;
  const MovingQuality::Choice c = q.choose(budget(33, 0.75));
  EXPECT_EQ(c.scale, 0.75);
  EXPECT_EQ(c.quality, 60);
  EXPECT_EQ(q.expected_ms(1), 0);
}

// The scale that fits is √(budget / full-frame cost), in sixteenths, within [kMinScale, moving_scale].
TEST(MovingQuality, TheScaleFitsTheBudgetInSixteenths) {
  for (const double full : {10.0, 33.0, 50.0, 70.0, 132.0, 300.0, 2000.0}) {
    MovingQuality q;
    q.measured(1, full);
    const MovingQuality::Choice c = q.choose(budget(33));
    const double fits = std::sqrt(33 / full);
    EXPECT_EQ(c.scale * 16, std::round(c.scale * 16)) << full;
    EXPECT_NEAR(c.scale, std::clamp(fits, MovingQuality::kMinScale, 1.0), 1.0 / 32 + 1e-12) << full;
    EXPECT_GE(c.quality, 40);
    EXPECT_LE(c.quality, 60);
    EXPECT_EQ(c.quality == 60, c.scale == 1.0) << full;
    EXPECT_NEAR(q.expected_ms(c.scale), full * c.scale * c.scale, 1e-9);
  }
}

// A frame measured at scale s counts for s² of a full one; newer measurements weigh half.
TEST(MovingQuality, MeasurementsAreScaledAndSmoothed) {
  MovingQuality q;
  q.measured(0.5, 25);  // a full frame: 100 ms
  EXPECT_NEAR(q.expected_ms(1), 100, 1e-9);
  q.measured(1, 50);
  EXPECT_NEAR(q.expected_ms(1), 75, 1e-9);
  q.measured(1, std::nan(""));  // ignored, as are negative times and scales
  q.measured(0, 10);
  q.measured(1, -5);
  EXPECT_NEAR(q.expected_ms(1), 75, 1e-9);
  q.forget();
  EXPECT_EQ(q.expected_ms(1), 0);
  EXPECT_EQ(q.choose(budget(33)).scale, 1.0);
}

// Time waited in the queue (other sessions' frames) comes off the budget first.
TEST(MovingQuality, WaitingTakesFromTheBudget) {
  MovingQuality q;
  q.measured(1, 132);
  q.waited(0);
  EXPECT_EQ(q.choose(budget(33)).scale, 0.5);
  q.forget();
  q.measured(1, 132);
  q.waited(25);  // 8 ms left: √(8/132) = 0.246
  EXPECT_EQ(q.choose(budget(33)).scale, 0.25);
  q.waited(std::nan(""));  // ignored, as are negative waits
  q.waited(-3);
  EXPECT_EQ(q.choose(budget(33)).scale, 0.25);
  q.waited(5);                                      // smoothed: 15 ms
  EXPECT_EQ(q.choose(budget(33)).scale, 6.0 / 16);  // √(18/132) = 0.369
  q.forget();
  q.measured(1, 10);
  q.waited(100);  // more than the budget: the smallest scale
  EXPECT_EQ(q.choose(budget(33)).scale, MovingQuality::kMinScale);
  EXPECT_EQ(q.choose(budget(33)).quality, 40);
}

TEST(MovingQuality, WithoutABudgetTheScaleIsFixed) {
  MovingQuality q;
  q.measured(1, 500);
  EXPECT_EQ(q.choose(budget(0, 0.5)).scale, 0.5);
  EXPECT_EQ(q.choose(budget(0, 0.5)).quality, 60);
  // A largest scale below the smallest one is kept as it is.
  EXPECT_EQ(q.choose(budget(33, 0.1)).scale, 0.1);
}

}  // namespace
}  // namespace de
