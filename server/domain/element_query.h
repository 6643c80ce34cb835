// Which of a data set's elements a client lists (GET /datasets/{name}/elements): those whose
// statistics pass the filters, and whose centre lines pass through a box or lie within a slab
// if asked, in the chosen order (ties in id order, so pages are stable), one page of them.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/geometry/element_stats.h"
#include "core/geometry/spatial_region.h"

namespace de {

enum class ElementSortKey { id, linear_length, scalar_difference, samples, centre_line_length };
enum class SortOrder { ascending, descending };

// A closed interval [min, max].
struct ValueRange {
  double min, max;
  bool contains(double v) const { return v >= min && v <= max; }
};

// Every element's centre line (its sample centres, world coordinates), in the file's order.
struct CentreLines {
  std::vector<std::size_t> start;  // element i's centres are points[start[i] .. start[i+1])
  std::vector<Vec3d> points;
  std::span<const Vec3d> of(std::size_t i) const { return std::span(points).subspan(start[i], start[i + 1] - start[i]); }
};

struct ElementFilters {
  ValueRange linear_length{0, 1e300};
  ValueRange scalar_difference{-1e300, 1e300};
  std::optional<AxisBox> box;     // the centre line passes through it
  std::optional<PlaneBand> slab;  // the centre line lies within it
  bool spatial() const { return box || slab; }
  bool pass(const ElementStats& s) const {
    return linear_length.contains(s.linear_length) && scalar_difference.contains(s.scalar_difference);
  }
  bool pass(std::span<const Vec3d> centre_line) const {
    return (!box || polyline_meets_box(centre_line, *box)) && (!slab || polyline_within_band(centre_line, *slab));
  }
};

struct ElementQuery {
  ElementSortKey sort = ElementSortKey::id;
  SortOrder order = SortOrder::ascending;
  ElementFilters filters;
  std::int64_t offset = 0;   // ≥ 0
  std::int64_t limit = 100;  // ≥ 1
};

struct ElementPage {
  std::size_t total = 0;                      // elements that pass the filters
  std::vector<const ElementStats*> elements;  // of those, the page (pointers into the statistics)
};

// `lines` (the same elements' centre lines) are needed when the filters are spatial.
ElementPage answer_element_query(const ElementQuery& query, const std::vector<ElementStats>& stats,
                                 const CentreLines* lines = nullptr);
// Every element that passes the filters, in the order of `stats` (the file's: by id).
std::vector<const ElementStats*> filter_elements(const ElementFilters& filters, const std::vector<ElementStats>& stats,
                                                 const CentreLines* lines = nullptr);

}  // namespace de
