// The access rules: bearer header or query token, and query-string decoding.
#include "server/transport/access_token.h"

#include <gtest/gtest.h>

namespace de {
namespace {

TEST(AccessPolicy, BearerOrQueryToken) {
  const AccessPolicy p{true, "s3cret"};
  EXPECT_TRUE(p.allows("Bearer s3cret", ""));
  EXPECT_TRUE(p.allows("", "s3cret"));
  EXPECT_FALSE(p.allows("Bearer s3cre", ""));
  EXPECT_FALSE(p.allows("Bearer s3cret2", ""));
  EXPECT_FALSE(p.allows("s3cret", ""));
  EXPECT_FALSE(p.allows("", ""));
  const AccessPolicy open{false, ""};
  EXPECT_TRUE(open.allows("", ""));
}

TEST(AccessPolicy, QueryParametersAreDecoded) {
  EXPECT_EQ(query_parameter("/p?a=1&token=x%2Fy", "token"), "x/y");
  EXPECT_EQ(query_parameter("/p?token=abc", "token"), "abc");
  EXPECT_EQ(query_parameter("/p?tokenx=abc", "token"), "");
  EXPECT_EQ(query_parameter("/p", "token"), "");
  EXPECT_EQ(query_parameter("/p?token=%", "token"), "%");
}

}  // namespace
}  // namespace de
