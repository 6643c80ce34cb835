// The registry of extrema: end points within the merge radius of a known extremum are that
// extremum (minimal image on a periodic grid), whichever bin of the lookup grid each lies in,
// and the lookup gives what a scan of every known extremum gives.
#include "approx/extract/extremum_registry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

// The minimal-image distance of two folded points.
double grid_distance(const Vec3d& a, const Vec3d& b, const GridShape& f) {
  Vec3d d = a - b;
  if (f.periodic) {
    const double n[3] = {double(f.dims[0]), double(f.dims[1]), double(f.dims[2])};
    d = {d.x - n[0] * std::round(d.x / n[0]), d.y - n[1] * std::round(d.y / n[1]), d.z - n[2] * std::round(d.z / n[2])};
  }
  return length(d);
}

ScalarField flat_field(int n, bool periodic) {
  ScalarField f;
  f.dims = {n, n, n};
  f.periodic = periodic;
  f.values.assign(f.size(), 0.0);
  return f;
}

// An axis of 9 cells with a radius of 2: bins at least 4 wide. The two points are 1 cell apart
// across the wrap (8.5 and 0.5); a lookup grid with a narrow last bin ([8, 9)) skipped that bin
// for the ball around 0.5, whose wrapped end (7.5) lies in the bin before, and made two extrema.
TEST(ExtremumRegistry, MergesAcrossTheWrapWhenTheAxisIsNotAWholeNumberOfBins) {
  const ScalarField f = flat_field(9, true);
  const GradientField g(f);
  ExtremumRegistry registry(g.field(), 2.0);
  Vec3d canonical;
  const std::int32_t first = registry.find_or_add({8.5, 4, 4}, true, canonical);
  EXPECT_EQ(registry.find_or_add({0.5, 4, 4}, true, canonical), first);
  EXPECT_EQ(canonical.x, 8.5);
  EXPECT_EQ(registry.find_or_add({4, 4, 8.6}, true, canonical), registry.find_or_add({4, 4, -0.2}, true, canonical));
}

// 400 random end points in (and around) the grid: each lookup returns the extremum a scan of
// all earlier extrema (in insertion order, minimal image) would merge it with, or a new one.
void expect_a_scan_agrees(const GridShape& f, double radius, std::mt19937_64& rng) {
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  ExtremumRegistry registry(f, radius);
  std::vector<std::pair<Vec3d, bool>> known;  // folded position, is_max; by id
  for (int i = 0; i < 400; ++i) {
    const Vec3d p{uniform(-1, f.dims[0] + 1), uniform(-1, f.dims[1] + 1), uniform(-1, f.dims[2] + 1)};
    const bool is_max = uniform(0, 1) < 0.5;
    const Vec3d w = fold_position(f, p);
    bool any_within = false;
    for (const auto& [q, q_max] : known) any_within |= q_max == is_max && grid_distance(q, w, f) < radius;
    Vec3d canonical;
    const std::int32_t id = registry.find_or_add(p, is_max, canonical);
    const std::string where =
        "dims " + std::to_string(f.dims[0]) + " radius " + std::to_string(radius) + " point " + std::to_string(i);
    if (!any_within) {
      ASSERT_EQ(id, std::int32_t(known.size())) << where;
      known.push_back({w, is_max});
    } else {
      ASSERT_LT(id, std::int32_t(known.size())) << where;
      EXPECT_LT(grid_distance(known[std::size_t(id)].first, w, f), radius) << where;
      EXPECT_EQ(known[std::size_t(id)].second, is_max) << where;
    }
  }
}

// Periodic and bounded grids of sizes that are and are not multiples of the bin width, with
// radii up to a few cells.
TEST(ExtremumRegistry, AgreesWithAScanOfEveryKnownExtremum) {
  std::mt19937_64 rng(test_seed());
  for (bool periodic : {true, false})
    for (int n : {5, 8, 9, 13, 16, 23})
      for (double radius : {0.2, 1.0, 2.0, 2.6, 3.5}) expect_a_scan_agrees(flat_field(n, periodic), radius, rng);
}

// An axis longer than 128 bins of 4 cells: its bins are made wider (not the registry larger),
// and lookups still find every extremum within the radius, across the wrap too.
TEST(ExtremumRegistry, AVeryLongAxisHasWiderBinsAndTheSameAnswers) {
  std::mt19937_64 rng(test_seed());
  for (bool periodic : {true, false})
    for (double radius : {0.2, 2.6}) {
      GridShape f;
      f.dims = {1031, 5, 4};
      f.periodic = periodic;
      expect_a_scan_agrees(f, radius, rng);
    }
}

}  // namespace
}  // namespace de
