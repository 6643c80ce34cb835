// Building tubelets from samples: end sections, subdivision thresholds, shortening, caps, the
// radius floor, conservative bounds and the point-in-tubelet test.
#include "core/geometry/tubelet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/demo/demo_scenes.h"
#include "tests/stability/ray_families.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr double kPi = std::numbers::pi;

// Radii and axis angle of a section form.
struct Ellipse {
  double r1, r2, theta;
};
Ellipse decompose(const Sym2<double>& m) {
  const Eigen2 e = eigen(m);
  // θ: the direction of the smaller eigenvalue, i.e. of the larger radius r1, in [−π/2, π/2].
  const double theta = e.theta + (e.theta > 0 ? -kPi / 2 : kPi / 2);
  return {1 / std::sqrt(e.small), 1 / std::sqrt(e.large), theta};
}

Vec3d local_to_world(const Tubelet& tb, double wx, double wy, double v) {
  return Vec3d(tb.c0) + wx * Vec3d(tb.u1) + wy * Vec3d(tb.u2) + v * Vec3d(tb.t);
}

// Two samples: a section (r1, r2) at the origin, and at (L, 0, 0) one turned by `turn` with
// radii (e1, e2).
Element two_samples(double L, double r1, double r2, double turn, double e1, double e2) {
  return element_along(1, {{0, 0, 0}, {L, 0, 0}}, {0, turn}, {r1, e1}, {r2, e2});
}

TEST(Tubelet, ConstantSectionHasExactlyZeroSlope) {
  std::vector<Tubelet> out;
  append_tubelets(straight_tube(1, 40, 3, 1.5, 9), 0, {}, out);
  ASSERT_EQ(out.size(), 8u);
  for (const Tubelet& tb : out) {
    const Sym2<double> dm = tb.slope<double>();
    EXPECT_EQ(dm.a, 0.0);
    EXPECT_EQ(dm.b, 0.0);
    EXPECT_EQ(dm.c, 0.0);
    EXPECT_FLOAT_EQ(tb.m0.a, 1.0f / 9);
    EXPECT_FLOAT_EQ(tb.m0.c, 1.0f / 2.25f);
  }
}

TEST(Tubelet, EndSectionIsTheNextSampleTurnedWithTheBend) {
  TubeletSettings s;
  s.subdivide = false;
  // The second sample's section plane is tilted against the tubelet's: its axes are carried over
  // by the rotation that takes the next tangent to this one (for a joint: what makes the two
  // tubelets cut the miter plane in the same ellipse).
  Element e = two_samples(5, 2, 1, 0.3, 3, 0.5);
  e.samples.push_back(e.samples[1]);
  e.samples[2].c = {5, 5, 0};  // a right-angle bend: sample 1's plane is ⊥ y, the tubelet's ⊥ x
  const Vec3d t1 = sample_tangent(e, 1);
  e.samples[1].q1 = normalize(e.samples[1].q1 - dot(e.samples[1].q1, t1) * t1);
  e.samples[1].q2 = cross(t1, e.samples[1].q1);
  std::vector<Tubelet> out;
  append_tubelets(e, 0, s, out);
  ASSERT_EQ(out.size(), 2u);
  const Tubelet& tb = out[0];
  const Vec3d t(tb.t);
  const Sym2<double> end = tb.section(tb.length);
  const Sample& next = e.samples[1];
  // The bend turns y into x about z, by −90°: (x, y, z) → (y, −x, z); radii kept.
  const Vec3d q1p{next.q1.y, -next.q1.x, next.q1.z};
  const Vec3d q2p = cross(t, q1p);
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * kPi * k / 16;
    const Vec3d p = next.r1 * std::cos(a) * q1p + next.r2 * std::sin(a) * q2p;  // relative to c1
    const double wx = dot(p, Vec3d(tb.u1)), wy = dot(p, Vec3d(tb.u2));
    EXPECT_NEAR(end.quad(wx, wy), 1.0, 1e-5) << "angle " << a;
  }
}

