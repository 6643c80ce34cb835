#include "server/domain/element_query.h"

#include <algorithm>
#include <stdexcept>

namespace de {

namespace {

double sort_value(ElementSortKey key, const ElementStats& s) {
  switch (key) {
    case ElementSortKey::linear_length: return s.linear_length;
    case ElementSortKey::scalar_difference: return s.scalar_difference;
    case ElementSortKey::samples: return s.samples;
    case ElementSortKey::centre_line_length: return s.centre_line_length;
    case ElementSortKey::id: break;
  }
  return double(s.id);
}

}  // namespace

std::vector<const ElementStats*> filter_elements(const ElementFilters& filters, const std::vector<ElementStats>& stats,
                                                 const CentreLines* lines) {
  if (filters.spatial() && (!lines || lines->start.size() != stats.size() + 1))
    throw std::invalid_argument("a spatial filter needs every element's centre line");
  std::vector<const ElementStats*> chosen;
  for (std::size_t i = 0; i < stats.size(); ++i)
    if (filters.pass(stats[i]) && (!filters.spatial() || filters.pass(lines->of(i)))) chosen.push_back(&stats[i]);
  return chosen;
}

ElementPage answer_element_query(const ElementQuery& q, const std::vector<ElementStats>& stats, const CentreLines* lines) {
  std::vector<const ElementStats*> chosen = filter_elements(q.filters, stats, lines);
  const bool ascending = q.order == SortOrder::ascending;
  std::stable_sort(chosen.begin(), chosen.end(), [&](const ElementStats* a, const ElementStats* b) {
    const double ka = sort_value(q.sort, *a), kb = sort_value(q.sort, *b);
    if (ka != kb) return ascending ? ka < kb : ka > kb;
    return a->id < b->id;
  });
  ElementPage page;
  page.total = chosen.size();
  const auto offset = std::uint64_t(std::max<std::int64_t>(q.offset, 0));
  if (offset < chosen.size()) {
    const std::uint64_t count =
        std::min<std::uint64_t>(std::uint64_t(std::max<std::int64_t>(q.limit, 0)), chosen.size() - offset);
    page.elements.assign(chosen.begin() + std::ptrdiff_t(offset), chosen.begin() + std::ptrdiff_t(offset + count));
  }
  return page;
}

}  // namespace de
