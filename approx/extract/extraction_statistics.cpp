#include "approx/extract/extraction_statistics.h"

#include <algorithm>
#include <cmath>

#include "approx/field/field_statistics.h"

namespace de {

ExtractionStatistics extraction_statistics(const ScalarField& f, const ExtractionResult& r) {
  return extraction_statistics(f, r, taylor_scale_cells(f));
}

ExtractionStatistics extraction_statistics(const GridShape& f, const ExtractionResult& r, double taylor_scale) {
  ExtractionStatistics s;
  s.elements = r.elements.size();
  for (const Extremum& x : r.extrema) (x.is_max ? s.maxima : s.minima) += 1;
  s.unassigned_grid_points = r.unassigned;
  s.taylor_scale_cells = taylor_scale;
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

namespace {

// Two extractions place one extremum at the first end point that reached it; where the Newton
// refinement of the ends fails they scatter over the merge radius, and the registry may even
// split them in two. So the two extractions' extrema are the same when within half a cell.
class SameExtremum {
 public:
  SameExtremum(const ScalarField& f, const ExtractionResult& a, const ExtractionResult& b) : f_(f), a_(a), b_(b) {}
  bool operator()(std::int32_t in_a, std::int32_t in_b) const {
    const Extremum &x = a_.extrema[std::size_t(in_a)], &y = b_.extrema[std::size_t(in_b)];
    Vec3d d = x.position - y.position;
    if (f_.periodic) {
      d.x -= f_.dims[0] * std::round(d.x / f_.dims[0]);
      d.y -= f_.dims[1] * std::round(d.y / f_.dims[1]);
      d.z -= f_.dims[2] * std::round(d.z / f_.dims[2]);
    }
    return x.is_max == y.is_max && length(d) < 0.5;
  }

 private:
  const ScalarField& f_;
  const ExtractionResult &a_, &b_;
};

bool same_element(const SameExtremum& same, const DissipationElement& x, const DissipationElement& y) {
  return x.periods == y.periods && same(x.min_extremum, y.min_extremum) && same(x.max_extremum, y.max_extremum);
}

// For every element of `from`, whether `to` has the same one (by its minimum: few elements share one).
std::vector<bool> matched(const SameExtremum& same, const ExtractionResult& from, const ExtractionResult& to, bool from_is_a) {
  std::vector<std::vector<const DissipationElement*>> by_min(to.extrema.size());
  for (const DissipationElement& y : to.elements) by_min[std::size_t(y.min_extremum)].push_back(&y);
  std::vector<bool> out(from.elements.size(), false);
  for (std::size_t e = 0; e < from.elements.size(); ++e) {
    const DissipationElement& x = from.elements[e];
    for (std::size_t m = 0; m < to.extrema.size() && !out[e]; ++m) {
      if (by_min[m].empty() || !(from_is_a ? same(x.min_extremum, std::int32_t(m)) : same(std::int32_t(m), x.min_extremum)))
        continue;
      for (const DissipationElement* y : by_min[m])
        if (from_is_a ? same_element(same, x, *y) : same_element(same, *y, x)) out[e] = true;
    }
  }
  return out;
}

}  // namespace

ExtractionDifference compare_extractions(const ScalarField& f, const ExtractionResult& a, const ExtractionResult& b) {
  const SameExtremum same(f, a, b);
  ExtractionDifference d;
  const std::vector<bool> a_in_b = matched(same, a, b, true), b_in_a = matched(same, b, a, false);
  for (std::size_t e = 0; e < a.elements.size(); ++e)
    if (!a_in_b[e]) {
      ++d.elements_only_in_a;
      d.largest_only_in_a = std::max(d.largest_only_in_a, a.elements[e].grid_points);
    }
  for (std::size_t e = 0; e < b.elements.size(); ++e)
    if (!b_in_a[e]) {
      ++d.elements_only_in_b;
      d.largest_only_in_b = std::max(d.largest_only_in_b, b.elements[e].grid_points);
    }
  const std::size_t n = std::min(a.labels.size(), b.labels.size());
  d.grid_points_changed = std::max(a.labels.size(), b.labels.size()) - n;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int32_t la = a.labels[i], lb = b.labels[i];
    const bool kept = la < 0 ? lb < 0 : lb >= 0 && same_element(same, a.elements[std::size_t(la)], b.elements[std::size_t(lb)]);
    d.grid_points_changed += !kept;
  }
  return d;
}

}  // namespace de
