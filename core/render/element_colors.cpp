#include "core/render/element_colors.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "core/render/render_scene.h"
#include "core/util/random.h"

namespace de {

namespace {

constexpr std::array<ColorByName, 6> kNames{{
    {ColorBy::id, "id"},
    {ColorBy::length, "length"},
    {ColorBy::scalar_difference, "scalar"},
    {ColorBy::sigma, "sigma"},
    {ColorBy::eccentricity, "eccentricity"},
    {ColorBy::curvature, "curvature"},
}};

// The per-sample quantity a choice colours by, if it is one.
std::optional<SampleQuantity> sample_quantity(ColorBy by) {
  switch (by) {
    case ColorBy::sigma: return SampleQuantity::sigma;
    case ColorBy::eccentricity: return SampleQuantity::eccentricity;
    case ColorBy::curvature: return SampleQuantity::curvature;
    default: return std::nullopt;
  }
}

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
  const auto widen = [&r](double v) {
    r.lo = std::min(r.lo, v);
    r.hi = std::max(r.hi, v);
  };
  if (const std::optional<SampleQuantity> q = sample_quantity(by)) {
    for (const float v : scene.sample_values(*q)) widen(v);
  } else {
    for (const SceneElement& e : scene.elements()) widen(by == ColorBy::length ? e.linear_length : e.scalar_difference);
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

Vec3f faint_colour(const Vec3f& c) {
  const float grey = 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;  // luminance (linear Rec. 709)
  const Vec3f desaturated = Vec3f{grey, grey, grey} + kFaintSaturation * (c - Vec3f{grey, grey, grey});
  return kFaintColourWeight * desaturated + (1 - kFaintColourWeight) * Vec3f{kFaintGrey, kFaintGrey, kFaintGrey};
}

ElementPalette::ElementPalette(const RenderScene& scene, const PaletteOptions& options)
    : scene_(scene), range_(color_range(scene, options.by)) {
  const auto& el = scene.elements();
  if (const std::optional<SampleQuantity> q = sample_quantity(options.by)) {
    samples_ = &scene.sample_values(*q);
  } else {
    colours_.resize(el.size());
    for (std::size_t i = 0; i < el.size(); ++i) {
      if (options.by == ColorBy::id) {
        const Vec3f c = hsv(unit_float(splitmix64(el[i].id)), 0.55f, 0.92f);
        colours_[i] = {std::pow(c.x, 2.2f), std::pow(c.y, 2.2f), std::pow(c.z, 2.2f)};  // to linear
        continue;
      }
      const double v = options.by == ColorBy::length ? el[i].linear_length : el[i].scalar_difference;
      colours_[i] = colour_map(range_->hi > range_->lo ? float((v - range_->lo) / (range_->hi - range_->lo)) : 0.5f);
    }
  }
  if (options.in_focus) {
    faint_.resize(el.size());
    for (std::size_t i = 0; i < el.size(); ++i)
      faint_[i] = !std::binary_search(options.in_focus->begin(), options.in_focus->end(), el[i].id);
  }
  if (options.highlight)
    for (std::size_t i = 0; i < el.size(); ++i)
      if (el[i].id == *options.highlight) highlighted_ = std::uint32_t(i);
}

Vec3f ElementPalette::at(const HitSource& hit, float u) const {
  if (highlighted_ && hit.element == *highlighted_) return kHighlightColor;
  Vec3f c;
  if (samples_) {
    // The sample pair (k, k+1) of the hit, interpolated linearly in u.
    const std::size_t k = scene_.elements()[hit.element].first_sample + hit.segment;
    const float f = u > 0 ? std::min(u, 1.0f) : 0.0f;  // beyond the pair (a mitred end): its end; NaN: the start
    const double v = (1 - f) * (*samples_)[k] + f * (*samples_)[k + 1];
    c = colour_map(range_->hi > range_->lo ? float((v - range_->lo) / (range_->hi - range_->lo)) : 0.5f);
  } else {
    c = colours_[hit.element];
  }
  return !faint_.empty() && faint_[hit.element] ? faint_colour(c) : c;
}

}  // namespace de
