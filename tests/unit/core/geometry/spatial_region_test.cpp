#include "core/geometry/spatial_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

using LVec = Vec3<long double>;

// The distance from p to the box, in long double.
long double box_distance(const LVec& p, const AxisBox& b) {
  const auto axis = [](long double v, long double lo, long double hi) { return v < lo ? lo - v : v > hi ? v - hi : 0.0L; };
  const long double dx = axis(p.x, b.lo.x, b.hi.x), dy = axis(p.y, b.lo.y, b.hi.y), dz = axis(p.z, b.lo.z, b.hi.z);
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

// The least distance from the segment to the box, by golden-section search of a convex function
// (the distance to a convex set along a line), in long double: an algorithm unlike the clipping.
long double segment_box_distance(const Vec3d& a, const Vec3d& b, const AxisBox& box) {
  const LVec la(a), lb(b);
  const auto f = [&](long double s) { return box_distance(la + s * (lb - la), box); };
  long double lo = 0, hi = 1;
  const long double g = (std::sqrt(5.0L) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const long double m1 = hi - g * (hi - lo), m2 = lo + g * (hi - lo);
    if (f(m1) <= f(m2)) hi = m2;
    else lo = m1;
  }
  return std::min({f(0), f(1), f(0.5L * (lo + hi))});
}

TEST(SpatialRegion, SegmentMeetsBoxAgreesWithTheDistanceReference) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(-10, 10);
  int meets = 0, misses = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    Vec3d lo{u(rng), u(rng), u(rng)}, hi{u(rng), u(rng), u(rng)};
    const AxisBox box{vmin(lo, hi), vmax(lo, hi)};
    const Vec3d a{u(rng), u(rng), u(rng)}, b{u(rng), u(rng), u(rng)};
    const long double d = segment_box_distance(a, b, box);
    if (d > 1e-9L) {
      EXPECT_FALSE(segment_meets_box(a, b, box)) << "distance " << double(d);
      ++misses;
    } else if (d == 0) {
      EXPECT_TRUE(segment_meets_box(a, b, box));
      ++meets;
    }
  }
  EXPECT_GT(meets, 1000);
  EXPECT_GT(misses, 1000);
}

TEST(SpatialRegion, BoxBoundariesAxisParallelAndDegenerateSegments) {
  const AxisBox box{{0, 0, 0}, {1, 1, 1}};
  EXPECT_TRUE(segment_meets_box({2, 1, 1}, {1, 1, 1}, box));                                  // touches a corner
  EXPECT_TRUE(segment_meets_box({-1, 0.5, 1}, {2, 0.5, 1}, box));                             // runs along a face
  EXPECT_FALSE(segment_meets_box({-1, 0.5, 1 + 1e-12}, {2, 0.5, 1 + 1e-12}, box));            // just above it
  EXPECT_TRUE(segment_meets_box({0.5, 0.5, 0.5}, {0.5, 0.5, 0.5}, box));                      // a point inside
  EXPECT_FALSE(segment_meets_box({1.5, 0.5, 0.5}, {1.5, 0.5, 0.5}, box));                     // a point outside
  EXPECT_TRUE(segment_meets_box({-5, -5, -5}, {5, 5, 5}, box));                               // passes through, ends outside
  EXPECT_FALSE(segment_meets_box({2, -1, 0.5}, {-1, 2.1, 0.5}, {{0, 0, 0}, {0.5, 0.5, 1}}));  // passes a corner by
  // Far from the origin the test is as exact as the coordinates.
  const AxisBox far{{1e6, 1e6, 1e6}, {1e6 + 1, 1e6 + 1, 1e6 + 1}};
  EXPECT_TRUE(segment_meets_box({1e6 - 3, 1e6 + 0.5, 1e6 + 0.5}, {1e6 + 0.25, 1e6 + 0.5, 1e6 + 0.5}, far));
  EXPECT_FALSE(segment_meets_box({1e6 - 3, 1e6 + 0.5, 1e6 + 0.5}, {1e6 - 0.25, 1e6 + 0.5, 1e6 + 0.5}, far));
  // A polyline meets the box if one of its segments does; a single centre if it lies inside.
  const std::vector<Vec3d> line{{-3, 0.5, 0.5}, {-2, 0.5, 0.5}, {-1, 3, 0.5}, {0.5, 0.5, 0.5}};
  EXPECT_TRUE(polyline_meets_box(line, box));
  EXPECT_FALSE(polyline_meets_box(std::span(line).first(3), box));
}

