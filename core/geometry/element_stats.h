// The statistics of an element that listings, colour maps and queries use, computed in one
// place: the linear length and scalar difference of DE theory (Wang and Peters), and the length
// of the approximated centre line.
#pragma once

#include <cstdint>

#include "core/geometry/element.h"

namespace de {

// Distance between the first and last centre: the straight line between the element's extrema.
double linear_length(const Element& e);
// φ_max − φ_min.
double scalar_difference(const Element& e);
// Length of the polyline through the centres.
double centre_line_length(const Element& e);

struct ElementStats {
  std::uint64_t id = 0;
  std::uint32_t samples = 0;
  double phi_min = 0, phi_max = 0;
  double scalar_difference = 0;
  double linear_length = 0;
  double centre_line_length = 0;
  std::uint64_t grid_points = 0;
};
ElementStats element_stats(const Element& e);

}  // namespace de
