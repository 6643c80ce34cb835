// The statistics of an element that listings, colour maps and queries use, computed in one
// place: the linear length and scalar difference of DE theory (Wang and Peters), and the length
// of the approximated centre line.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry/element.h"

namespace de {

// Distance between the first and last centre: the straight line between the element's extrema.
double linear_length(const Element& e);
// φ_max − φ_min.
double scalar_difference(const Element& e);
// Length of the polyline through the centres.
double centre_line_length(const Element& e);

// Quantities along an element, one per sample, for colouring:
// the eccentricity √(1 − (r_min/r_max)²) of the sample's cross section (0: a circle; 0 for a
// point section);
double section_eccentricity(const Sample& s);
// the curvature of the centre line at each sample (1/cells): at an inner sample the Menger
// curvature 4·area/(|a|·|b|·|c|) of the triangle with its neighbours (exact for samples on a
// circle), at an end its neighbour's (0 for an element of two samples).
std::vector<double> centre_line_curvatures(const Element& e);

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
