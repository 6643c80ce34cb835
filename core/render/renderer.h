// The renderer: ray casting of a RenderScene with shading in the manner of OSPRay's "scivis"
// renderer (paper §5.3): an ambient light, optionally occluded by N ambient-occlusion rays
// within a distance, plus one directional light with optional hard shadows. Frames accumulate
// progressively in a Framebuffer; tiles run in parallel over TBB; the image is deterministic
// for a seed. Only the rays a setting asks for are traced, and every frame counts them by kind.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/geometry/spatial_region.h"
#include "core/render/camera.h"
#include "core/render/element_colors.h"
#include "core/render/framebuffer.h"
#include "core/render/render_scene.h"

namespace de {

// Limits on what a request may ask for (the CLI and the server check against these).
inline constexpr int kMaxImageSide = 8192;
inline constexpr int kMaxAoSamples = 256;

struct RenderSettings {
  int width = 1024, height = 768;
  bool shadows = false;
  int ao_samples = 0;     // ambient-occlusion rays per pixel and frame
  float ao_distance = 0;  // reach of AO rays; 0: a tenth of the scene's diagonal
  ColorBy color_by = ColorBy::id;
  std::optional<std::uint64_t> highlight;  // this element (by id) is drawn in the highlight colour
  // Set: only these element ids (sorted) in full colour, the others faint (lighter, desaturated).
  std::shared_ptr<const std::vector<std::uint64_t>> in_focus;
  // Set: every ray (primary, shadow, AO) is traced only where it lies in this band, world
  // coordinates: a clipping plane or slab cuts into the elements.
  std::optional<PlaneBand> clip;
  Vec3f light_direction{0.35f, 0.45f, 1.0f};  // towards the light, world space
  float ambient = 0.35f;                      // ambient light intensity
  float diffuse = 0.75f;                      // directional light intensity
  Vec3f background{0.09f, 0.10f, 0.12f};
  std::uint64_t seed = 0;
  bool packets = true;  // trace primary rays as packets of 8
};

// "" when the settings are usable, else what is wrong (naming the field).
std::string check_settings(const RenderSettings& s);

struct RayCounts {
  std::uint64_t primary = 0, shadow = 0, ao = 0;
  std::uint64_t hits = 0;  // primary rays that hit an element
  std::uint64_t total() const { return primary + shadow + ao; }
  RayCounts& operator+=(const RayCounts& o) {
    primary += o.primary;
    shadow += o.shadow;
    ao += o.ao;
    hits += o.hits;
    return *this;
  }
};

// The most rays a frame of these settings traces per pixel (every primary ray hitting).
int max_rays_per_pixel(const RenderSettings& s);

// How a caller steers a long render (all optional): a server stops renders nobody waits for any
// more, and lets more urgent frames in between parts of a long one.
struct RenderControl {
  // Polled before each tile, from the rendering threads; true stops the frame.
  std::function<bool()> cancelled;
  // Called on the calling thread between parts of the frame of about `part_rays` rays each, with
  // no tile in flight (0: the frame is one part).
  std::function<void()> between_parts;
  std::uint64_t part_rays = 0;
};

// What render_frame throws when its control cancelled it; fb then holds a partial frame.
struct RenderCancelled : std::runtime_error {
  RenderCancelled() : std::runtime_error("render cancelled") {}
};

// Renders one more frame into fb (which must have the settings' size) and returns the rays it
// traced. The first frame after a reset uses pixel centres; later ones jitter within the pixel.
RayCounts render_frame(const RenderScene& scene, const Camera& camera, const RenderSettings& settings, Framebuffer& fb,
                       const RenderControl& control = {});

}  // namespace de
