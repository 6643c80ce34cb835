#include "server/transport/access_token.h"

namespace de {

bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= (unsigned char)(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

bool AccessPolicy::allows(const std::string& authorization_header, const std::string& query_token) const {
  if (!required) return true;
  static const std::string kBearer = "Bearer ";
  if (authorization_header.compare(0, kBearer.size(), kBearer) == 0 &&
      equal_in_constant_time(authorization_header.substr(kBearer.size()), token))
    return true;
  return !query_token.empty() && equal_in_constant_time(query_token, token);
}

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

std::string percent_decode(const std::string& s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && hex_value(s[i + 1]) >= 0 && hex_value(s[i + 2]) >= 0) {
      out.push_back(char(hex_value(s[i + 1]) * 16 + hex_value(s[i + 2])));
      i += 2;
    } else {
      out.push_back(s[i] == '+' ? ' ' : s[i]);
    }
  }
  return out;
}

}  // namespace

std::string query_parameter(const std::string& target, const std::string& key) {
  const auto q = target.find('?');
  if (q == std::string::npos) return {};
  std::size_t pos = q + 1;
  while (pos <= target.size()) {
    std::size_t end = target.find('&', pos);
    if (end == std::string::npos) end = target.size();
    const std::string pair = target.substr(pos, end - pos);
    const auto eq = pair.find('=');
    if (percent_decode(pair.substr(0, eq)) == key) return eq == std::string::npos ? "" : percent_decode(pair.substr(eq + 1));
    pos = end + 1;
  }
  return {};
}

}  // namespace de
