// The ray–tubelet intersector on cases with closed-form answers: circular and elliptic tubes,
// the axis-parallel (linear) case, ranges, caps, normals, and re-intersection from a hit.
#include "core/geometry/tubelet_intersect.h"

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

constexpr float kInf = std::numeric_limits<float>::infinity();

// A tubelet along +x from the origin: section (r1 along y, r2 along z) at v = 0 and (e1, e2)
// at v = L, axes aligned.
Tubelet along_x(double L, double r1, double r2, double e1, double e2, double vmin, double vmax, std::uint8_t caps = 0) {
  return make_tubelet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, L, r1, r2, ellipse_form(0, e1, e2), vmin, vmax, caps);
}

template <class Fn>
void for_each_variant(Fn&& fn) {
  fn("double/blinn", [](const Tubelet& tb, const Vec3f& o, const Vec3f& d, float tn, float tf, TubeletHit& h) {
    return intersect_tubelet<double, CubicMethod::blinn>(tb, o, d, tn, tf, h);
  });
  fn("double/bracketed", [](const Tubelet& tb, const Vec3f& o, const Vec3f& d, float tn, float tf, TubeletHit& h) {
    return intersect_tubelet<double, CubicMethod::bracketed>(tb, o, d, tn, tf, h);
  });
}
using Fn = bool (*)(const Tubelet&, const Vec3f&, const Vec3f&, float, float, TubeletHit&);

// F(p) − 1 of a tubelet at a world point (double).
double implicit(const Tubelet& tb, const Vec3d& p) {
  const Vec3d r = p - Vec3d(tb.c0);
  return tb.section(dot(r, Vec3d(tb.t))).quad(dot(r, Vec3d(tb.u1)), dot(r, Vec3d(tb.u2))) - 1;
}

TEST(TubeletIntersect, CircularTubeFromTheSideHitsAtDistanceMinusRadius) {
  const Tubelet tb = along_x(10, 2, 2, 2, 2, 0, 10);
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    ASSERT_TRUE(fn(tb, {5, -10, 0}, {0, 1, 0}, 0, kInf, h)) << name;
    EXPECT_NEAR(h.t, 8.0f, 1e-5f) << name;
    EXPECT_NEAR(h.v, 5.0f, 1e-5f) << name;
    const Vec3f n = normalize(h.normal);
    EXPECT_NEAR(n.y, -1.0f, 1e-6f) << name;
    EXPECT_FALSE(h.cap);
  });
}

TEST(TubeletIntersect, EllipticTubeAlongEachAxis) {
  const Tubelet tb = along_x(10, 3, 0.5, 3, 0.5, 0, 10);
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    ASSERT_TRUE(fn(tb, {4, -10, 0}, {0, 1, 0}, 0, kInf, h));
    EXPECT_NEAR(h.t, 7.0f, 1e-5f) << name;
    ASSERT_TRUE(fn(tb, {4, 0, 10}, {0, 0, -1}, 0, kInf, h));
    EXPECT_NEAR(h.t, 9.5f, 1e-5f) << name;
  });
}

TEST(TubeletIntersect, ConeLikeTaperMatchesTheLinearInterpolationOfForms) {
  // Circular sections r0 = 2 → r1 = 1: M(v) = 1/4 + v/L·(1 − 1/4), so r(v) = 1/sqrt(M(v)).
  const double L = 8;
  const Tubelet tb = along_x(L, 2, 2, 1, 1, 0, L);
  for (double v : {0.5, 2.0, 4.0, 7.5}) {
    const double r = 1 / std::sqrt(0.25 + v / L * 0.75);
    for_each_variant([&](const char* name, Fn fn) {
      TubeletHit h;
      ASSERT_TRUE(fn(tb, {float(v), 0, 10}, {0, 0, -1}, 0, kInf, h)) << name;
      EXPECT_NEAR(h.t, 10 - r, 2e-5) << name << " v " << v;
    });
  }
}

TEST(TubeletIntersect, AxisParallelRayIsTheLinearCase) {
  // Inside a tapering tube, a ray along the axis at offset y0 meets the wall where r(v) = y0.
  const double L = 8, y0 = 1.5;
  const Tubelet tb = along_x(L, 2, 2, 1, 1, 0, L);
  const double v_hit = (1 / (y0 * y0) - 0.25) / 0.75 * L;
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    ASSERT_TRUE(fn(tb, {-5, float(y0), 0}, {1, 0, 0}, 0, kInf, h)) << name;
    EXPECT_NEAR(h.t, 5 + v_hit, 1e-5) << name;
    // From the thin end backwards, the same ray stays inside the widening tube: no hit.
    EXPECT_FALSE(fn(tb, {20, 0.5f, 0}, {-1, 0, 0}, 0, kInf, h)) << name;
  });
}

