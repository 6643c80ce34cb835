// Values read from URLs: numbers by the JSON rules, choices from a list, query strings decoded;
// every rejection names the parameter. And the element query's parameters built from them.
#include "server/transport/url_values.h"

#include <gtest/gtest.h>

#include <map>

#include "protocol/cpp/json_fields.h"
#include "server/transport/element_query_parameters.h"

namespace de {
namespace {

QueryParameters params(std::map<std::string, std::string> values) {
  return QueryParameters([values = std::move(values)](const std::string& key) -> std::optional<std::string> {
    const auto it = values.find(key);
    if (it == values.end()) return std::nullopt;
    return it->second;
  });
}

std::string field_of(std::map<std::string, std::string> values) {
  try {
    parse_element_query(params(std::move(values)));
  } catch (const RequestError& e) {
    return e.field();
  }
  return "<accepted>";
}

TEST(UrlValues, NumbersFollowTheJsonRules) {
  EXPECT_EQ(url_integer("42", "n", 0, 100), 42);
  EXPECT_EQ(url_integer("4e1", "n", 0, 100), 40);
  EXPECT_THROW(url_integer("1.5", "n", 0, 100), RequestError);
  EXPECT_THROW(url_integer("-1", "n", 0, 100), RequestError);
  EXPECT_THROW(url_integer("abc", "n", 0, 100), RequestError);
  EXPECT_DOUBLE_EQ(url_number("0.25", "x", 0, 1), 0.25);
  EXPECT_THROW(url_number("nan", "x", 0, 1), RequestError);
  EXPECT_THROW(url_number("2", "x", 0, 1), RequestError);
  try {
    url_integer("x", "limit", 1, 10);
    FAIL();
  } catch (const RequestError& e) {
    EXPECT_EQ(e.field(), "limit");
    EXPECT_STREQ(e.what(), "limit: expected a number, got 'x'");
  }
}

TEST(UrlValues, ChoicesAndFallbacks) {
  const QueryParameters p = params({{"order", "desc"}, {"bad", "up"}});
  EXPECT_EQ(p.choice("order", {"asc", "desc"}), 1u);
  EXPECT_EQ(p.choice("absent", {"asc", "desc"}), 0u);
  EXPECT_EQ(p.integer("absent", 0, 9, 7), 7);
  EXPECT_DOUBLE_EQ(p.number("absent", 0, 9, 2.5), 2.5);
  try {
    p.choice("bad", {"asc", "desc"});
    FAIL();
  } catch (const RequestError& e) {
    EXPECT_STREQ(e.what(), "bad: expected one of asc, desc, got 'up'");
  }
}

TEST(UrlValues, QueryParametersAreDecoded) {
  EXPECT_EQ(query_parameter("/p?a=1&token=x%2Fy", "token"), "x/y");
  EXPECT_EQ(query_parameter("/p?token=abc", "token"), "abc");
  EXPECT_EQ(query_parameter("/p?tokenx=abc", "token"), "");
  EXPECT_EQ(query_parameter("/p", "token"), "");
  EXPECT_EQ(query_parameter("/p?token=%", "token"), "%");
  EXPECT_EQ(query_parameter("/p?token=a+b", "token"), "a b");
}

TEST(ElementQueryParameters, DefaultsAndEveryParameter) {
  const ElementQuery d = parse_element_query(params({}));
  EXPECT_EQ(d.sort, ElementSortKey::id);
  EXPECT_EQ(d.order, SortOrder::ascending);
  EXPECT_EQ(d.offset, 0);
  EXPECT_EQ(d.limit, 100);
  const ElementQuery q = parse_element_query(params({{"sort", "centre_line_length"},
                                                     {"order", "desc"},
                                                     {"offset", "5"},
                                                     {"limit", "7"},
                                                     {"min_length", "1"},
                                                     {"max_length", "2"},
                                                     {"min_scalar_difference", "-0.5"},
                                                     {"max_scalar_difference", "0.5"}}));
  EXPECT_EQ(q.sort, ElementSortKey::centre_line_length);
  EXPECT_EQ(q.order, SortOrder::descending);
  EXPECT_EQ(q.offset, 5);
  EXPECT_EQ(q.limit, 7);
  EXPECT_DOUBLE_EQ(q.filters.linear_length.min, 1);
  EXPECT_DOUBLE_EQ(q.filters.linear_length.max, 2);
  EXPECT_DOUBLE_EQ(q.filters.scalar_difference.min, -0.5);
  EXPECT_DOUBLE_EQ(q.filters.scalar_difference.max, 0.5);
}

TEST(ElementQueryParameters, EveryBadParameterIsNamed) {
  EXPECT_EQ(field_of({{"limit", "0"}}), "limit");
  EXPECT_EQ(field_of({{"limit", "10001"}}), "limit");
  EXPECT_EQ(field_of({{"limit", "x"}}), "limit");
  EXPECT_EQ(field_of({{"offset", "-1"}}), "offset");
  EXPECT_EQ(field_of({{"sort", "colour"}}), "sort");
  EXPECT_EQ(field_of({{"order", "up"}}), "order");
  EXPECT_EQ(field_of({{"min_length", "nan"}}), "min_length");
  EXPECT_EQ(field_of({{"max_length", "-1"}}), "max_length");
  EXPECT_EQ(field_of({{"min_scalar_difference", "x"}}), "min_scalar_difference");
  EXPECT_EQ(field_of({{"max_scalar_difference", "[1]"}}), "max_scalar_difference");
  EXPECT_EQ(field_of({{"sort", "samples"}, {"limit", "10000"}, {"offset", "9223372036854775807"}}), "<accepted>");
}

TEST(ElementQueryParameters, BoxAndSlabAreCommaSeparatedNumbers) {
  const ElementFilters f = parse_element_filters(params({{"box", "0,1,2,3,4.5,5"}, {"slab", "1,2,3,0,0,2,4"}}));
  ASSERT_TRUE(f.box && f.slab);
  EXPECT_EQ(f.box->lo, (Vec3d{0, 1, 2}));
  EXPECT_EQ(f.box->hi, (Vec3d{3, 4.5, 5}));
  EXPECT_EQ(f.slab->point, (Vec3d{1, 2, 3}));
  EXPECT_EQ(f.slab->normal, (Vec3d{0, 0, 1}));
  EXPECT_EQ(f.slab->lo, -2);
  EXPECT_EQ(f.slab->hi, 2);
  EXPECT_FALSE(parse_element_filters(params({})).spatial());
  EXPECT_EQ(field_of({{"box", "0,1,2,3,4"}}), "box");      // too few
  EXPECT_EQ(field_of({{"box", "0,1,2,3,4,5,6"}}), "box");  // too many
  EXPECT_EQ(field_of({{"box", "0,1,2,3,4,"}}), "box[5]");  // an empty one
  EXPECT_EQ(field_of({{"box", "0,1,nan,3,4,5"}}), "box[2]");
  EXPECT_EQ(field_of({{"box", "3,0,0,1,1,1"}}), "box");  // lo > hi
  EXPECT_EQ(field_of({{"box", "0,0,0,1e31,1,1"}}), "box[3]");
  EXPECT_EQ(field_of({{"box", std::string(100000, ',')}}), "box");
  EXPECT_EQ(field_of({{"slab", "0,0,0,0,0,0,1"}}), "slab");  // no normal
  EXPECT_EQ(field_of({{"slab", "0,0,0,0,0,1,0"}}), "slab");  // no thickness
  EXPECT_EQ(field_of({{"slab", "0,0,0,0,0,1,-1"}}), "slab");
}

}  // namespace
}  // namespace de
