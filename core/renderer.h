// The renderer: ray casting of a RenderScene with shading in the manner of OSPRay's "scivis"
// renderer (paper §5.3): an ambient light, optionally occluded by N ambient-occlusion rays
// within a distance, plus one directional light with optional hard shadows. Frames accumulate
// progressively in a Framebuffer; tiles run in parallel over TBB; the image is deterministic
// for a seed. Only the rays a setting asks for are traced, and every frame counts them by kind.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/render_scene.h"

namespace de {

enum class ColorBy { id, length, scalar_difference };

// Limits on what a request may ask for (the CLI and the server check against these).
inline constexpr int kMaxImageSide = 8192;
inline constexpr int kMaxAoSamples = 256;

struct RenderSettings {
  int width = 1024, height = 768;
  bool shadows = false;
  int ao_samples = 0;                     // ambient-occlusion rays per pixel and frame
  float ao_distance = 0;                  // reach of AO rays; 0: a tenth of the scene's diagonal
  ColorBy color_by = ColorBy::id;
  Vec3f light_direction{0.35f, 0.45f, 1.0f};  // towards the light, world space
  float ambient = 0.35f;                  // ambient light intensity
  float diffuse = 0.75f;                  // directional light intensity
  Vec3f background{0.09f, 0.10f, 0.12f};
  std::uint64_t seed = 0;
  bool packets = true;                    // trace primary rays as packets of 8
};

// "" when the settings are usable, else what is wrong (naming the field).
std::string check_settings(const RenderSettings& s);

struct RayCounts {
  std::uint64_t primary = 0, shadow = 0, ao = 0;
  std::uint64_t total() const { return primary + shadow + ao; }
  RayCounts& operator+=(const RayCounts& o) {
    primary += o.primary;
    shadow += o.shadow;
    ao += o.ao;
    return *this;
  }
};

// Marks pixels that show no element in the id buffer.
inline constexpr std::uint32_t kNoElement = 0xFFFFFFFFu;

class Framebuffer {
 public:
  Framebuffer(int width, int height);
  int width() const { return width_; }
  int height() const { return height_; }
  // Frames accumulated since the last reset (the next frame's index).
  int frames() const { return frames_; }
  void reset() { frames_ = 0; }

  // The accumulated image, linear RGB in [0, 1], rows top-down.
  std::vector<float> rgb() const;
  // The same, sRGB-encoded 8-bit, rows top-down (what JPEG and PNG store).
  std::vector<unsigned char> rgb8() const;
  // From the first frame's pixel-centre rays (protocol/camera.md): distance from the camera to
  // the hit (+∞ where nothing is hit), the element's position in the scene (kNoElement), and the
  // sample pair (segment) of the hit.
  const std::vector<float>& depth() const { return depth_; }
  const std::vector<std::uint32_t>& element() const { return element_; }
  const std::vector<std::uint32_t>& segment() const { return segment_; }

 private:
  friend RayCounts render_frame(const RenderScene&, const Camera&, const RenderSettings&, Framebuffer&);
  int width_, height_;
  int frames_ = 0;
  std::vector<float> accum_;  // RGB sums
  std::vector<float> depth_;
  std::vector<std::uint32_t> element_, segment_;
};

// Renders one more frame into fb (which must have the settings' size) and returns the rays it
// traced. The first frame after a reset uses pixel centres; later ones jitter within the pixel.
RayCounts render_frame(const RenderScene& scene, const Camera& camera, const RenderSettings& settings, Framebuffer& fb);

// The colour of every element in the scene (linear RGB), by position: a stable hue per element
// id, or a colour map over the scene's range of the chosen value.
std::vector<Vec3f> element_colors(const RenderScene& scene, ColorBy by);

}  // namespace de