TEST(TubeletIntersect, RootsOutsideTheAxisRangeAreRejected) {
  const Tubelet tb = along_x(10, 2, 2, 2, 2, 1, 9);  // shortened by 0.1
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    EXPECT_FALSE(fn(tb, {0.5f, -10, 0}, {0, 1, 0}, 0, kInf, h)) << name << ": hit in the gap at the start";
    EXPECT_FALSE(fn(tb, {9.5f, -10, 0}, {0, 1, 0}, 0, kInf, h)) << name << ": hit in the gap at the end";
    EXPECT_TRUE(fn(tb, {1.5f, -10, 0}, {0, 1, 0}, 0, kInf, h)) << name;
  });
}

TEST(TubeletIntersect, RespectsTnearAndTfar) {
  const Tubelet tb = along_x(10, 2, 2, 2, 2, 0, 10);
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    EXPECT_FALSE(fn(tb, {5, -10, 0}, {0, 1, 0}, 0, 7.9f, h)) << name;
    ASSERT_TRUE(fn(tb, {5, -10, 0}, {0, 1, 0}, 8.1f, kInf, h)) << name;  // the far wall
    EXPECT_NEAR(h.t, 12.0f, 1e-5f) << name;
    EXPECT_GT(normalize(h.normal).y, 0.999f) << name;  // outward at the far wall
  });
}

TEST(TubeletIntersect, CapsCloseTheEnds) {
  const Tubelet open = along_x(10, 2, 2, 2, 2, 1, 9);
  const Tubelet closed = along_x(10, 2, 2, 2, 2, 1, 9, Tubelet::kCapAtMin | Tubelet::kCapAtMax);
  for_each_variant([&](const char* name, Fn fn) {
    TubeletHit h;
    EXPECT_FALSE(fn(open, {-5, 0.5f, 0}, {1, 0, 0}, 0, kInf, h)) << name;
    ASSERT_TRUE(fn(closed, {-5, 0.5f, 0}, {1, 0, 0}, 0, kInf, h)) << name;
    EXPECT_NEAR(h.t, 6.0f, 1e-5f);
    EXPECT_TRUE(h.cap);
    EXPECT_NEAR(normalize(h.normal).x, -1.0f, 1e-6f);
    ASSERT_TRUE(fn(closed, {20, 0.5f, 0}, {-1, 0, 0}, 0, kInf, h)) << name;
    EXPECT_NEAR(h.t, 11.0f, 1e-5f);
    EXPECT_NEAR(normalize(h.normal).x, 1.0f, 1e-6f);
    // A side hit still wins when it is nearer than the cap.
    ASSERT_TRUE(fn(closed, {5, -10, 0}, {0, 1, 0}, 0, kInf, h)) << name;
    EXPECT_FALSE(h.cap);
  });
}

TEST(TubeletIntersect, NormalIsTheGradientOfTheImplicitFunction) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(-1, 1);
  const Tubelet tb = make_tubelet({1, 2, 3}, normalize(Vec3d{1, 1, 0.3}), normalize(Vec3d{-1, 1, 0}), 6, 2, 0.7,
                                  ellipse_form(0.15, 1.4, 0.9), 0.6, 5.4, 0);
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3d target = Vec3d(tb.c0) + 3.0 * Vec3d(tb.t) + Vec3d{u(rng), u(rng), u(rng)};
    const Vec3d d = normalize(Vec3d{u(rng), u(rng), u(rng)});
    TubeletHit h;
    if (!intersect_tubelet(tb, Vec3f(target - 20.0 * d), Vec3f(d), 0.0f, kInf, h)) continue;
    ++hits;
    const Vec3d p = Vec3d(Vec3f(target - 20.0 * d)) + double(h.t) * Vec3d(Vec3f(d));
    EXPECT_NEAR(implicit(tb, p), 0, 1e-5) << "hit point off the surface";
    const double e = 1e-6;
    const Vec3d grad{(implicit(tb, p + Vec3d{e, 0, 0}) - implicit(tb, p - Vec3d{e, 0, 0})) / (2 * e),
                     (implicit(tb, p + Vec3d{0, e, 0}) - implicit(tb, p - Vec3d{0, e, 0})) / (2 * e),
                     (implicit(tb, p + Vec3d{0, 0, e}) - implicit(tb, p - Vec3d{0, 0, e})) / (2 * e)};
    EXPECT_GT(dot(normalize(grad), normalize(Vec3d(h.normal))), 1 - 1e-6);
    // Outward normal: against the ray where it enters, along it where it leaves (a ray can
    // enter through an open end and meet the wall from inside).
    const bool entering = implicit(tb, p - 1e-3 * d) > 0;
    EXPECT_EQ(dot(Vec3d(h.normal), d) < 0, entering);
  }
  EXPECT_GT(hits, 200);
}

