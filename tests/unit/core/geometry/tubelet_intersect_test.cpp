// The ray–tubelet intersector on cases with closed-form answers: circular and elliptic tubes,
// the axis-parallel (linear) case, ranges, caps, normals, and re-intersection from a hit.
#include "core/geometry/tubelet_intersect.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// A tubelet along +x from the origin: section (r1 along y, r2 along z) at v = 0 and (e1, e2)
// at v = L, axes aligned.
Tubelet along_x(double L, double r1, double r2, double e1, double e2, double vmin, double vmax,
                std::uint8_t caps = 0) {
  return make_tubelet({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, L, r1, r2, ellipse_form(0, e1, e2), vmin, vmax, caps);
}

template <class Fn>
void for_each_variant(Fn&& fn) {
  fn("double/blinn", &intersect_tubelet<double, CubicMethod::blinn>);
  fn("double/bracketed", &intersect_tubelet<double, CubicMethod::bracketed>);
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
  const Tubelet tb = make_tubelet({50, -20, 7}, normalize(Vec3d{0.2, 1, -0.4}), normalize(Vec3d{1, 0, 0.5}), 8,
                                  1.5, 1.0, ellipse_form(0.1, 1.2, 1.1), 0.8, 7.2, 0);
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

}  // namespace
}  // namespace de
