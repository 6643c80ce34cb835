#include "core/geometry/element_stats.h"

#include <algorithm>
#include <cmath>

namespace de {

double linear_length(const Element& e) { return length(e.samples.back().c - e.samples.front().c); }

double scalar_difference(const Element& e) { return e.phi_max - e.phi_min; }

double centre_line_length(const Element& e) {
  double sum = 0;
  for (std::size_t k = 1; k < e.samples.size(); ++k) sum += length(e.samples[k].c - e.samples[k - 1].c);
  return sum;
}

double section_eccentricity(const Sample& s) {
  const double hi = std::max(s.r1, s.r2), lo = std::min(s.r1, s.r2);
  if (!(hi > 0)) return 0;
  const double ratio = lo / hi;
  return std::sqrt(std::max(0.0, (1 - ratio) * (1 + ratio)));  // 1 − ratio² without cancelling near 1
}

std::vector<double> centre_line_curvatures(const Element& e) {
  const std::size_t n = e.samples.size();
  std::vector<double> out(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const Vec3d a = e.samples[k].c - e.samples[k - 1].c, b = e.samples[k + 1].c - e.samples[k].c;
    const Vec3d chord = e.samples[k + 1].c - e.samples[k - 1].c;
    const double denominator = length(a) * length(b) * length(chord);
    // 4·area = 2·|a × b|; three collinear centres (also folding back along their line): 0.
    out[k] = denominator > 0 ? 2 * length(cross(a, b)) / denominator : 0;
  }
  if (n >= 3) {
    out[0] = out[1];
    out[n - 1] = out[n - 2];
  }
  return out;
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
