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
  q.filters = parse_element_filters(p);
  return q;
}

ElementFilters parse_element_filters(const QueryParameters& p) {
  const ElementFilters defaults;
  ElementFilters f;
  f.linear_length.min = p.number("min_length", 0, 1e300, defaults.linear_length.min);
  f.linear_length.max = p.number("max_length", 0, 1e300, defaults.linear_length.max);
  f.scalar_difference.min = p.number("min_scalar_difference", -1e300, 1e300, defaults.scalar_difference.min);
  f.scalar_difference.max = p.number("max_scalar_difference", -1e300, 1e300, defaults.scalar_difference.max);
  return f;
}

}  // namespace de
