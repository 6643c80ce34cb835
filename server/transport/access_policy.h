// Who may use the server, checked the same way by the REST API and the WebSocket endpoint. The
// token works as notebook servers do it: random at start unless given, printed in the URL, and
// sent back as "Authorization: Bearer T", as "?token=T" (the page and the WebSocket, which
// browsers cannot give headers) or in the cookie the page gets when opened with ?token=.
// Browsers open WebSockets from any page, so the upgrade also checks the page's Origin: only the
// server's own page or an origin given with --allow-origin. REST needs no such check: a foreign
// page cannot read the answers (no CORS headers are sent) and does not get the cookie
// (SameSite=Strict), so without the token it gets nothing.
#pragma once

#include <mutex>
#include <optional>
#include <set>
#include <string>

namespace de {

// Compares in time independent of where the strings differ.
bool equal_in_constant_time(const std::string& a, const std::string& b);

// What a request offers as proof.
struct Credentials {
  std::string authorization;  // the Authorization header
  std::string query_token;    // the token query parameter
  std::string cookie_token;   // the de_token cookie
};

class AccessPolicy {
 public:
  // required false: everyone may (--no-auth).
  AccessPolicy(bool required, std::string token) : required_(required), token_(std::move(token)) {}

  bool required() const { return required_; }
  const std::string& token() const { return token_; }

  // Whether `candidate` is the token (in constant time).
  bool is_token(const std::string& candidate) const { return required_ && equal_in_constant_time(candidate, token_); }

  // A page origin ("http://host:port") that may open WebSockets.
  void allow_origin(const std::string& origin);

  enum class Verdict { allowed, wrong_token, foreign_origin };
  // `origin`: the Origin header where it is checked ("" from a client that is not a browser),
  // nullopt where it is not.
  Verdict check(const Credentials& c, const std::optional<std::string>& origin = std::nullopt) const;

 private:
  bool carries_token(const Credentials& c) const;

  const bool required_;
  const std::string token_;
  mutable std::mutex lock_;
  std::set<std::string> origins_;
};

}  // namespace de
