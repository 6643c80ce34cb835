#include "server/transport/request_gate.h"

#include <algorithm>

namespace de {

namespace {

GateVerdict refused(int status, std::string field, std::string message) {
  GateVerdict v;
  v.status = status;
  v.field = std::move(field);
  v.message = std::move(message);
  return v;
}

GateVerdict admitted(std::string set_cookie = {}) {
  GateVerdict v;
  v.admitted = true;
  v.set_cookie = std::move(set_cookie);
  return v;
}

}  // namespace

std::string route_regex(const std::string& path) { return std::regex_replace(path, std::regex(R"(\{[a-z_]+\})"), "([^/]+)"); }

std::string cookie_token(const std::string& cookie_header) {
  static const std::regex kToken(R"((?:^|;\s*)de_token=([^;]*))");
  std::smatch m;
  return std::regex_search(cookie_header, m, kToken) ? m[1].str() : std::string();
}

RequestGate::RequestGate(const std::vector<RouteInfo>& routes, const AccessPolicy& access) : access_(access) {
  for (const RouteInfo& r : routes) {
    if (r.method == "POST") body_routes_.emplace_back(route_regex(r.path));
    if (r.public_route) public_paths_.push_back(r.path);
  }
}

bool RequestGate::takes_body(const RequestHead& head) const {
  return head.method == "POST" && std::any_of(body_routes_.begin(), body_routes_.end(),
                                              [&](const std::regex& r) { return std::regex_match(head.path, r); });
}

bool RequestGate::is_public(const std::string& path) const {
  // The page's files are the same for everyone and hold no data; the page asks for the token
  // (from its URL) when it calls the API.
  if (path.rfind("/api/", 0) != 0) return true;
  return std::find(public_paths_.begin(), public_paths_.end(), path) != public_paths_.end();
}

GateVerdict RequestGate::check(const RequestHead& head) const {
  if (!head.content_encoding.empty() && head.content_encoding != "identity")
    return refused(415, "Content-Encoding", "request bodies are taken uncompressed");
  if (head.has_body && !takes_body(head)) return refused(400, "", head.method + " " + head.path + " takes no request body");
  if (!access_.required() || is_public(head.path)) return admitted();
  if (access_.check(head.credentials) != AccessPolicy::Verdict::allowed)
    return refused(401, "token", "missing or wrong access token (Authorization: Bearer TOKEN, or ?token=TOKEN)");
  // Only the server's own token becomes the cookie: a request may carry the right token in its
  // header and anything at all in ?token=.
  const std::string& query = head.credentials.query_token;
  if (!query.empty() && access_.is_token(query))
    return admitted("de_token=" + access_.token() + "; Path=/; HttpOnly; SameSite=Strict");
  return admitted();
}

}  // namespace de
