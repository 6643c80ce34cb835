// Building tubelets from samples: end sections, subdivision thresholds, shortening, caps, the
// radius floor, conservative bounds and the point-in-tubelet test.
#include "core/geometry/tubelet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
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

// A tip that thins to the radius floor at an extremum: the ratio rule alone cuts it ever
// closer to the tip; changes below 2% of the element's largest radius no longer split. The
// section radius along the tube then differs from the finely cut one by less than 2% of the
// largest radius (sampled densely along the axis, in both axes of the section).
TEST(Tubelet, ThinTipsAreNotCutIntoInvisiblePieces) {
  const Element tip = two_samples(6, 1e-4, 1e-4, 0, 1.5, 0.6);
  TubeletSettings coarse, fine;
  fine.min_radius_change = 0;
  std::vector<Tubelet> a, b;
  append_tubelets(tip, 0, coarse, a);
  append_tubelets(tip, 0, fine, b);
  EXPECT_GE(b.size(), 12u);
  EXPECT_LE(a.size(), b.size() / 2);
  auto radii_at = [](const std::vector<Tubelet>& pieces, double x) {
    for (const Tubelet& tb : pieces) {
      const double v = x - tb.c0.x;
      if (v < 0 || v > tb.length) continue;
      const Sym2<double> m = tb.section(v);  // no turn: the axes stay those of the frame
      return std::pair{1 / std::sqrt(m.a), 1 / std::sqrt(m.c)};
    }
    return std::pair{-1.0, -1.0};
  };
  double worst = 0;
  for (int k = 0; k <= 6000; ++k) {
    const double x = 6.0 * k / 6000;
    const auto [ca1, ca2] = radii_at(a, x);
    const auto [fa1, fa2] = radii_at(b, x);
    ASSERT_GE(ca1, 0);
    ASSERT_GE(fa1, 0);
    worst = std::max({worst, std::fabs(ca1 - fa1), std::fabs(ca2 - fa2)});
  }
  EXPECT_LT(worst, 0.02 * 1.5);
  RecordProperty("largest_radius_difference", std::to_string(worst));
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
  double lo = 1e9, hi = -1e9, previous_end = 1;
  ASSERT_GT(out.size(), 2u) << "the segment is subdivided";
  for (const Tubelet& tb : out) {
    const double base = dot(Vec3d(tb.c0), Vec3d{1, 0, 0});
    lo = std::min(lo, base + tb.vmin);
    hi = std::max(hi, base + tb.vmax);
    EXPECT_GT(tb.vmax, tb.vmin);
    // The pieces between the gaps follow each other without a gap, overlapping by a hair
    // (kJoinOverlap) where they meet.
    EXPECT_LE(base + tb.vmin, previous_end);
    EXPECT_GE(base + tb.vmin, previous_end - 1e-3);
    previous_end = base + tb.vmax;
  }
  EXPECT_NEAR(lo, 1.0, 1e-5);
  EXPECT_NEAR(hi, 9.0, 1e-5);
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

// The generalised-eigenvalue form of section_deviation against the radius ratio sampled over
// 7200 directions, on fresh random forms.
TEST(Tubelet, SectionDeviationIsTheLargestRadiusRatioError) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  auto random_form = [&] { return ellipse_form(kPi * u(rng), std::exp(4 * u(rng) - 2), std::exp(4 * u(rng) - 2)); };
  double worst = 0;
  for (int n = 0; n < 300; ++n) {
    const Sym2<double> a = random_form(), b = random_form(), mid = random_form();
    const Sym2<double> lin = 0.5 * (a + b);
    double sampled = 0;
    for (int k = 0; k < 7200; ++k) {
      const double phi = kPi * k / 7200;
      const double dx = std::cos(phi), dy = std::sin(phi);
      sampled = std::max(sampled, std::fabs(std::sqrt(mid.quad(dx, dy) / lin.quad(dx, dy)) - 1));
    }
    const double closed = section_deviation(a, b, mid);
    EXPECT_GE(closed, sampled * (1 - 1e-9));
    worst = std::max(worst, (closed - sampled) / std::max(sampled, 1e-12));
  }
  EXPECT_LT(worst, 1e-4) << "the sampled maximum misses the closed form by more than the sampling can";
  RecordProperty("worst_relative_excess_over_sampling", std::to_string(worst));
}