TEST(Tubelet, SubdivisionMeetsRatioAndRotationThresholds) {
  TubeletSettings s;
  std::vector<Tubelet> out;
  append_tubelets(two_samples(10, 3, 1, 1.2, 12, 0.8), 0, s, out);
  ASSERT_GT(out.size(), 4u);
  double covered = 0;
  for (const Tubelet& tb : out) {
    const Ellipse a = decompose(tb.section(0)), b = decompose(tb.section(tb.length));
    EXPECT_NEAR(a.theta, 0, 1e-6);
    EXPECT_LE(std::max(a.r1 / b.r1, b.r1 / a.r1), s.max_radius_ratio * (1 + 1e-5));
    EXPECT_LE(std::max(a.r2 / b.r2, b.r2 / a.r2), s.max_radius_ratio * (1 + 1e-5));
    EXPECT_LE(std::fabs(b.theta), s.max_rotation + 1e-5);
    covered += tb.length;
  }
  EXPECT_NEAR(covered, 10, 1e-5);
  // Pieces join: each starts where the previous one ends, with the same section.
  for (std::size_t i = 1; i < out.size(); ++i) {
    const Tubelet &p = out[i - 1], &q = out[i];
    EXPECT_LT(length(Vec3d(p.c0) + double(p.length) * Vec3d(p.t) - Vec3d(q.c0)), 1e-5);
    for (int k = 0; k < 8; ++k) {
      const double a = 2 * kPi * k / 8;
      const Ellipse e = decompose(q.section(0));
      const Vec3d pt = Vec3d(q.c0) + e.r1 * std::cos(a) * Vec3d(q.u1) + e.r2 * std::sin(a) * Vec3d(q.u2);
      const Vec3d r = pt - Vec3d(p.c0);
      EXPECT_NEAR(p.section(p.length).quad(dot(r, Vec3d(p.u1)), dot(r, Vec3d(p.u2))), 1.0, 1e-4);
    }
  }
}

TEST(Tubelet, SubdivisionCanBeTurnedOff) {
  TubeletSettings s;
  s.subdivide = false;
  std::vector<Tubelet> out;
  append_tubelets(two_samples(10, 3, 1, 1.2, 12, 0.8), 0, s, out);
  EXPECT_EQ(out.size(), 1u);
}

TEST(Tubelet, NearCircularSectionsTurnTheShortWay) {
  // A circle-like section "turned" by 80° is the same ellipse turned by −10° with swapped axes.
  TubeletSettings s;
  std::vector<Tubelet> out;
  append_tubelets(two_samples(10, 1.0, 1.01, 80 * kPi / 180, 1.01, 1.0), 0, s, out);
  EXPECT_LE(out.size(), 2u);
}

TEST(Tubelet, GapJointsKeepTheMiddleOfEachSegment) {
  TubeletSettings s;
  s.joints = JointMode::gap;
  s.gap_shorten = 0.1;
  std::vector<Tubelet> out;
  append_tubelets(two_samples(10, 3, 1, 1.2, 12, 0.8), 0, s, out);
  double lo = 1e9, hi = -1e9, rendered = 0;
  for (const Tubelet& tb : out) {
    const double base = dot(Vec3d(tb.c0), Vec3d{1, 0, 0});
    lo = std::min(lo, base + tb.vmin);
    hi = std::max(hi, base + tb.vmax);
    rendered += tb.vmax - tb.vmin;
    EXPECT_GT(tb.vmax, tb.vmin);
  }
  EXPECT_NEAR(lo, 1.0, 1e-5);
  EXPECT_NEAR(hi, 9.0, 1e-5);
  EXPECT_NEAR(rendered, 8.0, 1e-5);
}

