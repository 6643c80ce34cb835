#include "core/render/element_colors.h"

#include <gtest/gtest.h>

#include "core/demo/demo_scenes.h"
#include "core/render/render_scene.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

TEST(ColorBy, NamesRoundTripAndUnknownNamesAreRefused) {
  for (const ColorByName& n : color_by_names()) {
    EXPECT_EQ(parse_color_by(n.name), n.by);
    EXPECT_STREQ(color_by_name(n.by), n.name);
  }
  EXPECT_EQ(parse_color_by("scalar"), ColorBy::scalar_difference);
  EXPECT_EQ(parse_color_by("Length"), std::nullopt);
  EXPECT_EQ(parse_color_by(""), std::nullopt);
}

TEST(ElementColors, MapsRunFromTheShortestToTheLongestElement) {
  const DataSet d = demo_scene("population", 3);
  std::vector<const Element*> all;
  for (const Element& e : d.elements) all.push_back(&e);
  EmbreeDevice& device = test_device();
  const RenderScene scene(device, all, TubeletSettings{});
  const std::vector<Vec3f> by_length = element_colors(scene, ColorBy::length);
  ASSERT_EQ(by_length.size(), all.size());
  std::size_t shortest = 0, longest = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    if (scene.elements()[i].linear_length < scene.elements()[shortest].linear_length) shortest = i;
    if (scene.elements()[i].linear_length > scene.elements()[longest].linear_length) longest = i;
  }
  // Viridis: dark purple at the low end, yellow at the high end.
  EXPECT_LT(by_length[shortest].y, 0.01f);
  EXPECT_GT(by_length[longest].x, 0.8f);
  // Colours by id are stable: the same id, the same colour, in any scene.
  const RenderScene one(device, {all[5]}, TubeletSettings{});
  EXPECT_EQ(element_colors(one, ColorBy::id)[0], element_colors(scene, ColorBy::id)[5]);
}

}  // namespace
}  // namespace de
