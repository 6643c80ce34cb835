#include "server/transport/element_query_parameters.h"

#include <cstdint>

#include "protocol/cpp/json_fields.h"

namespace de {

ElementQuery parse_element_query(const QueryParameters& p) {
  // The words in the order the error message lists them; the first is the default.
  static const std::vector<std::string> kSortWords = {"id", "linear_length", "scalar_difference", "samples",
                                                      "centre_line_length"};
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
  if (const auto box = p.numbers("box", 6, -1e30, 1e30)) {
    const std::vector<double>& b = *box;
    f.box = AxisBox{{b[0], b[1], b[2]}, {b[3], b[4], b[5]}};
    if (!(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]))
      throw RequestError("box", "expected lo_x,lo_y,lo_z,hi_x,hi_y,hi_z with lo <= hi on every axis");
  }
  if (const auto slab = p.numbers("slab", 7, -1e30, 1e30)) {
    const std::vector<double>& s = *slab;
    const Vec3d normal{s[3], s[4], s[5]};
    if (!(length(normal) > 1e-30)) throw RequestError("slab", "the normal (numbers 4 to 6) must be a non-zero vector");
    if (!(s[6] > 0)) throw RequestError("slab", "the thickness (number 7) must be greater than 0");
    f.slab = clip_band({s[0], s[1], s[2]}, normal, s[6]);
  }
  return f;
}

}  // namespace de
