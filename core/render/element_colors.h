// What colours an element: a stable hue per element id, or a colour map over the scene's range
// of one of its statistics. The names ("id", "length", "scalar") are the ones requests and the
// command line use, parsed here only.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/util/vec3.h"

namespace de {

class RenderScene;

enum class ColorBy { id, length, scalar_difference };

// Every choice with its name, in the order messages list them.
struct ColorByName {
  ColorBy by;
  const char* name;
};
std::span<const ColorByName> color_by_names();
const char* color_by_name(ColorBy by);
std::optional<ColorBy> parse_color_by(std::string_view name);

// The range the colour map spans: the scene's least and greatest value of the quantity (none
// for colour by id). A legend shows it.
struct ColorRange {
  double lo = 0, hi = 0;
};
std::optional<ColorRange> color_range(const RenderScene& scene, ColorBy by);

// The colour map's stops, evenly spaced from lo to hi, as 8-bit sRGB (for a legend).
std::array<std::array<unsigned char, 3>, 5> color_map_stops_srgb8();

// What a highlighted element is drawn in (linear RGB): an orange no colour map or id hue is.
inline constexpr Vec3f kHighlightColor{1.0f, 0.32f, 0.0f};

// The colour of every element in the scene (linear RGB), by position; the element with id
// `highlight`, if any, in kHighlightColor.
std::vector<Vec3f> element_colors(const RenderScene& scene, ColorBy by, std::optional<std::uint64_t> highlight = {});

}  // namespace de
