#include "core/render/framebuffer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace de {

namespace {

// sRGB encoding through a table: 4096 steps of linear input are finer than 8-bit output needs.
unsigned char to_srgb8(float linear) {
  static const std::array<unsigned char, 4097> table = [] {
    std::array<unsigned char, 4097> t{};
    for (int i = 0; i <= 4096; ++i) {
      const double c = i / 4096.0;
      const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
      t[i] = (unsigned char)std::lround(255 * s);
    }
    return t;
  }();
  return table[std::size_t(std::clamp(linear, 0.0f, 1.0f) * 4096.0f + 0.5f)];
}

}  // namespace

Framebuffer::Framebuffer(int width, int height)
    : width_(width), height_(height), accum_(std::size_t(width) * height * 3, 0.0f),
      depth_(std::size_t(width) * height, std::numeric_limits<float>::infinity()),
      element_(std::size_t(width) * height, kNoElement), segment_(std::size_t(width) * height, 0) {}

std::vector<float> Framebuffer::rgb() const {
  std::vector<float> out(accum_.size());
  const float scale = frames_ > 0 ? 1.0f / float(frames_) : 0.0f;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = std::clamp(accum_[i] * scale, 0.0f, 1.0f);
  return out;
}

std::vector<unsigned char> Framebuffer::rgb8() const {
  std::vector<unsigned char> out(accum_.size());
  const float scale = frames_ > 0 ? 1.0f / float(frames_) : 0.0f;
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = to_srgb8(accum_[i] * scale);
  return out;
}

}  // namespace de
