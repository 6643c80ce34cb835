// Which of a data set's elements a client lists (GET /datasets/{name}/elements): those whose
// statistics pass the filters, in the chosen order (ties in id order, so pages are stable), one
// page of them.
#pragma once

#include <cstdint>
#include <vector>

#include "core/geometry/element_stats.h"

namespace de {

enum class ElementSortKey { id, linear_length, scalar_difference, samples, centre_line_length };
enum class SortOrder { ascending, descending };

// A closed interval [min, max].
struct ValueRange {
  double min, max;
  bool contains(double v) const { return v >= min && v <= max; }
};

struct ElementFilters {
  ValueRange linear_length{0, 1e300};
  ValueRange scalar_difference{-1e300, 1e300};
  bool pass(const ElementStats& s) const {
    return linear_length.contains(s.linear_length) && scalar_difference.contains(s.scalar_difference);
  }
};

struct ElementQuery {
  ElementSortKey sort = ElementSortKey::id;
  SortOrder order = SortOrder::ascending;
  ElementFilters filters;
  std::int64_t offset = 0;  // ≥ 0
  std::int64_t limit = 100;  // ≥ 1
};

struct ElementPage {
  std::size_t total = 0;                       // elements that pass the filters
  std::vector<const ElementStats*> elements;  // of those, the page (pointers into the statistics)
};

ElementPage answer_element_query(const ElementQuery& query, const std::vector<ElementStats>& stats);
// Every element that passes the filters, in the order of `stats` (the file's: by id).
std::vector<const ElementStats*> filter_elements(const ElementFilters& filters, const std::vector<ElementStats>& stats);

}  // namespace de
