#include "server/transport/access_policy.h"

namespace de {

bool equal_in_constant_time(const std::string& a, const std::string& b) {
  unsigned char diff = a.size() == b.size() ? 0 : 1;
  for (std::size_t i = 0; i < a.size(); ++i) diff |= (unsigned char)(a[i] ^ (i < b.size() ? b[i] : 0));
  return diff == 0;
}

void AccessPolicy::allow_origin(const std::string& origin) {
  std::lock_guard<std::mutex> g(lock_);
  origins_.insert(origin);
}

bool AccessPolicy::carries_token(const Credentials& c) const {
  static const std::string kBearer = "Bearer ";
  if (c.authorization.compare(0, kBearer.size(), kBearer) == 0 &&
      equal_in_constant_time(c.authorization.substr(kBearer.size()), token_))
    return true;
  for (const std::string* t : {&c.query_token, &c.cookie_token})
    if (!t->empty() && equal_in_constant_time(*t, token_)) return true;
  return false;
}

AccessPolicy::Verdict AccessPolicy::check(const Credentials& c, const std::optional<std::string>& origin) const {
  if (required_ && !carries_token(c)) return Verdict::wrong_token;
  if (origin && !origin->empty()) {
    std::lock_guard<std::mutex> g(lock_);
    if (!origins_.count(*origin)) return Verdict::foreign_origin;
  }
  return Verdict::allowed;
}

}  // namespace de
