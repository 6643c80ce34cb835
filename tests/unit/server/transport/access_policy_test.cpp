// The access rules both transports share: the token by bearer header, query parameter or cookie,
// and, where it is checked, the page's Origin.
#include "server/transport/access_policy.h"

#include <gtest/gtest.h>

namespace de {
namespace {

using Verdict = AccessPolicy::Verdict;

TEST(AccessPolicy, BearerQueryOrCookieToken) {
  const AccessPolicy p(true, "s3cret");
  EXPECT_EQ(p.check({"Bearer s3cret", "", ""}), Verdict::allowed);
  EXPECT_EQ(p.check({"", "s3cret", ""}), Verdict::allowed);
  EXPECT_EQ(p.check({"", "", "s3cret"}), Verdict::allowed);
  EXPECT_EQ(p.check({"Bearer s3cre", "", ""}), Verdict::wrong_token);
  EXPECT_EQ(p.check({"Bearer s3cret2", "", ""}), Verdict::wrong_token);
  EXPECT_EQ(p.check({"s3cret", "", ""}), Verdict::wrong_token);
  EXPECT_EQ(p.check({"", "", ""}), Verdict::wrong_token);
  EXPECT_EQ(p.check({"Bearer nope", "nope", "s3cret"}), Verdict::allowed);  // any one of them
}

TEST(AccessPolicy, WithoutAuthEveryoneIsAllowed) {
  const AccessPolicy open(false, "");
  EXPECT_EQ(open.check({"", "", ""}), Verdict::allowed);
  EXPECT_EQ(open.check({"Bearer x", "y", "z"}), Verdict::allowed);
}

TEST(AccessPolicy, OriginIsCheckedOnlyWhereGiven) {
  AccessPolicy p(true, "t");
  p.allow_origin("http://127.0.0.1:8080");
  const Credentials ok{"", "t", ""};
  EXPECT_EQ(p.check(ok, std::string("http://127.0.0.1:8080")), Verdict::allowed);
  EXPECT_EQ(p.check(ok, std::string("http://evil.example")), Verdict::foreign_origin);
  EXPECT_EQ(p.check(ok, std::string("")), Verdict::allowed);  // not a browser
  EXPECT_EQ(p.check(ok), Verdict::allowed);                   // REST: no origin check
  // The token is checked first: a foreign page without it is told about the token.
  EXPECT_EQ(p.check({"", "", ""}, std::string("http://evil.example")), Verdict::wrong_token);
  const AccessPolicy open(false, "");
  EXPECT_EQ(open.check({}, std::string("http://evil.example")), Verdict::foreign_origin);
}

TEST(AccessPolicy, ComparesWholeStrings) {
  EXPECT_TRUE(equal_in_constant_time("abc", "abc"));
  EXPECT_FALSE(equal_in_constant_time("abc", "abcd"));
  EXPECT_FALSE(equal_in_constant_time("abcd", "abc"));
  EXPECT_FALSE(equal_in_constant_time("abc", "abd"));
}

}  // namespace
}  // namespace de
