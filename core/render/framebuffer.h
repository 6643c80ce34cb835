// Where frames accumulate: the running sum of every frame's linear RGB since the last reset,
// and the analysis buffers of the first frame (depth, element and segment under each pixel
// centre, protocol/camera.md).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/util/vec3.h"

namespace de {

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
  // From the first frame's pixel-centre rays: distance from the camera to the hit (+∞ where
  // nothing is hit), the element's position in the scene (kNoElement), and the sample pair
  // (segment) of the hit.
  const std::vector<float>& depth() const { return depth_; }
  const std::vector<std::uint32_t>& element() const { return element_; }
  const std::vector<std::uint32_t>& segment() const { return segment_; }

  // The renderer's side, one pixel at a time from any thread (pixels are disjoint): adds this
  // frame's colour (the first frame after a reset overwrites), records the first frame's hit.
  void add(std::size_t pixel, const Vec3f& c) {
    float* a = &accum_[3 * pixel];
    const bool first = frames_ == 0;
    a[0] = (first ? 0 : a[0]) + c.x;
    a[1] = (first ? 0 : a[1]) + c.y;
    a[2] = (first ? 0 : a[2]) + c.z;
  }
  void set_hit(std::size_t pixel, float depth, std::uint32_t element, std::uint32_t segment) {
    depth_[pixel] = depth;
    element_[pixel] = element;
    segment_[pixel] = segment;
  }
  // Ends a frame.
  void finish_frame() { ++frames_; }

 private:
  int width_, height_;
  int frames_ = 0;
  std::vector<float> accum_;  // RGB sums
  std::vector<float> depth_;
  std::vector<std::uint32_t> element_, segment_;
};

}  // namespace de
