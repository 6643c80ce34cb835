#include "server/transport/content_coding.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <string_view>

namespace de {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool same_word(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

// A qvalue: "0" or "1", optionally with up to three decimals ("0.5", "1.000"); none if malformed.
std::optional<double> parse_qvalue(std::string_view q) {
  if (q.empty() || (q[0] != '0' && q[0] != '1')) return std::nullopt;
  double value = q[0] - '0';
  if (q.size() == 1) return value;
  if (q[1] != '.' || q.size() > 5) return std::nullopt;
  double scale = 0.1;
  for (const char c : q.substr(2)) {
    if (c < '0' || c > '9') return std::nullopt;
    value += scale * (c - '0');
    scale /= 10;
  }
  return value <= 1 ? std::optional(value) : std::nullopt;
}

// The q-value of one list member's parameters ("; q=0.5"): 1 when absent, none if malformed.
std::optional<double> member_weight(std::string_view params) {
  double q = 1;
  while (!params.empty()) {
    const std::size_t semicolon = params.find(';');
    const std::string_view param = trim(params.substr(0, semicolon));
    params = semicolon == std::string_view::npos ? std::string_view() : params.substr(semicolon + 1);
    const std::size_t eq = param.find('=');
    if (eq == std::string_view::npos || !same_word(trim(param.substr(0, eq)), "q")) continue;
    const std::optional<double> v = parse_qvalue(trim(param.substr(eq + 1)));
    if (!v) return std::nullopt;
    q = *v;
  }
  return q;
}

}  // namespace

std::string served_content_coding(const std::string& accept_encoding) {
  std::optional<double> gzip, any;  // the weights given to gzip by name and to "*"
  std::string_view rest = accept_encoding;
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view member = trim(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
    const std::size_t semicolon = member.find(';');
    const std::string_view name = trim(member.substr(0, semicolon));
    if (name.empty()) continue;
    const std::optional<double> q =
        member_weight(semicolon == std::string_view::npos ? std::string_view() : member.substr(semicolon + 1));
    const double weight = q.value_or(0);  // a malformed q-value refuses the coding
    if (same_word(name, "gzip") || same_word(name, "x-gzip")) gzip = std::max(gzip.value_or(0), weight);
    else if (name == "*") any = std::max(any.value_or(0), weight);
  }
  const double accepted = gzip ? *gzip : any.value_or(0);
  return accepted > 0 ? "gzip" : "";
}

}  // namespace de
