// A VTK PolyData data set and its XML file (.vtp, the format ParaView and VisIt open): points,
// poly-lines and polygons, with named arrays per point and per cell. Written with the arrays as
// raw little-endian binary in one appended block (VTK's "appended, raw" encoding, 64-bit
// headers), the compact form of the format that needs no base64.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace de {

struct VtkArray {
  std::string name;
  int components = 1;
  bool integer = false;       // Int64 values (else Float64)
  std::vector<double> reals;  // components × tuples
  std::vector<std::int64_t> integers;
  std::size_t tuples() const { return (integer ? integers.size() : reals.size()) / std::size_t(components); }
};

struct VtkPolyData {
  std::vector<std::array<double, 3>> points;
  // Cells as in VTK: connectivity (point indices) and, per cell, the end of its run in it.
  std::vector<std::int64_t> line_connectivity, line_offsets;
  std::vector<std::int64_t> poly_connectivity, poly_offsets;
  std::vector<VtkArray> point_data;  // one tuple per point
  std::vector<VtkArray> cell_data;   // one tuple per cell: the lines first, then the polygons

  std::size_t lines() const { return line_offsets.size(); }
  std::size_t polys() const { return poly_offsets.size(); }
};

// "" when the data set is consistent (array sizes, indices within the points, offsets
// increasing), else what is wrong.
std::string check_polydata(const VtkPolyData& d);
// Writes `d` to `path` (through a temporary file, renamed into place). Throws
// std::invalid_argument for an inconsistent data set, std::runtime_error when writing fails.
void write_vtp(const std::string& path, const VtkPolyData& d);

}  // namespace de
