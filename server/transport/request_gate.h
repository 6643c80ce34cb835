// What is asked of a request before it is routed, and so before any of its body is read: a
// compressed body (cpp-httplib would inflate it without bound), a body where no route takes one,
// and the access token (the header, ?token= or the page's cookie). A refused request's body is
// never read, so the caller closes its connection after the answer. Knows nothing of HTTP
// libraries: the caller hands over the head of the request.
#pragma once

#include <regex>
#include <string>
#include <vector>

#include "server/transport/access_policy.h"
#include "server/transport/route_info.h"

namespace de {

struct RequestHead {
  std::string method;
  std::string path;
  bool has_body = false;         // however it is framed (Content-Length or Transfer-Encoding)
  std::string content_encoding;  // the Content-Encoding header
  Credentials credentials;
};

struct GateVerdict {
  bool admitted = false;
  // When refused: the error answer.
  int status = 0;
  std::string field;
  std::string message;
  // When admitted with the server's own token in ?token=: the Set-Cookie value that lets the
  // page's later requests in without it.
  std::string set_cookie;
};

class RequestGate {
 public:
  RequestGate(const std::vector<RouteInfo>& routes, const AccessPolicy& access);

  GateVerdict check(const RequestHead& head) const;

 private:
  bool takes_body(const RequestHead& head) const;
  bool is_public(const std::string& path) const;

  const AccessPolicy& access_;
  std::vector<std::regex> body_routes_;
  std::vector<std::string> public_paths_;
};

// The path of a route as the regex cpp-httplib matches: each {param} one path segment.
std::string route_regex(const std::string& path);

// The token in a Cookie header's "de_token" cookie, "" without one.
std::string cookie_token(const std::string& cookie_header);

}  // namespace de