TEST(TubeletIntersect, ReintersectFromAHitFindsTheFarSideNotItself) {
  std::mt19937_64 rng(test_seed() + 7);
  std::uniform_real_distribution<double> u(-1, 1);
  const Tubelet tb = make_tubelet({50, -20, 7}, normalize(Vec3d{0.2, 1, -0.4}), normalize(Vec3d{1, 0, 0.5}), 8, 1.5, 1.0,
                                  ellipse_form(0.1, 1.2, 1.1), 0.8, 7.2, 0);
  int through = 0;
  for (int i = 0; i < 5000; ++i) {
    const Vec3d target = Vec3d(tb.c0) + 4.0 * Vec3d(tb.t) + 0.8 * Vec3d{u(rng), u(rng), u(rng)};
    const Vec3d d = normalize(Vec3d{u(rng), u(rng), u(rng)});
    const Vec3f o(target - 30.0 * d), df(d);
    TubeletHit first;
    if (!intersect_tubelet(tb, o, df, 0.0f, kInf, first)) continue;
    // Continue from the hit point moved a little into the tube along the normal, as a renderer
    // offsets a secondary ray along the normal. (An offset along the ray instead, tnear = 1e-4,
    // re-entered the same wall for grazing rays: the float hit point lies up to an ulp off the
    // surface, and at a grazing angle θ the ray meets it again after ulp / sin θ.)
    const Vec3f p = o + first.t * df - 1e-3f * normalize(first.normal);
    TubeletHit second;
    if (intersect_tubelet(tb, p, df, 0.0f, kInf, second)) {
      ++through;
      EXPECT_GT(second.t, 1e-3f) << "re-hit itself";
      EXPECT_GT(dot(Vec3d(second.normal), d), 0) << "the second hit leaves the tube";
    }
  }
  EXPECT_GT(through, 500);
}

// Joined tubelets (mitred planes, sections held beyond [0, L], caps on the planes, round-joint
// spheroids) against a dense scan of the point-in-tubelet test in double along each ray, on
// fresh random bent elements with eccentric sections: the first point inside, bisected to
// 1e-12, is where the kernel must hit.
TEST(TubeletIntersect, JoinedTubeletsAgreeWithADenseScanOfTheSolid) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  int compared = 0, grazing = 0, misses = 0, slivers = 0;
  double worst = 0;
  for (const JointMode mode : {JointMode::miter, JointMode::round}) {
    TubeletSettings s;
    s.joints = mode;
    for (int n = 0; n < 25; ++n) {
      const double bend = (150 * u(rng)) * std::numbers::pi / 180, r1 = 0.5 + 2 * u(rng), r2 = r1 / (1 + 19 * u(rng));
      const double L = (3 + 5 * u(rng)) * r1;
      const Element e = element_along(1, {{-L, 0, 0}, {0, 0, 0}, {L * std::cos(bend), L * std::sin(bend), 0}},
                                      {std::numbers::pi * u(rng), 0.1, 0.15}, {r1, 1.3 * r1, r1}, {r2, r2, 1.2 * r2});
      std::vector<Tubelet> tubes;
      append_tubelets(e, 0, s, tubes);
      for (const Tubelet& tb : tubes) {
        const Box3f box = tubelet_bounds(tb);
        const Vec3d lo(box.lo), hi(box.hi), ext = hi - lo;
        const double size = length(ext);
        for (int r = 0; r < 40; ++r) {
          const Vec3d aim{lo.x + u(rng) * ext.x, lo.y + u(rng) * ext.y, lo.z + u(rng) * ext.z};
          const Vec3d d = normalize(Vec3d{g(rng), g(rng), g(rng)});
          const Vec3f org(aim - 2 * size * d), dir(d);
          const Vec3d o(org), dd(dir);
          // The scan: the ray crosses the box within t ∈ [size, 3·size].
          const int steps = 4000;
          double first = -1, inside_run = 0;
          for (int k = 0; k <= steps; ++k) {
            const double t = size + 2 * size * k / steps;
            if (tubelet_contains(tb, o + t * dd)) {
              if (first < 0) first = t;
              inside_run += 2 * size / steps;
            } else if (first >= 0) {
              break;
            }
          }
          TubeletHit h;
          const bool hit = intersect_tubelet(tb, org, dir, 0.0f, kInf, h);
          if (first >= 0) {
            double a = first - 2 * size / steps, b = first;  // outside at a, inside at b
            for (int it = 0; it < 80 && b - a > 1e-12 * size; ++it) {
              const double m = 0.5 * (a + b);
              (tubelet_contains(tb, o + m * dd) ? b : a) = m;
            }
            if (!hit) {
              // Only a sliver thinner than the scan's steps may be missed.
              EXPECT_LE(inside_run, 4 * size / steps) << joint_mode_name(mode) << " bend " << bend;
              ++misses;
              continue;
            }
            // A hit at incidence θ is only defined to the frame's float rounding over cos θ along
            // the ray: compare surface offsets (the along-ray error times cos θ), and leave hits
            // that graze a face (cos θ < 0.05) to the count.
            const double cos_theta = std::fabs(dot(Vec3d(h.normal), dd)) / length(Vec3d(h.normal));
            if (cos_theta < 0.05) {
              ++grazing;
              continue;
            }
            if (double(h.t) < b - 1e-5 * size / cos_theta) {
              // An earlier sliver, thinner than the scan's steps: genuine if the kernel's hit is
              // an entry (just past it the ray is inside).
              EXPECT_TRUE(tubelet_contains(tb, o + (double(h.t) + 1e-7 * size) * dd))
                  << joint_mode_name(mode) << " bend " << bend << " t " << h.t << " scan " << b;
              ++slivers;
              continue;
            }
            const double err = std::fabs(double(h.t) - b) / size * cos_theta;
            worst = std::max(worst, err);
            EXPECT_LT(err, 1e-5) << joint_mode_name(mode) << " bend " << bend << " t " << h.t << " scan " << b;
            ++compared;
          } else if (hit) {
            ++grazing;  // a hit the scan did not see: a graze, points just past it are not inside
          }
        }
      }
    }
  }
  EXPECT_GT(compared, 1000);
  EXPECT_LT(grazing, compared / 50);
  RecordProperty("compared", std::to_string(compared));
  RecordProperty("worst_relative_error", std::to_string(worst));
  RecordProperty("grazing_hits", std::to_string(grazing));
  RecordProperty("slivers_the_kernel_missed", std::to_string(misses));
  RecordProperty("slivers_the_scan_missed", std::to_string(slivers));
}

