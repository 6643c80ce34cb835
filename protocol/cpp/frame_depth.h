// The depth section of a session frame (protocol/session.md, "Depth"): what a client needs to
// re-project the newest frame to a camera that has moved since, at display rate, until the true
// frame arrives. A quarter of the frame's width and height: each texel holds the nearest hit
// among the kDepthBlock × kDepthBlock pixels it covers (the nearest, so that a thin element keeps
// its place rather than taking the background's), 16-bit, spread linearly over the frame's own
// range of distances.
#pragma once

#include <cstdint>
#include <vector>

namespace de {

inline constexpr int kDepthBlock = 4;
inline constexpr std::uint16_t kDepthNone = 0;        // no element in the block
inline constexpr std::uint16_t kDepthLevels = 65534;  // values 1 … 65535 span [near, far]

struct FrameDepth {
  int width = 0, height = 0;          // ⌈frame width / kDepthBlock⌉ × ⌈frame height / kDepthBlock⌉
  float near = 0, far = 0;            // distance range of the values (world units, from the camera)
  std::vector<std::uint16_t> values;  // row-major, rows top-down as the image
};

// From per-pixel distances (rows top-down; +∞ or NaN: nothing hit) of a width × height frame.
FrameDepth encode_frame_depth(const float* distance, int width, int height);
// The distance a value stands for (+∞ for kDepthNone).
double decode_frame_depth(const FrameDepth& d, std::uint16_t value);

}  // namespace de
