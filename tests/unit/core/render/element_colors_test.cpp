#include "core/render/element_colors.h"

#include <gtest/gtest.h>

#include <limits>

#include "core/demo/demo_scenes.h"
#include "core/geometry/element_stats.h"
#include "core/render/render_scene.h"
#include "tests/unit/support/render_test_support.h"

namespace de {
namespace {

// Every element's colour (by position) in a frame with these options.
std::vector<Vec3f> colours(const RenderScene& scene, const PaletteOptions& options) {
  const ElementPalette palette(scene, options);
  std::vector<Vec3f> out;
  for (std::size_t i = 0; i < scene.elements().size(); ++i) out.push_back(palette.element(i));
  return out;
}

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
    const std::vector<Vec3f> plain = colours(scene, {by});
    const std::vector<Vec3f> lit = colours(scene, {by, scene.elements()[7].id});
    for (std::size_t i = 0; i < plain.size(); ++i) {
      if (i == 7) EXPECT_EQ(lit[i], kHighlightColor);
      else EXPECT_EQ(lit[i], plain[i]) << i;
    }
    EXPECT_EQ(colours(scene, {by, std::uint64_t(999999999)}), plain);  // an id not in the scene: nothing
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
  const std::vector<Vec3f> by_length = colours(scene, {ColorBy::length});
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
  EXPECT_EQ(colours(one, {ColorBy::id})[0], colours(scene, {ColorBy::id})[5]);
}

TEST(ElementColors, ElementsOutOfFocusAloneAreFaintLighterAndLessSaturated) {
  const DataSet d = demo_scene("population", 3);
  std::vector<const Element*> all;
  for (const Element& e : d.elements) all.push_back(&e);
  const RenderScene scene(test_device(), all, TubeletSettings{});
  const std::vector<std::uint64_t> focus{scene.elements()[2].id, scene.elements()[9].id};
  for (const ColorBy by : {ColorBy::id, ColorBy::scalar_difference}) {
    const std::vector<Vec3f> plain = colours(scene, {by}), faint = colours(scene, {by, std::nullopt, &focus});
    for (std::size_t i = 0; i < plain.size(); ++i) {
      if (i == 2 || i == 9) {
        EXPECT_EQ(faint[i], plain[i]) << i;
        continue;
      }
      EXPECT_EQ(faint[i], faint_colour(plain[i])) << i;
      const auto spread = [](const Vec3f& c) { return std::max({c.x, c.y, c.z}) - std::min({c.x, c.y, c.z}); };
      const auto luminance = [](const Vec3f& c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; };
      EXPECT_LT(spread(faint[i]), spread(plain[i]) + 1e-7f) << i;
      if (luminance(plain[i]) < kFaintGrey) {
        EXPECT_GT(luminance(faint[i]), luminance(plain[i])) << i;
      }
    }
  }
  // The highlight wins over faintness: a picked element out of focus is still found.
  const std::vector<Vec3f> lit = colours(scene, {ColorBy::id, scene.elements()[4].id, &focus});
  EXPECT_EQ(lit[4], kHighlightColor);
}

TEST(ElementColors, QuantitiesAlongAnElementSpanAllSamplesAndAreContinuousAtJoints) {
  const DataSet d = demo_scene("population", 3);
  std::vector<const Element*> all;
  for (const Element& e : d.elements) all.push_back(&e);
  const RenderScene scene(test_device(), all, TubeletSettings{});
  for (const ColorBy by : {ColorBy::sigma, ColorBy::eccentricity, ColorBy::curvature}) {
    // The range: the least and greatest value over every sample, from the data model in double.
    double lo = 1e300, hi = -1e300;
    for (const Element& e : d.elements) {
      const std::vector<double> kappa = centre_line_curvatures(e);
      for (std::size_t k = 0; k < e.samples.size(); ++k) {
        const double v = by == ColorBy::sigma          ? e.samples[k].sigma
                         : by == ColorBy::eccentricity ? section_eccentricity(e.samples[k])
                                                       : kappa[k];
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    const auto range = color_range(scene, by);
    ASSERT_TRUE(range.has_value());
    EXPECT_NEAR(range->lo, lo, 1e-6 * (1 + std::fabs(lo))) << color_by_name(by);
    EXPECT_NEAR(range->hi, hi, 1e-6 * (1 + std::fabs(hi))) << color_by_name(by);
    ASSERT_LT(range->lo, range->hi) << color_by_name(by);
    const ElementPalette palette(scene, {by});
    for (std::uint32_t i = 0; i < scene.elements().size(); ++i) {
      const std::size_t segments = d.elements[i].samples.size() - 1;
      for (std::uint32_t k = 1; k < segments; ++k) EXPECT_EQ(palette.at({i, k - 1}, 1), palette.at({i, k}, 0));
      EXPECT_EQ(palette.at({i, 0}, -3), palette.at({i, 0}, 0));  // u beyond the segment: clamped
      EXPECT_EQ(palette.at({i, 0}, std::numeric_limits<float>::quiet_NaN()), palette.at({i, 0}, 0));
    }
  }
  // σ runs from 0 to 1 along each element: the first sample takes the map's low end, the last its high end.
  const ElementPalette by_sigma(scene, {ColorBy::sigma});
  const std::uint32_t last = std::uint32_t(d.elements[0].samples.size() - 2);
  EXPECT_LT(by_sigma.at({0, 0}, 0).y, 0.01f);
  EXPECT_GT(by_sigma.at({0, last}, 1).x, 0.8f);
}

}  // namespace
}  // namespace de