// Step 0's float test only drops rays the double kernel misses: on every stability family
// (radius ratios to 10⁴, eccentricities to 10³, centres 10⁵ out, lengths 10⁻³ to 10³, grazing
// rays, rays along the axis, rays from the surface) and on rays aimed into the boxes of bent elements' tubelets, no ray
// that intersect_tubelet_exact hits is rejected, and the test rejects a good share of misses.
TEST(TubeletIntersect, FloatRejectNeverDropsAHit) {
  std::size_t hits = 0, misses = 0, rejected = 0;
  auto check = [&](const Tubelet& tb, const Vec3f& org, const Vec3f& dir, float tnear, float tfar) {
    TubeletHit h;
    const bool hit = intersect_tubelet_exact(tb, org, dir, tnear, tfar, h);
    const bool dropped = tubelet_detail::surely_missed(tb, org, dir, tnear, tfar);
    ASSERT_FALSE(hit && dropped) << "a hit at t " << h.t << " rejected";
    hits += hit;
    misses += !hit;
    rejected += dropped;
  };
  for (const stability::Family family : stability::all_families())
    for (const auto& c : stability::make_family(family, 20000, test_seed() + unsigned(family)))
      check(c.tubelet, c.org, c.dir, c.tnear, c.tfar);
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> g(0, 1);
  for (int n = 0; n < 40; ++n) {
    TubeletSettings s;
    s.joints = n % 2 ? JointMode::round : JointMode::miter;
    const double bend = 2.5 * u(rng), r1 = 0.5 + 2 * u(rng), r2 = r1 / (1 + 19 * u(rng)), L = (3 + 20 * u(rng)) * r1;
    std::vector<Tubelet> tubes;
    append_tubelets(element_along(1, {{-L, 0.3 * L, 0.2 * L}, {0, 0, 0}, {L * std::cos(bend), L * std::sin(bend), 0.5 * L}},
                                  {std::numbers::pi * u(rng), 0.1, 0.15}, {r1, 1.3 * r1, r1}, {r2, r2, 1.2 * r2}),
                    0, s, tubes);
    for (const Tubelet& tb : tubes) {
      const Box3f box = tubelet_bounds(tb);
      const Vec3d lo(box.lo), ext = Vec3d(box.hi) - lo;
      for (int r = 0; r < 400; ++r) {
        const Vec3d aim{lo.x + u(rng) * ext.x, lo.y + u(rng) * ext.y, lo.z + u(rng) * ext.z};
        const Vec3d d = normalize(Vec3d{g(rng), g(rng), g(rng)});
        check(tb, Vec3f(aim - 2 * length(ext) * d), Vec3f(d), 0.0f, kInf);
      }
    }
  }
  RecordProperty("rejected_share_of_misses", std::to_string(double(rejected) / double(misses)));
  EXPECT_GT(hits, 50000u);
  EXPECT_GT(rejected, misses / 10);
}

}  // namespace
}  // namespace de
