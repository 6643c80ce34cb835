// The built-in scenes: valid elements with the geometry their names promise.
#include "core/demo/demo_scenes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/geometry/tubelet.h"

namespace de {
namespace {

TEST(DemoScenes, EveryDemoSceneIsValid) {
  for (const std::string& name : demo_scene_names()) {
    const DataSet d = demo_scene(name, 3);
    ASSERT_FALSE(d.elements.empty()) << name;
    for (const Element& e : d.elements) EXPECT_EQ(check_element(e, AxisCheck::q1_and_q2), "") << name << " " << e.id;
  }
  EXPECT_THROW(demo_scene("nonsense"), std::invalid_argument);
}

TEST(DemoScenes, HelixCentresLieOnTheHelixAndItsSectionTurns) {
  const double R = 12, pitch = 10, turns = 3, section_turns = 3;
  const Element e = helix(1, R, pitch, turns, 2.5, 1.0, section_turns, 61);
  for (const Sample& s : e.samples) EXPECT_NEAR(std::hypot(s.c.x, s.c.y), R, 1e-12);
  EXPECT_NEAR(e.samples.back().c.z, pitch * turns, 1e-12);
  // The section turns relative to the transported frame: its angle against the helix normal
  // (pointing to the axis) changes along the element.
  auto angle_to_normal = [&](std::size_t k) {
    const Sample& s = e.samples[k];
    const Vec3d to_axis = normalize(Vec3d{-s.c.x, -s.c.y, 0});
    return std::fabs(dot(s.q1, to_axis));
  };
  double lo = 1, hi = 0;
  for (std::size_t k = 0; k < e.samples.size(); ++k) {
    lo = std::min(lo, angle_to_normal(k));
    hi = std::max(hi, angle_to_normal(k));
  }
  EXPECT_LT(lo, 0.2);
  EXPECT_GT(hi, 0.9);
}

TEST(DemoScenes, TorusIsAClosedRing) {
  const Element e = torus(1, 16, 3, 49);
  EXPECT_LT(length(e.samples.front().c - e.samples.back().c), 1e-12);
  for (const Sample& s : e.samples) {
    EXPECT_NEAR(length(s.c), 16, 1e-12);
    EXPECT_EQ(s.r1, 3);
  }
}

TEST(DemoScenes, PopulationIsDeterministicAndDeLike) {
  const DataSet a = random_population(50, 9), b = random_population(50, 9), c = random_population(50, 10);
  ASSERT_EQ(a.elements.size(), 50u);
  EXPECT_EQ(a.elements[17].samples[3].c, b.elements[17].samples[3].c);
  EXPECT_FALSE(a.elements[17].samples[3].c == c.elements[17].samples[3].c);
  for (const Element& e : a.elements) {
    // Thin at the extrema, widest inside.
    const double end_r = std::max(e.samples.front().r1, e.samples.back().r1);
    double mid_r = 0;
    for (const Sample& s : e.samples) mid_r = std::max(mid_r, s.r1);
    EXPECT_LT(end_r, 0.2 * mid_r);
    EXPECT_GE(e.samples.front().r1, e.samples.front().r2);
    for (const Sample& s : e.samples)
      for (int i = 0; i < 3; ++i) EXPECT_TRUE(s.c[i] > -64 && s.c[i] < 192);
  }
}

TEST(DemoScenes, StraightTubeTubeletsAreTheTube) {
  std::vector<Tubelet> t;
  append_tubelets(straight_tube(1, 40, 3, 1.5, 9), 0, TubeletSettings{}, t);
  ASSERT_EQ(t.size(), 8u);
  EXPECT_TRUE(tubelet_contains(t[3], {17.5, 2.9, 0}));
  EXPECT_FALSE(tubelet_contains(t[3], {17.5, 0, 1.6}));
}

}  // namespace
}  // namespace de
