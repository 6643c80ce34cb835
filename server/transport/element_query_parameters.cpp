#include "server/transport/element_query_parameters.h"

#include <cstdint>

namespace de {

ElementQuery parse_element_query(const QueryParameters& p) {
  // The words in the order the error message lists them; the first is the default.
  static const std::vector<std::string> kSortWords = {"id", "linear_length", "scalar_difference", "samples", "centre_line_length"};
  static const ElementSortKey kSortKeys[] = {ElementSortKey::id, ElementSortKey::linear_length, ElementSortKey::scalar_difference,
                                             ElementSortKey::samples, ElementSortKey::centre_line_length};
  static const std::vector<std::string> kOrderWords = {"asc", "desc"};
  ElementQuery q;
  const ElementQuery defaults;
  q.offset = p.integer("offset", 0, INT64_MAX, defaults.offset);
  q.limit = p.integer("limit", 1, 10000, defaults.limit);
  q.sort = kSortKeys[p.choice("sort", kSortWords)];
  q.order = p.choice("order", kOrderWords) == 0 ? SortOrder::ascending : SortOrder::descending;
  ValueRange& length = q.filters.linear_length;
  length.min = p.number("min_length", 0, 1e300, defaults.filters.linear_length.min);
  length.max = p.number("max_length", 0, 1e300, defaults.filters.linear_length.max);
  ValueRange& difference = q.filters.scalar_difference;
  difference.min = p.number("min_scalar_difference", -1e300, 1e300, defaults.filters.scalar_difference.min);
  difference.max = p.number("max_scalar_difference", -1e300, 1e300, defaults.filters.scalar_difference.max);
  return q;
}

}  // namespace de
