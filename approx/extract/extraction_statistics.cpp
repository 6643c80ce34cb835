#include "approx/extract/extraction_statistics.h"

#include <algorithm>
#include <cmath>

#include "approx/field/field_statistics.h"

namespace de {

ExtractionStatistics extraction_statistics(const ScalarField& f, const ExtractionResult& r) {
  ExtractionStatistics s;
  s.elements = r.elements.size();
  for (const Extremum& x : r.extrema) (x.is_max ? s.maxima : s.minima) += 1;
  s.unassigned_grid_points = r.unassigned;
  s.taylor_scale_cells = taylor_scale_cells(f);
  // Linear lengths are physical; the Taylor scale is in cells of the smallest edge.
  const double unit = std::min({f.spacing.x, f.spacing.y, f.spacing.z}) * s.taylor_scale_cells;
  const double n = double(std::max<std::size_t>(1, s.elements));
  double sum = 0, sq = 0;
  for (const DissipationElement& e : r.elements) sum += e.linear_length / unit;
  s.linear_length_mean_taylor = sum / n;
  for (const DissipationElement& e : r.elements) sq += std::pow(e.linear_length / unit - s.linear_length_mean_taylor, 2);
  s.linear_length_std_taylor = std::sqrt(sq / n);
  return s;
}

}  // namespace de
