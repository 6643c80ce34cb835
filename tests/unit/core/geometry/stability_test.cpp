// Numerical stability of the ray–tubelet intersection against the long-double reference, on
// fresh random rays: a million over random tubelets, and each extreme family (tests/stability/ray_families.h). The
// bounds asserted here are what the renderer's variant (double/bracketed) meets; Blinn's
// solver, the paper's, is held to the same. de-bench-stability prints the full table, float variants included.
#include <gtest/gtest.h>

#include "tests/stability/stability_eval.h"
#include "tests/unit/support/test_seed.h"

namespace de::stability {
namespace {

struct Bounds {
  double rel_t_median, rel_t_max, false_per_million;
};

// Measured with de-bench-stability (tests/bench/stability_bench.cpp): double precision reaches
// the float rounding of the returned t (half an ulp, 6e-8) in every family. False hits and misses
// outside the ambiguity band: none in 10⁶ random rays; in the extreme families about one in
// 10⁵ at most, from flared open ends (radius ratio 10⁴ over a short tubelet) seen from 10⁵
// cells, where double's rounding of the axis coordinate (2e-11) moves the section by 0.4%.
constexpr Bounds kRandomBounds{1e-7, 1e-6, 2};
constexpr Bounds kExtremeBounds{1e-7, 1e-6, 50};

void check_family(Family f, std::size_t n) {
  const Bounds& kBounds = f == Family::random ? kRandomBounds : kExtremeBounds;
  const auto cases = make_family(f, n, test_seed());
  const auto refs = reference_all(cases);
  for (const Variant& v : variants()) {
    if (v.name.rfind("double/", 0) != 0) continue;
    const FamilyStats s = evaluate(f, cases, refs, v, false);
    SCOPED_TRACE(s.family + " " + s.variant);
    std::cout << "[ stats    ] " << s.family << " " << s.variant << ": " << s.rays << " rays, " << s.robust_hits << " hits, "
              << s.ambiguous << " ambiguous, false hits/M " << s.false_hits_per_million() << ", false misses/M "
              << s.false_misses_per_million() << ", rel t err median " << s.rel_t_err_median << " max " << s.rel_t_err_max
              << "\n";
    EXPECT_GT(s.robust_hits, n / 20) << "the family hardly hits: it tests nothing";
    EXPECT_GT(s.t_compared, s.robust_hits / 2);
    EXPECT_LE(s.rel_t_err_median, kBounds.rel_t_median);
    EXPECT_LE(s.rel_t_err_max, kBounds.rel_t_max);
    EXPECT_LE(s.false_hits_per_million(), kBounds.false_per_million);
    EXPECT_LE(s.false_misses_per_million(), kBounds.false_per_million);
  }
}

TEST(IntersectStability, MillionRandomRaysOverRandomTubelets) { check_family(Family::random, 1000000); }
TEST(IntersectStability, RadiusRatioUpTo1e4AndRadiiDownTo1e4) { check_family(Family::radius_ratio, 100000); }
TEST(IntersectStability, EccentricityUpTo1e3) { check_family(Family::eccentric, 100000); }
TEST(IntersectStability, CentresFarFromTheOrigin) { check_family(Family::far_origin, 100000); }
TEST(IntersectStability, LengthsFrom1em3To1e3) { check_family(Family::length, 100000); }
TEST(IntersectStability, RaysParallelToTheAxis) { check_family(Family::parallel, 100000); }
TEST(IntersectStability, GrazingRays) { check_family(Family::grazing, 100000); }
TEST(IntersectStability, RaysStartingOnTheSurface) { check_family(Family::surface_start, 100000); }
TEST(IntersectStability, ConstantSectionQuadratic) { check_family(Family::constant_section, 100000); }

// The harness itself must be able to fail: a deliberately wrong intersector (t off by 1e-4,
// or missing every tenth hit) has to break the bounds.
bool sloppy(const Tubelet& tb, const Vec3f& o, const Vec3f& d, float tn, float tf, TubeletHit& h) {
  static int calls = 0;
  if (!intersect_tubelet(tb, o, d, tn, tf, h)) return false;
  h.t *= 1.0001f;
  return ++calls % 10 != 0;
}

TEST(IntersectStability, HarnessCatchesAWrongIntersector) {
  const auto cases = make_family(Family::random, 20000, test_seed());
  const auto refs = reference_all(cases);
  const FamilyStats s = evaluate(Family::random, cases, refs, {"sloppy", &sloppy}, false);
  EXPECT_GT(s.rel_t_err_median, kRandomBounds.rel_t_median);
  EXPECT_GT(s.false_misses_per_million(), kExtremeBounds.false_per_million);
}

}  // namespace
}  // namespace de::stability
