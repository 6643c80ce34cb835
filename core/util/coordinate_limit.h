// How far from the origin data may lie, in grid cells: every sample centre's coordinates and
// every radius of a .dee file, every trajectory point, within ±kMaxCoordinate. Far beyond any
// grid, and far inside what the renderer's float frames and Embree's rays hold (about
// 1.8·10¹⁸); the readers and writers refuse anything beyond.
#pragma once

namespace de {

inline constexpr double kMaxCoordinate = 1e9;

}  // namespace de
