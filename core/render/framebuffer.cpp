#include "core/render/framebuffer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace de {

namespace {

// sRGB encoding through a table: 4096 steps of linear input are finer than 8-bit output needs.
struct SrgbTable {
  static constexpr int kSteps = 4096;
  std::array<unsigned char, kSteps + 1> code{};
  SrgbTable() {
    for (int i = 0; i <= kSteps; ++i) {
      const double c = double(i) / kSteps;
      const double s = c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
      code[std::size_t(i)] = (unsigned char)std::lround(255 * s);
    }
  }
  // Outside [0, 1] (and NaN) clamps: a sum over frames may overshoot, a broken sample must not
  // index past the table.
  unsigned char operator()(float linear) const {
    const float c = linear > 0 ? std::min(linear, 1.0f) : 0.0f;
    return code[unsigned(int(c * float(kSteps) + 0.5f))];  // int: one instruction, vectorised
  }
};
const SrgbTable kSrgb;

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
  // Rows in parallel: on the path of every served frame, about as long as its JPEG encoding.
  tbb::parallel_for(tbb::blocked_range<int>(0, height_, 16), [&](const tbb::blocked_range<int>& rows) {
    const std::size_t begin = std::size_t(rows.begin()) * std::size_t(width_) * 3;
    const std::size_t end = std::size_t(rows.end()) * std::size_t(width_) * 3;
    for (std::size_t i = begin; i < end; ++i) out[i] = kSrgb(accum_[i] * scale);
  });
  return out;
}

}  // namespace de
