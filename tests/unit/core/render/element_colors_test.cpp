#include "core/render/element_colors.h"

#include <gtest/gtest.h>

#include "core/demo/demo_scenes.h"
#include "core/geometry/element_stats.h"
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

TEST(ElementColors, TheRangeIsTheScenesLeastAndGreatestValue) {
  const DataSet d = demo_scene("population", 3);
  std::vector<const Element*> all;
  double lo = 1e300, hi = -1e300, dlo = 1e300, dhi = -1e300;
  for (const Element& e : d.elements) {
    all.push_back(&e);
    lo = std::min(lo, linear_length(e)), hi = std::max(hi, linear_length(e));
    dlo = std::min(dlo, scalar_difference(e)), dhi = std::max(dhi, scalar_difference(e));
  }
  const RenderScene scene(test_device(), all, TubeletSettings{});
  const auto by_length = color_range(scene, ColorBy::length);
  ASSERT_TRUE(by_length.has_value());
  EXPECT_EQ(by_length->lo, lo);
  EXPECT_EQ(by_length->hi, hi);
  const auto by_scalar = color_range(scene, ColorBy::scalar_difference);
  ASSERT_TRUE(by_scalar.has_value());
  EXPECT_EQ(by_scalar->lo, dlo);
  EXPECT_EQ(by_scalar->hi, dhi);
  EXPECT_FALSE(color_range(scene, ColorBy::id).has_value());
}

TEST(ElementColors, TheHighlightedElementAloneTakesTheHighlightColour) {
  const DataSet d = demo_scene("population", 3);
  std::vector<const Element*> all;
  for (const Element& e : d.elements) all.push_back(&e);
  const RenderScene scene(test_device(), all, TubeletSettings{});
  for (const ColorBy by : {ColorBy::id, ColorBy::length}) {
    const std::vector<Vec3f> plain = element_colors(scene, by);
    const std::vector<Vec3f> lit = element_colors(scene, by, scene.elements()[7].id);
    for (std::size_t i = 0; i < plain.size(); ++i) {
      if (i == 7) EXPECT_EQ(lit[i], kHighlightColor);
      else EXPECT_EQ(lit[i], plain[i]) << i;
    }
    EXPECT_EQ(element_colors(scene, by, std::uint64_t(999999999)), plain);  // an id not in the scene: nothing
  }
}

TEST(ElementColors, TheLegendsStopsAreTheMapInSrgb) {
  // The map's ends: viridis' dark purple and yellow, encoded as a legend draws them.
  const auto stops = color_map_stops_srgb8();
  EXPECT_EQ(stops.front(), (std::array<unsigned char, 3>{76, 13, 99}));
  EXPECT_EQ(stops.back(), (std::array<unsigned char, 3>{242, 232, 33}));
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
