#include "core/geometry/element_stats.h"

namespace de {

double linear_length(const Element& e) { return length(e.samples.back().c - e.samples.front().c); }

double scalar_difference(const Element& e) { return e.phi_max - e.phi_min; }

double centre_line_length(const Element& e) {
  double sum = 0;
  for (std::size_t k = 1; k < e.samples.size(); ++k) sum += length(e.samples[k].c - e.samples[k - 1].c);
  return sum;
}

ElementStats element_stats(const Element& e) {
  return {e.id,
          std::uint32_t(e.samples.size()),
          e.phi_min,
          e.phi_max,
          scalar_difference(e),
          linear_length(e),
          centre_line_length(e),
          e.grid_points};
}

}  // namespace de
