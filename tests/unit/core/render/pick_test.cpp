#include "core/render/pick.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <optional>

#include "core/demo/demo_scenes.h"
#include "core/render/renderer.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

// What a pick at a pixel centre reports is what the first frame's buffers hold there: the same
// element, the same sample pair, the same depth. Every pixel of two scenes, packets and single
// rays both.
// With a clipping band both cut their rays alike.
void expect_picks_match_the_image(const std::string& name, bool packets, std::optional<PlaneBand> clip = {},
                                  int min_hits_per_mille = 50) {
  const DataSet d = demo_scene(name, 2);
  const RenderScene scene(test_device(), pointers(d.elements), TubeletSettings{});
  RenderSettings s;
  s.width = 96;
  s.height = 64;
  s.packets = packets;
  s.clip = clip;
  const Camera camera = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer fb(s.width, s.height);
  render_frame(scene, camera, s, fb);
  int hits = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const std::size_t p = std::size_t(y) * s.width + x;
      const auto hit = pick(scene, camera, s.width, s.height, x + 0.5, y + 0.5, clip);
      ASSERT_EQ(hit.has_value(), fb.element()[p] != kNoElement) << name << " pixel " << x << ", " << y;
      if (!hit) continue;
      ++hits;
      EXPECT_EQ(hit->element_id, scene.elements()[fb.element()[p]].id);
      EXPECT_EQ(hit->segment, fb.segment()[p]);
      EXPECT_NEAR(hit->depth, fb.depth()[p], 1e-5f * fb.depth()[p]);
      EXPECT_NEAR(length(hit->point - camera.position), hit->depth, 1e-4f * hit->depth);
    }
  EXPECT_GT(hits, s.width * s.height * min_hits_per_mille / 1000) << "the scene fills part of the view";
}

TEST(Pick, AgreesWithTheFirstFrameAtEveryPixel) {
  expect_picks_match_the_image("helix", true);
  expect_picks_match_the_image("population", false);
}

TEST(Pick, AgreesWithTheFirstFrameThroughAClipPlaneAndASlab) {
  const DataSet d = demo_scene("population", 2);
  const RenderScene scene(test_device(), pointers(d.elements), TubeletSettings{});
  const Vec3d centre = 0.5 * (scene.bounds().lo + scene.bounds().hi);
  expect_picks_match_the_image("population", true, clip_band(centre, {0.3, -1, 0.2}), 10);
  expect_picks_match_the_image("population", false, clip_band(centre, {1, 0.5, 0}, 6), 5);
}

TEST(Pick, AClipPlaneInFrontOfAHitShowsWhatLiesBehindIt) {
  const DataSet d = demo_scene("population", 2);
  const RenderScene scene(test_device(), pointers(d.elements), TubeletSettings{});
  const Camera camera = fit_to_bounds(scene.bounds(), 1.0f);
  const Vec3d view = normalize(camera.target - camera.position);
  int behind = 0, tried = 0;
  for (int y = 2; y < 100; y += 4)
    for (int x = 2; x < 100; x += 4) {
      const auto front = pick(scene, camera, 100, 100, x, y);
      if (!front) continue;
      ++tried;
      // A plane facing away from the camera, just behind the hit: the front surface is cut away.
      const PlaneBand band = clip_band(front->point + 1e-3 * view, view);
      const auto after = pick(scene, camera, 100, 100, x, y, band);
      if (!after) continue;
      ++behind;
      EXPECT_GT(after->depth, front->depth);
      EXPECT_GE(band.signed_distance(after->point), -1e-3);
    }
  EXPECT_GT(tried, 10);
  EXPECT_GT(behind, 0) << "some tube lies behind another, or the ray sees the cut tube's inside";
}

// Straight down on a mitred bend along its binormal: the ray at the image centre lies in the
// joint's plane, which each of the two tubelets holds in its own float frame. It once fell
// between the two (missed with miter, hit with round, the pixel beside it hit).
TEST(Pick, SeesABendFromStraightAboveItsJoint) {
  Element e;
  e.id = 7;
  e.phi_max = 1;
  const double degree = std::numbers::pi / 180;
  Vec3d c{3.25, -1.5, 0.75};
  for (int k = 0; k < 6; ++k) {
    Sample s;
    s.c = c;
    s.r1 = s.r2 = 1;
    s.sigma = k / 5.0;
    e.samples.push_back(s);
    c += 8.0 * Vec3d{std::cos(40 * k * degree), std::sin(40 * k * degree), 0};
  }
  for (std::size_t k = 0; k < e.samples.size(); ++k) {
    const Vec3d t = sample_tangent(e, k);
    e.samples[k].q1 = {0, 0, 1};
    e.samples[k].q2 = cross(t, e.samples[k].q1);
  }
  for (const JointMode mode : {JointMode::miter, JointMode::round}) {
    TubeletSettings ts;
    ts.joints = mode;
    const RenderScene scene(test_device(), {&e}, ts);
    for (std::size_t j = 1; j + 1 < e.samples.size(); ++j) {
      Camera cam;
      cam.position = e.samples[j].c + Vec3d{0, 0, 20};
      cam.target = e.samples[j].c;
      cam.up = {1, 0, 0};
      for (const int size : {64, 65, 100}) {
        const auto hit = pick(scene, cam, size, size, size / 2.0, size / 2.0);
        ASSERT_TRUE(hit.has_value()) << joint_mode_name(mode) << " joint " << j << " image " << size;
        EXPECT_NEAR(hit->depth, 19, 1e-4) << joint_mode_name(mode) << " joint " << j << ": the tube's top";
      }
    }
  }
}

TEST(Pick, MissesOutsideTheScene) {
  const DataSet d = demo_scene("straight");
  const RenderScene scene(test_device(), pointers(d.elements), TubeletSettings{});
  const Camera camera = fit_to_bounds(scene.bounds(), 1.0f);
  EXPECT_TRUE(pick(scene, camera, 100, 100, 50, 50).has_value()) << "the centre shows the tube";
  EXPECT_FALSE(pick(scene, camera, 100, 100, 0.5, 0.5).has_value()) << "a corner shows background";
}

}  // namespace
}  // namespace de