TEST(SpatialRegion, ABandKeepsThePlanesSideOrTheSlab) {
  const PlaneBand half = clip_band({1, 2, 3}, {0, 0, 2});
  EXPECT_EQ(half.normal, (Vec3d{0, 0, 1}));
  EXPECT_TRUE(half.contains({-50, 7, 3}));
  EXPECT_TRUE(half.contains({0, 0, 1e9}));
  EXPECT_FALSE(half.contains({1, 2, 2.999}));
  const PlaneBand slab = clip_band({0, 0, 0}, {1, 1, 0}, 2);
  EXPECT_TRUE(slab.contains({1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 5}));
  EXPECT_FALSE(slab.contains({1, 1, 0}));
  const std::vector<Vec3d> inside{{0, 0, 0}, {0.5, 0, 9}, {0, -0.5, -9}}, crossing{{0, 0, 0}, {2, 0, 0}};
  EXPECT_TRUE(polyline_within_band(inside, slab));
  EXPECT_FALSE(polyline_within_band(crossing, slab));
  EXPECT_FALSE(polyline_within_band({}, slab));
}

TEST(SpatialRegion, RayIntervalIsWhereTheRayIsInTheBand) {
  // Fresh random rays and bands, and rays nearly parallel to the plane: points just inside
  // [t0, t1] are in the band, just outside not (long double reference of the signed distance).
  // "Just" is as far as the double set-up can place an end: its slope d·n is rounded by about
  // ε·Σ|dᵢnᵢ|, which moves s(t) by t times that, far more than a fixed step of t when d·n is
  // tiny (DE_TEST_SEED=3007873267 once stepped 10⁻⁶ past t1 = 2.6·10⁶ with d·n = 5·10⁻⁶).
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(-10, 10), log_tilt(-7, -3);
  int cut = 0;
  for (int trial = 0; trial < 24000; ++trial) {
    const Vec3d o{u(rng), u(rng), u(rng)};
    Vec3d d{u(rng), u(rng), u(rng)};
    const PlaneBand band = trial % 2 ? clip_band({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)})
                                     : clip_band({u(rng), u(rng), u(rng)}, {u(rng), u(rng), u(rng)}, 0.1 + std::fabs(u(rng)));
    if (trial >= 20000) {  // nearly parallel: d·n a fraction 10⁻⁷ to 10⁻³ of |d|
      d = d - dot(d, band.normal) * band.normal + std::pow(10.0, log_tilt(rng)) * length(d) * band.normal;
    }
    const RayInterval in = ray_band_interval(o, d, band);
    const auto distance = [&](long double t) {
      const LVec p = LVec(o) + t * LVec(d);
      return (p.x - band.point.x) * band.normal.x + (p.y - band.point.y) * band.normal.y + (p.z - band.point.z) * band.normal.z;
    };
    const double slope = std::fabs(dot(d, band.normal));
    const double slope_error = 4 * std::numeric_limits<double>::epsilon() *
                               (std::fabs(d.x * band.normal.x) + std::fabs(d.y * band.normal.y) + std::fabs(d.z * band.normal.z));
    // A step of t past an end that moves s(t) beyond the set-up's rounding there.
    const auto finite = [](double v) { return std::isfinite(v) ? std::fabs(v) : 0.0; };
    const auto step_past = [&](double t) {
      const double s_error = std::fabs(t) * slope_error + 4 * std::numeric_limits<double>::epsilon() *
                                                              (length(o - band.point) + finite(band.lo) + finite(band.hi));
      return 1e-6 + 2 * s_error / slope;
    };
    const long double tol = 1e-9L;
    if (in.empty()) {
      // The ray from t = 0 on never enters: its start and far points are out on the same side.
      for (const long double t : {0.0L, 1.0L, 1e3L}) {
        const long double s = distance(t);
        EXPECT_TRUE(s < band.lo + tol || s > band.hi - tol) << trial;
      }
      continue;
    }
    ++cut;
    EXPECT_GE(in.t0, 0.0);
    const long double mid = std::isfinite(in.t1) ? 0.5L * (in.t0 + in.t1) : in.t0 + 1;
    EXPECT_GE(distance(mid), band.lo - tol);
    EXPECT_LE(distance(mid), band.hi + tol);
    if (in.t0 > 0) {
      const long double s = distance(in.t0 - step_past(in.t0));
      EXPECT_TRUE(s < band.lo || s > band.hi) << trial;
    }
    if (std::isfinite(in.t1)) {
      const long double s = distance(in.t1 + step_past(in.t1));
      EXPECT_TRUE(s < band.lo || s > band.hi) << trial;
    }
  }
  EXPECT_GT(cut, 5000);
  // A ray parallel to the plane: all of it, or none.
  const PlaneBand slab = clip_band({0, 0, 0}, {0, 0, 1}, 1);
  EXPECT_FALSE(ray_band_interval({0, 0, 0.25}, {1, 0, 0}, slab).empty());
  EXPECT_TRUE(ray_band_interval({0, 0, 0.75}, {1, 0, 0}, slab).empty());
  // Looking away from a half space it starts outside of: nothing.
  EXPECT_TRUE(ray_band_interval({0, 0, -1}, {0, 0, -1}, clip_band({0, 0, 0}, {0, 0, 1})).empty());
}

}  // namespace
}  // namespace de