TEST(Tubelet, ElementEndsAreClosedUnlessAskedOpen) {
  Element e = two_samples(10, 3, 1, 1.2, 12, 0.8);
  e.samples.push_back(e.samples[1]);
  e.samples[2].c = {20, 0, 0};
  for (const JointMode m : {JointMode::gap, JointMode::miter, JointMode::round}) {
    for (const bool closed : {true, false}) {
      TubeletSettings s;
      s.joints = m;
      s.closed_ends = closed;
      std::vector<Tubelet> out;
      append_tubelets(e, 0, s, out);
      ASSERT_GT(out.size(), 2u);
      const std::uint8_t both = Tubelet::kCapAtMin | Tubelet::kCapAtMax;
      EXPECT_EQ((out.front().caps & Tubelet::kCapAtMin) != 0, closed) << joint_mode_name(m);
      EXPECT_EQ((out.back().caps & Tubelet::kCapAtMax) != 0, closed) << joint_mode_name(m);
      // Inner faces likewise: closed, they close any crack between neighbours; open, the inside
      // of the tube shows through an open end.
      for (std::size_t i = 1; i + 1 < out.size(); ++i)
        EXPECT_EQ(out[i].caps, closed ? both : 0) << joint_mode_name(m) << " piece " << i;
    }
  }
}

TEST(Tubelet, RadiusFloorKeepsZeroRadiiFinite) {
  Element e = two_samples(4, 0, 0, 0, 1, 1);
  TubeletSettings s;
  std::vector<Tubelet> out;
  append_tubelets(e, 0, s, out);
  ASSERT_FALSE(out.empty());
  for (const Tubelet& tb : out) {
    EXPECT_TRUE(std::isfinite(tb.m0.a) && std::isfinite(tb.m0.c) && std::isfinite(tb.m1.a));
    EXPECT_LE(tb.m0.a, 1 / (s.min_radius * s.min_radius) * (1 + 1e-6));
  }
}

TEST(Tubelet, BoundsContainEverySurfacePointOnFreshRandomTubelets) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  const auto cases = stability::make_family(stability::Family::random, 2000, test_seed());
  const auto extreme = stability::make_family(stability::Family::radius_ratio, 2000, test_seed() + 1);
  double slack_sum = 0;
  int n = 0;
  for (const auto* family : {&cases, &extreme}) {
    for (const auto& c : *family) {
      const Tubelet& tb = c.tubelet;
      const Box3f box = tubelet_bounds(tb);
      Vec3d lo{1e300, 1e300, 1e300}, hi = -lo;
      for (int k = 0; k < 64; ++k) {
        const double v = tb.vmin + (tb.vmax - tb.vmin) * (k < 2 ? k : u(rng));
        const double a = 2 * kPi * u(rng);
        const Sym2<double> M = tb.section(v);
        const double s = 1 / std::sqrt(M.quad(std::cos(a), std::sin(a)));
        const Vec3d p = local_to_world(tb, s * std::cos(a), s * std::sin(a), v);
        for (int i = 0; i < 3; ++i) {
          ASSERT_GE(p[i], box.lo[i]) << "axis " << i;
          ASSERT_LE(p[i], box.hi[i]) << "axis " << i;
        }
        lo = vmin(lo, p);
        hi = vmax(hi, p);
      }
      slack_sum += (double(box.hi.x) - box.lo.x) / std::max(hi.x - lo.x, 1e-12);
      ++n;
    }
  }
  RecordProperty("mean_box_to_sampled_extent_x", std::to_string(slack_sum / n));
}

TEST(Tubelet, ContainsAgreesWithTheImplicitFunction) {
  std::vector<Tubelet> out;
  append_tubelets(two_samples(10, 3, 1, 0.1, 3, 1), 0, TubeletSettings{}, out);
  ASSERT_EQ(out.size(), 1u);
  const Tubelet& tb = out[0];
  EXPECT_TRUE(tubelet_contains(tb, {5, 0, 0}));
  EXPECT_TRUE(tubelet_contains(tb, local_to_world(tb, 2.9, 0, 0.5)));
  EXPECT_FALSE(tubelet_contains(tb, local_to_world(tb, 3.1, 0, 0.5)));
  EXPECT_TRUE(tubelet_contains(tb, local_to_world(tb, 0, 0.99, 0.5)));
  EXPECT_FALSE(tubelet_contains(tb, local_to_world(tb, 0, 1.01, 0.5)));
  EXPECT_FALSE(tubelet_contains(tb, {-0.01, 0, 0}));
  EXPECT_FALSE(tubelet_contains(tb, {10.01, 0, 0}));
}

}  // namespace
}  // namespace de