// The width of the section in direction d: 1/sqrt(dᵀ M d).
double radius_along(const Sym2<double>& m, double angle) { return 1 / std::sqrt(m.quad(std::cos(angle), std::sin(angle))); }

// The "candy wrapper": a 200:1 ribbon turning 8° per sample (under the π/16 rotation limit)
// along a straight line. Interpolating the forms linearly pinches its width to about 7% between
// samples; subdivision must keep every section within 5% of the ellipse that turns with it.
TEST(Tubelet, TurningRibbonsKeepTheirWidth) {
  const double turn = 8 * kPi / 180, r1 = 2, r2 = 0.01;
  std::vector<Vec3d> centres;
  std::vector<double> angles, ra, rb;
  for (int k = 0; k < 5; ++k) {
    centres.push_back({5.0 * k, 0, 0});
    angles.push_back(turn * k);
    ra.push_back(r1);
    rb.push_back(r2);
  }
  const Element e = element_along(1, centres, angles, ra, rb);
  auto worst_width = [&](const TubeletSettings& s, std::size_t& count) {
    std::vector<Tubelet> out;
    append_tubelets(e, 0, s, out);
    count = out.size();
    double worst = 1;
    for (const Tubelet& tb : out) {
      for (const double f : {0.25, 0.5, 0.75}) {
        const double v = f * tb.length;
        // The section that turns with the samples: angle linear along x (the tubelet frame's u1
        // is the ribbon's wide axis at v = 0), radii constant.
        const double x = dot(Vec3d(tb.c0) + v * Vec3d(tb.t), Vec3d{1, 0, 0});
        const double want_angle = turn * x / 5;
        // In the tubelet's frame the wide axis is at (want_angle − angle of u1).
        const double u1_angle = turn * dot(Vec3d(tb.c0), Vec3d{1, 0, 0}) / 5;
        const double a = want_angle - u1_angle;
        worst = std::min(worst, radius_along(tb.section(v), a) / r1);
      }
    }
    return worst;
  };
  TubeletSettings plain;
  plain.max_section_deviation = std::numeric_limits<double>::infinity();  // the paper's rules only
  std::size_t before = 0, after = 0;
  const double pinched = worst_width(plain, before);
  const double kept = worst_width(TubeletSettings{}, after);
  EXPECT_LT(pinched, 0.2) << "the paper's rules alone let the ribbon pinch";
  EXPECT_GE(kept, 0.95 - 1e-3) << "width kept at the worst point of any piece";
  RecordProperty("width_kept_paper_rules", std::to_string(pinched));
  RecordProperty("width_kept", std::to_string(kept));
  RecordProperty("tubelets_per_segment_paper_rules", std::to_string(double(before) / 4));
  RecordProperty("tubelets_per_segment", std::to_string(double(after) / 4));
}

// An element bent at sample 1 by `bend` (in the xy plane), sections turned by `turn` there.
Element bent(double bend, double L, double r1, double r2, double turn) {
  return element_along(1, {{-L, 0, 0}, {0, 0, 0}, {L * std::cos(bend), L * std::sin(bend), 0}}, {0.3, 0.3 + turn, 0.3 + turn},
                       {r1, r1, r1}, {r2, r2, r2});
}

Vec3d on_plane_point(const Tubelet& tb, const ClipPlane& p, double wx, double wy) {
  return local_to_world(tb, wx, wy, p.v_at(wx, wy));
}

