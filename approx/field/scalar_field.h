// A scalar field on a regular 3D grid (ARCHITECTURE.md, "Data"): the input of DE extraction.
// Values are stored x fastest: index(i, j, k) = i + nx·(j + ny·k). Positions are physical:
// grid point (i, j, k) sits at (i·dx, j·dy, k·dz).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/util/vec3.h"

namespace de {

// Limits on what a field file may claim (each side, and points in all).
inline constexpr std::int64_t kMaxFieldSide = 8192;
inline constexpr std::int64_t kMaxFieldPoints = std::int64_t(1) << 31;
// Largest |φ| taken: differences of values and their squares (gradients, variances) stay finite.
inline constexpr double kMaxFieldMagnitude = 1e150;

// The grid without its values: what a part of a field (field_block.h) shares with the whole.
struct GridShape {
  std::array<int, 3> dims{0, 0, 0};  // nx, ny, nz
  Vec3d spacing{1, 1, 1};            // physical length of a cell edge along x, y, z
  bool periodic = true;              // the grid wraps around on every axis

  std::size_t size() const { return std::size_t(dims[0]) * dims[1] * dims[2]; }
  std::size_t plane_size() const { return std::size_t(dims[0]) * dims[1]; }
  std::size_t index(int i, int j, int k) const {
    return std::size_t(i) + std::size_t(dims[0]) * (std::size_t(j) + std::size_t(dims[1]) * k);
  }
};

struct ScalarField : GridShape {
  std::vector<double> values;

  double at(int i, int j, int k) const { return values[index(i, j, k)]; }
};

// "" if the dims (each side 2..kMaxFieldSide, at most kMaxFieldPoints in all) and spacing
// (finite, > 0) are usable, else what is wrong.
std::string check_field_shape(const std::array<std::int64_t, 3>& dims, const Vec3d& spacing);
// The same for a whole field, plus its values: the size matches and every value is finite and
// within ±kMaxFieldMagnitude (naming the first bad point).
std::string check_field(const ScalarField& f);
// The values check alone, for planes from `first_plane` on (wrapped: a block of a periodic
// field, field_block.h): "" or the first bad value, named by its grid point.
std::string check_values(const GridShape& f, const std::vector<double>& values, int first_plane);

}  // namespace de
