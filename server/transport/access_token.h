// The access token (as notebook servers do it): random at start unless given, printed in the
// URL, and sent back by clients as "Authorization: Bearer T" or "?token=T" (the page and the
// WebSocket, which browsers cannot give headers).
#pragma once

#include <string>

namespace de {

struct AccessPolicy {
  bool required = true;
  std::string token;

  // Whether an Authorization header value or a token query parameter carries the token.
  bool allows(const std::string& authorization_header, const std::string& query_token) const;
};

// Compares in time independent of where the strings differ.
bool equal_in_constant_time(const std::string& a, const std::string& b);

// The value of `key` in a URL's query string ("/p?a=1&token=x" → "x"), percent-decoded; "" if absent.
std::string query_parameter(const std::string& target, const std::string& key);

}  // namespace de