// On the outer side of a bend both neighbours reach the plane with their end sections, which
// are one ellipse (the next sample's carried along the bend): there they meet exactly. On the
// inner side each is cut inside its own interpolation, so their outlines differ by what the
// section changes over that stretch (the closed faces cover the difference).
TEST(Tubelet, MitredNeighboursCutTheirSharedPlaneInTheSameEllipse) {
  for (const double bend_deg : {5.0, 30.0, 60.0, 89.0}) {
    TubeletSettings s;
    s.subdivide = false;
    std::vector<Tubelet> out;
    append_tubelets(bent(bend_deg * kPi / 180, 8, 2, 0.5, 0.1), 0, s, out);
    ASSERT_EQ(out.size(), 2u);
    const Tubelet &a = out[0], &b = out[1];
    ASSERT_TRUE(a.end.tilt_x != 0 || a.end.tilt_y != 0) << bend_deg;
    EXPECT_FALSE(a.joint.present());
    double worst_plane = 0, worst_outer = 0, worst_inner = 0;
    int outer = 0;
    for (int k = 0; k < 256; ++k) {
      // A point of b's cut outline: on b's start plane, on b's wall (b's frame has m0 diagonal).
      const double phi = 2 * kPi * k / 256;
      double wx = std::cos(phi) / std::sqrt(double(b.m0.a)), wy = std::sin(phi) / std::sqrt(double(b.m0.c));
      const double vb = b.start.v_at(wx, wy);
      if (vb > 0) {  // inner side: b's section at vb, found by scaling w onto it
        const double f = 1 / std::sqrt(b.section(vb).quad(wx, wy));
        wx *= f;
        wy *= f;
      }
      const Vec3d p = on_plane_point(b, b.start, wx, wy);
      const Vec3d r = p - Vec3d(a.c0);
      const double ax = dot(r, Vec3d(a.u1)), ay = dot(r, Vec3d(a.u2)), av = dot(r, Vec3d(a.t));
      worst_plane = std::max(worst_plane, std::fabs(av - a.end.v_at(ax, ay)));
      const double wall = std::fabs(a.section(av).quad(ax, ay) - 1);
      if (av > a.length && vb < 0) {
        worst_outer = std::max(worst_outer, wall);
        ++outer;
      } else {
        worst_inner = std::max(worst_inner, wall);
      }
    }
    EXPECT_GT(outer, 0);
    EXPECT_LT(worst_plane, 1e-4) << bend_deg << "°: the planes differ";
    EXPECT_LT(worst_outer, 1e-4) << bend_deg << "°: the cut ellipses differ on the outer side";
    EXPECT_LT(worst_inner, 0.2) << bend_deg << "°: the inner outlines differ more than the section changes";
    RecordProperty("inner_mismatch_" + std::to_string(int(bend_deg)), std::to_string(worst_inner));
  }
}

