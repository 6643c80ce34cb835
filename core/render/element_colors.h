// What colours an element: a stable hue per element id, or a colour map over the scene's range
// of one of its statistics (the same colour along the element), or of a quantity that varies
// along it (interpolated between samples where a ray meets the element). The names ("id",
// "length", "scalar", "sigma", "eccentricity", "curvature") are the ones requests and the command
// line use, parsed here only.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/render/render_scene.h"
#include "core/util/vec3.h"

namespace de {

enum class ColorBy { id, length, scalar_difference, sigma, eccentricity, curvature };

// Every choice with its name, in the order messages list them.
struct ColorByName {
  ColorBy by;
  const char* name;
};
std::span<const ColorByName> color_by_names();
const char* color_by_name(ColorBy by);
std::optional<ColorBy> parse_color_by(std::string_view name);

// The range the colour map spans: the scene's least and greatest value of the quantity, over its
// elements or over all their samples (none for colour by id). A legend shows it.
struct ColorRange {
  double lo = 0, hi = 0;
};
std::optional<ColorRange> color_range(const RenderScene& scene, ColorBy by);

// The colour map's stops, evenly spaced from lo to hi, as 8-bit sRGB (for a legend).
std::array<std::array<unsigned char, 3>, 5> color_map_stops_srgb8();

// What a highlighted element is drawn in (linear RGB): an orange no colour map or id hue is.
inline constexpr Vec3f kHighlightColor{1.0f, 0.32f, 0.0f};

// How much of its own colour a faint element keeps; the rest is a light grey.
inline constexpr float kFaintSaturation = 0.25f, kFaintColourWeight = 0.35f, kFaintGrey = 0.6f;
Vec3f faint_colour(const Vec3f& c);

struct PaletteOptions {
  PaletteOptions(ColorBy by_ = ColorBy::id, std::optional<std::uint64_t> highlight_ = {},
                 const std::vector<std::uint64_t>* in_focus_ = nullptr)
      : by(by_), highlight(highlight_), in_focus(in_focus_) {}
  ColorBy by = ColorBy::id;
  std::optional<std::uint64_t> highlight;                // this element in kHighlightColor
  const std::vector<std::uint64_t>* in_focus = nullptr;  // set (sorted ids): the others faint
};

// The colours of one frame of a scene (linear RGB), made once per frame and then asked at every
// hit: which element, which of its sample pairs, and where between the two (u ∈ [0, 1]).
class ElementPalette {
 public:
  ElementPalette(const RenderScene& scene, const PaletteOptions& options);
  Vec3f at(const HitSource& hit, float u) const;
  // The colour of element `i` (by position) where a per-element colour applies; for a quantity
  // along the element, its colour at the first sample.
  Vec3f element(std::size_t i) const { return at({std::uint32_t(i), 0}, 0); }
  const std::optional<ColorRange>& range() const { return range_; }

 private:
  const RenderScene& scene_;
  const std::vector<float>* samples_ = nullptr;  // set: colour by this quantity along the elements
  std::optional<ColorRange> range_;
  std::vector<Vec3f> colours_;                // per element (when not by samples)
  std::vector<std::uint8_t> faint_;           // per element, when some are out of focus
  std::optional<std::uint32_t> highlighted_;  // position of the highlighted element
};

}  // namespace de
