#include "protocol/cpp/frame_depth.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace de {

FrameDepth encode_frame_depth(const float* distance, int width, int height) {
  FrameDepth d;
  if (width < 1 || height < 1) return d;
  d.width = (width + kDepthBlock - 1) / kDepthBlock;
  d.height = (height + kDepthBlock - 1) / kDepthBlock;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  // The nearest hit of each block, then the range they span.
  std::vector<float> nearest(std::size_t(d.width) * std::size_t(d.height), kInf);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const float v = distance[std::size_t(y) * std::size_t(width) + std::size_t(x)];
      float& n = nearest[std::size_t(y / kDepthBlock) * std::size_t(d.width) + std::size_t(x / kDepthBlock)];
      if (std::isfinite(v) && v >= 0 && v < n) n = v;  // NaN, ±∞ and negatives are no hits
    }
  float lo = kInf, hi = -kInf;
  for (const float n : nearest)
    if (n < kInf) lo = std::min(lo, n), hi = std::max(hi, n);
  d.values.assign(nearest.size(), kDepthNone);
  if (!(lo <= hi)) return d;  // nothing hit
  d.near = lo;
  d.far = hi;
  const double span = double(hi) - double(lo);
  for (std::size_t i = 0; i < nearest.size(); ++i) {
    if (!(nearest[i] < kInf)) continue;
    const double level = span > 0 ? std::round((double(nearest[i]) - lo) / span * kDepthLevels) : 0;
    d.values[i] = std::uint16_t(1 + std::clamp(level, 0.0, double(kDepthLevels)));
  }
  return d;
}

double decode_frame_depth(const FrameDepth& d, std::uint16_t value) {
  if (value == kDepthNone) return std::numeric_limits<double>::infinity();
  return double(d.near) + double(value - 1) / kDepthLevels * (double(d.far) - double(d.near));
}

}  // namespace de