TEST(Tubelet, SharpOrCrowdedBendsAreJoinedRound) {
  TubeletSettings s;
  s.subdivide = false;
  // Past max_miter_bend (90°): round.
  std::vector<Tubelet> out;
  append_tubelets(bent(120 * kPi / 180, 8, 2, 1, 0), 0, s, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_TRUE(out[0].joint.present());
  EXPECT_EQ(out[0].end.tilt_x, 0.0f);
  EXPECT_EQ(out[0].end.tilt_y, 0.0f);
  EXPECT_EQ(out[1].start.tilt_x, 0.0f);
  // A segment of length 2 between two 80° bends of a tube of radius 2: both mitre planes would
  // need tan(40°)·2 ≈ 1.7 each, more than the segment has. The sharper joint goes round and what
  // stays mitred leaves the segment room (its planes do not cross within the section).
  out.clear();
  const Element zig = element_along(
      1, {{-8, 0, 0}, {0, 0, 0}, {2 * std::cos(1.4), 2 * std::sin(1.4), 0}, {2 * std::cos(1.4) + 8, 2 * std::sin(1.4) + 1, 0}},
      {0, 0, 0, 0}, {2, 2, 2, 2}, {2, 2, 2, 2});
  append_tubelets(zig, 0, s, out);
  ASSERT_EQ(out.size(), 3u);
  int round = 0;
  for (const Tubelet& tb : out) round += tb.joint.present();
  EXPECT_GE(round, 1);
  const Tubelet& mid = out[1];
  for (int k = 0; k < 64; ++k) {
    const double phi = 2 * kPi * k / 64;
    const double wx = 2 * std::cos(phi), wy = 2 * std::sin(phi);
    EXPECT_LT(mid.start.v_at(wx, wy), mid.end.v_at(wx, wy)) << "the middle segment's planes cross inside it";
  }
}

// A round joint's spheroid holds the section at every angle of the bend: the end section
// turned about the bend axis through the joint, from one tangent to the other.
TEST(Tubelet, RoundJointsHoldTheSectionSweptThroughTheBend) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  TubeletSettings s;
  s.joints = JointMode::round;
  s.subdivide = false;
  int checked = 0;
  for (int n = 0; n < 200; ++n) {
    const double bend = (5 + 150 * u(rng)) * kPi / 180, r1 = 0.5 + 2 * u(rng), r2 = r1 / (1 + 19 * u(rng));
    const Element e = element_along(1, {{-8, 0, 0}, {0, 0, 0}, {8 * std::cos(bend), 8 * std::sin(bend), 0}}, {kPi * u(rng), 0, 0},
                                    {r1, r1, r1}, {r2, r2, r2});
    std::vector<Tubelet> out;
    append_tubelets(e, 0, s, out);
    ASSERT_EQ(out.size(), 2u);
    const Tubelet& a = out[0];
    ASSERT_TRUE(a.joint.present());
    const Vec3d t0(a.t), t1(out[1].t), b = normalize(cross(t0, t1));
    const Sym2<double> m = sym2_cast<double>(a.m1);
    const Eigen2 ea = eigen(m);
    for (int k = 0; k < 32; ++k) {
      // A point on the end section boundary (slightly inside), in a's frame at v = L.
      const double phi = 2 * kPi * k / 32;
      const double c = std::cos(ea.theta), sn = std::sin(ea.theta);
      const double ra = 1 / std::sqrt(ea.large), rb = 1 / std::sqrt(ea.small);
      const double px = ra * std::cos(phi), py = rb * std::sin(phi);
      const double wx = 0.999 * (c * px - sn * py), wy = 0.999 * (sn * px + c * py);
      const Vec3d offset = wx * Vec3d(a.u1) + wy * Vec3d(a.u2);
      for (int j = 0; j <= 8; ++j) {
        const double angle = bend * j / 8;
        const Vec3d turned =
            std::cos(angle) * offset + std::sin(angle) * cross(b, offset) + ((1 - std::cos(angle)) * dot(b, offset)) * b;
        const Vec3d p = Vec3d(a.c0) + double(a.length) * t0 + turned;
        ASSERT_TRUE(tubelet_contains(a, p)) << "bend " << bend << " point " << k << " angle " << angle;
        ++checked;
      }
    }
  }
  RecordProperty("points_checked", std::to_string(checked));
}

// Clipped and extended tubelets (mitred ends) and round joints keep conservative boxes: every
// point inside them, found by rejection sampling around each, lies in its box.
TEST(Tubelet, BoundsHoldMitredAndRoundTubelets) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  std::size_t inside = 0;
  for (const JointMode mode : {JointMode::miter, JointMode::round}) {
    TubeletSettings s;
    s.joints = mode;
    for (int n = 0; n < 60; ++n) {
      const double bend = 150 * u(rng) * kPi / 180, r1 = 0.5 + 2 * u(rng), r2 = r1 / (1 + 19 * u(rng));
      const double L = (3 + 5 * u(rng)) * r1;
      std::vector<Tubelet> out;
      append_tubelets(element_along(1, {{-L, 0, 0}, {0, 0, 0}, {L * std::cos(bend), L * std::sin(bend), 0}},
                                    {kPi * u(rng), 0.1, 0.2}, {r1, 1.2 * r1, r1}, {r2, r2, 1.3 * r2}),
                      0, s, out);
      for (const Tubelet& tb : out) {
        const Box3f box = tubelet_bounds(tb);
        const double R = 1.5 * std::max<double>(tb.radius_bound, tb.joint.a + tb.joint.c);
        for (int k = 0; k < 400; ++k) {
          const double v = tb.vmin - R + (tb.vmax - tb.vmin + 2 * R) * u(rng);
          const Vec3d p = local_to_world(tb, R * (2 * u(rng) - 1), R * (2 * u(rng) - 1), v);
          if (!tubelet_contains(tb, p)) continue;
          ++inside;
          for (int i = 0; i < 3; ++i) {
            ASSERT_GE(p[i], box.lo[i]) << joint_mode_name(mode) << " axis " << i;
            ASSERT_LE(p[i], box.hi[i]) << joint_mode_name(mode) << " axis " << i;
          }
        }
      }
    }
  }
  EXPECT_GT(inside, 2000u);
}

}  // namespace
}  // namespace de
