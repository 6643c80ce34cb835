#include "core/render/pick.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/demo/demo_scenes.h"
#include "core/render/renderer.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

// What a pick at a pixel centre reports is what the first frame's buffers hold there: the same
// element, the same sample pair, the same depth. Every pixel of two scenes, packets and single
// rays both.
void expect_picks_match_the_image(const std::string& name, bool packets) {
  const DataSet d = demo_scene(name, 2);
  const RenderScene scene(test_device(), pointers(d.elements), TubeletSettings{});
  RenderSettings s;
  s.width = 96;
  s.height = 64;
  s.packets = packets;
  const Camera camera = fit_to_bounds(scene.bounds(), float(s.width) / float(s.height));
  Framebuffer fb(s.width, s.height);
  render_frame(scene, camera, s, fb);
  int hits = 0;
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const std::size_t p = std::size_t(y) * s.width + x;
      const auto hit = pick(scene, camera, s.width, s.height, x + 0.5, y + 0.5);
      ASSERT_EQ(hit.has_value(), fb.element()[p] != kNoElement) << name << " pixel " << x << ", " << y;
      if (!hit) continue;
      ++hits;
      EXPECT_EQ(hit->element_id, scene.elements()[fb.element()[p]].id);
      EXPECT_EQ(hit->segment, fb.segment()[p]);
      EXPECT_NEAR(hit->depth, fb.depth()[p], 1e-5f * fb.depth()[p]);
      EXPECT_NEAR(length(hit->point - camera.position), hit->depth, 1e-4f * hit->depth);
    }
  EXPECT_GT(hits, s.width * s.height / 20) << "the scene fills part of the view";
}

TEST(Pick, AgreesWithTheFirstFrameAtEveryPixel) {
  expect_picks_match_the_image("helix", true);
  expect_picks_match_the_image("population", false);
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
