// The element query: filters, sort keys and orders (ties in id order), and pages past the end.
#include "server/domain/element_query.h"

#include <gtest/gtest.h>

namespace de {
namespace {

std::vector<ElementStats> table() {
  // id, samples, linear_length, scalar_difference, centre_line_length
  std::vector<ElementStats> out;
  auto add = [&](std::uint64_t id, std::uint32_t samples, double length, double difference, double centre) {
    ElementStats s;
    s.id = id;
    s.samples = samples;
    s.linear_length = length;
    s.scalar_difference = difference;
    s.centre_line_length = centre;
    out.push_back(s);
  };
  add(5, 10, 2.0, 0.1, 3.0);
  add(1, 30, 4.0, 0.9, 1.0);
  add(9, 20, 2.0, 0.5, 2.0);
  add(3, 40, 1.0, 0.3, 4.0);
  return out;
}

std::vector<std::uint64_t> ids(const ElementPage& p) {
  std::vector<std::uint64_t> out;
  for (const ElementStats* s : p.elements) out.push_back(s->id);
  return out;
}

TEST(ElementQuery, DefaultIsEveryElementByIdAscending) {
  const auto stats = table();
  const ElementPage p = answer_element_query({}, stats);
  EXPECT_EQ(p.total, 4u);
  EXPECT_EQ(ids(p), (std::vector<std::uint64_t>{1, 3, 5, 9}));
}

TEST(ElementQuery, SortsByEachKeyWithTiesInIdOrder) {
  const auto stats = table();
  ElementQuery q;
  q.sort = ElementSortKey::linear_length;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{3, 5, 9, 1}));
  q.order = SortOrder::descending;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{1, 5, 9, 3}));  // tie 5, 9 still by id
  q.sort = ElementSortKey::samples;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{3, 1, 9, 5}));
  q.sort = ElementSortKey::scalar_difference;
  q.order = SortOrder::ascending;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{5, 3, 9, 1}));
  q.sort = ElementSortKey::centre_line_length;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{1, 9, 5, 3}));
  q.sort = ElementSortKey::id;
  q.order = SortOrder::descending;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{9, 5, 3, 1}));
}

TEST(ElementQuery, FiltersAreClosedRangesAndTotalCountsWhatPasses) {
  const auto stats = table();
  ElementQuery q;
  q.filters.linear_length = {2.0, 4.0};
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{1, 5, 9}));
  q.filters.scalar_difference = {0.0, 0.5};
  const ElementPage p = answer_element_query(q, stats);
  EXPECT_EQ(p.total, 2u);
  EXPECT_EQ(ids(p), (std::vector<std::uint64_t>{5, 9}));
  q.filters.linear_length = {10, 20};
  EXPECT_EQ(answer_element_query(q, stats).total, 0u);
}

TEST(ElementQuery, PagesAndOffsetsPastTheEnd) {
  const auto stats = table();
  ElementQuery q;
  q.limit = 2;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{1, 3}));
  q.offset = 2;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{5, 9}));
  q.offset = 3;
  EXPECT_EQ(ids(answer_element_query(q, stats)), (std::vector<std::uint64_t>{9}));
  q.offset = 4;
  const ElementPage empty = answer_element_query(q, stats);
  EXPECT_TRUE(empty.elements.empty());
  EXPECT_EQ(empty.total, 4u);
  q.offset = INT64_MAX;  // no overflow in offset + limit
  q.limit = 10000;
  EXPECT_TRUE(answer_element_query(q, stats).elements.empty());
}

TEST(ElementQuery, BoxAndSlabFiltersTestEachCentreLineAndCombineWithTheOthers) {
  const auto stats = table();  // ids 5, 1, 9, 3
  CentreLines lines;
  const std::vector<std::vector<Vec3d>> centres = {
      {{0, 0, 0}, {10, 0, 0}},              // 5: along x, through the box
      {{0, 5, 0}, {1, 5, 0}, {2, 5, 0.2}},  // 1: above it, in the slab
      {{5, -5, 0}, {5, 5, 0}},              // 9: crosses the box, in the slab
      {{20, 20, 20}, {21, 20, 20}},         // 3: far away
  };
  for (const auto& c : centres) {
    lines.start.push_back(lines.points.size());
    lines.points.insert(lines.points.end(), c.begin(), c.end());
  }
  lines.start.push_back(lines.points.size());
  ElementQuery q;
  q.filters.box = AxisBox{{4, -1, -1}, {6, 1, 1}};
  EXPECT_EQ(ids(answer_element_query(q, stats, &lines)), (std::vector<std::uint64_t>{5, 9}));
  q.filters.box.reset();
  q.filters.slab = clip_band({0, 0, 0}, {0, 0, 1}, 1);
  EXPECT_EQ(ids(answer_element_query(q, stats, &lines)), (std::vector<std::uint64_t>{1, 5, 9}));
  q.filters.box = AxisBox{{4, -1, -1}, {6, 1, 1}};
  q.filters.scalar_difference = {0.4, 1};  // with the statistics: 9 alone
  EXPECT_EQ(ids(answer_element_query(q, stats, &lines)), (std::vector<std::uint64_t>{9}));
  EXPECT_THROW(answer_element_query(q, stats), std::invalid_argument) << "a spatial filter without centre lines";
}

}  // namespace
}  // namespace de
