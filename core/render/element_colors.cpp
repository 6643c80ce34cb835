#include "core/render/element_colors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/render/render_scene.h"
#include "core/util/random.h"

namespace de {

namespace {

constexpr std::array<ColorByName, 3> kNames{{
    {ColorBy::id, "id"},
    {ColorBy::length, "length"},
    {ColorBy::scalar_difference, "scalar"},
}};

Vec3f hsv(float h, float s, float v) {
  const float h6 = 6 * (h - std::floor(h));
  const int i = int(h6);
  const float f = h6 - float(i), p = v * (1 - s), q = v * (1 - s * f), t = v * (1 - s * (1 - f));
  switch (i % 6) {
    case 0: return {v, t, p};
    case 1: return {q, v, p};
    case 2: return {p, v, t};
    case 3: return {p, q, v};
    case 4: return {t, p, v};
    default: return {v, p, q};
  }
}

// A perceptually ordered map (viridis, five stops, linear RGB).
constexpr std::array<Vec3f, 5> kStops = {Vec3f{0.072f, 0.004f, 0.125f}, Vec3f{0.036f, 0.104f, 0.319f},
                                         Vec3f{0.018f, 0.330f, 0.295f}, Vec3f{0.211f, 0.638f, 0.102f},
                                         Vec3f{0.888f, 0.807f, 0.015f}};

Vec3f colour_map(float x) {
  const auto& stops = kStops;
  x = std::clamp(x, 0.0f, 1.0f) * float(stops.size() - 1);
  const int i = std::min(int(x), int(stops.size()) - 2);
  const float f = x - float(i);
  return (1 - f) * stops[i] + f * stops[i + 1];
}

}  // namespace

std::span<const ColorByName> color_by_names() { return kNames; }

const char* color_by_name(ColorBy by) {
  for (const ColorByName& n : kNames)
    if (n.by == by) return n.name;
  return kNames[0].name;
}

std::optional<ColorBy> parse_color_by(std::string_view name) {
  for (const ColorByName& n : kNames)
    if (name == n.name) return n.by;
  return std::nullopt;
}

std::optional<ColorRange> color_range(const RenderScene& scene, ColorBy by) {
  if (by == ColorBy::id || scene.elements().empty()) return std::nullopt;
  ColorRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const SceneElement& e : scene.elements()) {
    const double v = by == ColorBy::length ? e.linear_length : e.scalar_difference;
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
  }
  return r;
}

std::array<std::array<unsigned char, 3>, 5> color_map_stops_srgb8() {
  std::array<std::array<unsigned char, 3>, 5> out{};
  const auto encode = [](float c) {
    const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(double(c), 1 / 2.4) - 0.055;
    return (unsigned char)std::lround(255 * std::clamp(s, 0.0, 1.0));
  };
  for (std::size_t i = 0; i < kStops.size(); ++i) out[i] = {encode(kStops[i].x), encode(kStops[i].y), encode(kStops[i].z)};
  return out;
}

namespace {

std::vector<Vec3f> base_colors(const RenderScene& scene, ColorBy by) {
  const auto& el = scene.elements();
  std::vector<Vec3f> out(el.size());
  if (by == ColorBy::id) {
    for (std::size_t i = 0; i < el.size(); ++i) {
      const Vec3f c = hsv(unit_float(splitmix64(el[i].id)), 0.55f, 0.92f);
      out[i] = {std::pow(c.x, 2.2f), std::pow(c.y, 2.2f), std::pow(c.z, 2.2f)};  // to linear
    }
    return out;
  }
  auto value = [&](const SceneElement& e) { return by == ColorBy::length ? e.linear_length : e.scalar_difference; };
  const std::optional<ColorRange> range = color_range(scene, by);
  if (!range) return out;
  const double lo = range->lo, hi = range->hi;
  for (std::size_t i = 0; i < el.size(); ++i)
    out[i] = colour_map(hi > lo ? float((value(el[i]) - lo) / (hi - lo)) : 0.5f);
  return out;
}

}  // namespace

std::vector<Vec3f> element_colors(const RenderScene& scene, ColorBy by, std::optional<std::uint64_t> highlight) {
  std::vector<Vec3f> out = base_colors(scene, by);
  if (highlight)
    for (std::size_t i = 0; i < out.size(); ++i)
      if (scene.elements()[i].id == *highlight) out[i] = kHighlightColor;
  return out;
}

}  // namespace de
