// What a request is refused before it is routed, and what lets it through.
#include "server/transport/request_gate.h"

#include <gtest/gtest.h>

namespace de {
namespace {

const std::vector<RouteInfo> kRoutes = {
    {"GET", "/api/v1/health", true},
    {"GET", "/api/v1/datasets/{name}", false},
    {"POST", "/api/v1/render", false},
    {"POST", "/api/v1/sessions/{id}/camera", false},
};
const std::string kToken = "s3cret";

RequestHead head(std::string method, std::string path, Credentials c = {}) {
  RequestHead h;
  h.method = std::move(method);
  h.path = std::move(path);
  h.credentials = std::move(c);
  return h;
}

Credentials bearer(const std::string& token) { return {"Bearer " + token, "", ""}; }

TEST(RequestGate, CompressedBodiesAreRefusedWhateverTheRoute) {
  const AccessPolicy open(false, "");
  const RequestGate gate(kRoutes, open);
  for (const std::string coding : {"gzip", "br", "deflate", "GZIP, identity"}) {
    RequestHead h = head("POST", "/api/v1/render");
    h.has_body = true;
    h.content_encoding = coding;
    const GateVerdict v = gate.check(h);
    EXPECT_FALSE(v.admitted) << coding;
    EXPECT_EQ(v.status, 415) << coding;
    EXPECT_EQ(v.field, "Content-Encoding");
  }
  RequestHead plain = head("POST", "/api/v1/render");
  plain.has_body = true;
  plain.content_encoding = "identity";
  EXPECT_TRUE(gate.check(plain).admitted);
}

TEST(RequestGate, ABodyIsTakenOnlyByThePostRoutes) {
  const AccessPolicy open(false, "");
  const RequestGate gate(kRoutes, open);
  const auto with_body = [](RequestHead h) {
    h.has_body = true;
    return h;
  };
  EXPECT_TRUE(gate.check(with_body(head("POST", "/api/v1/render"))).admitted);
  EXPECT_TRUE(gate.check(with_body(head("POST", "/api/v1/sessions/ab12/camera"))).admitted);
  for (const RequestHead& h : {with_body(head("GET", "/api/v1/health")), with_body(head("DELETE", "/api/v1/render")),
                               with_body(head("POST", "/api/v1/renderx")), with_body(head("POST", "/api/v1/sessions/a/b/camera")),
                               with_body(head("POST", "/index.html"))}) {
    const GateVerdict v = gate.check(h);
    EXPECT_FALSE(v.admitted) << h.method << " " << h.path;
    EXPECT_EQ(v.status, 400);
    EXPECT_EQ(v.message, h.method + " " + h.path + " takes no request body");
  }
  EXPECT_TRUE(gate.check(head("GET", "/api/v1/datasets/x")).admitted) << "a GET without a body";
}

TEST(RequestGate, TheApiWantsTheTokenThePageAndHealthDoNot) {
  const AccessPolicy policy(true, kToken);
  const RequestGate gate(kRoutes, policy);
  EXPECT_TRUE(gate.check(head("GET", "/api/v1/health")).admitted);
  EXPECT_TRUE(gate.check(head("GET", "/index.html")).admitted);
  EXPECT_TRUE(gate.check(head("GET", "/")).admitted);
  for (const Credentials& c :
       {Credentials{}, bearer("wrong"), bearer(kToken + "x"), Credentials{"", "s3cre", ""}, Credentials{"", "", "S3CRET"}}) {
    const GateVerdict v = gate.check(head("GET", "/api/v1/datasets/x", c));
    EXPECT_FALSE(v.admitted);
    EXPECT_EQ(v.status, 401);
    EXPECT_EQ(v.field, "token");
  }
  // /api/v1/health/ is not the public route.
  EXPECT_FALSE(gate.check(head("GET", "/api/v1/health/")).admitted);
  EXPECT_TRUE(gate.check(head("GET", "/api/v1/datasets/x", bearer(kToken))).admitted);
  EXPECT_TRUE(gate.check(head("GET", "/api/v1/datasets/x", {"", kToken, ""})).admitted);
  EXPECT_TRUE(gate.check(head("GET", "/api/v1/datasets/x", {"", "", kToken})).admitted);
}

TEST(RequestGate, OnlyTheServersOwnTokenInTheQueryBecomesTheCookie) {
  const AccessPolicy policy(true, kToken);
  const RequestGate gate(kRoutes, policy);
  const GateVerdict by_query = gate.check(head("GET", "/api/v1/datasets/x", {"", kToken, ""}));
  EXPECT_EQ(by_query.set_cookie, "de_token=" + kToken + "; Path=/; HttpOnly; SameSite=Strict");
  // The right header and anything at all in ?token=: let in, no cookie of the query's text.
  const GateVerdict by_header = gate.check(head("GET", "/api/v1/datasets/x", {"Bearer " + kToken, "evil; Path=/", ""}));
  EXPECT_TRUE(by_header.admitted);
  EXPECT_EQ(by_header.set_cookie, "");
  EXPECT_EQ(gate.check(head("GET", "/api/v1/datasets/x", bearer(kToken))).set_cookie, "");
}

TEST(RequestGate, RoutesWithParametersMatchOneSegmentEach) {
  EXPECT_EQ(route_regex("/api/v1/jobs/{id}/frames/{n}"), "/api/v1/jobs/([^/]+)/frames/([^/]+)");
  EXPECT_EQ(route_regex("/api/v1/health"), "/api/v1/health");
}

TEST(CookieToken, IsFoundAmongOtherCookiesAndNotInsideThem) {
  EXPECT_EQ(cookie_token("de_token=abc"), "abc");
  EXPECT_EQ(cookie_token("theme=dark; de_token=abc; lang=en"), "abc");
  EXPECT_EQ(cookie_token("theme=dark;de_token=abc"), "abc");
  EXPECT_EQ(cookie_token("xde_token=abc"), "");
  EXPECT_EQ(cookie_token("theme=de_token=abc"), "");
  EXPECT_EQ(cookie_token(""), "");
  EXPECT_EQ(cookie_token("de_token="), "");
}

}  // namespace
}  // namespace de
