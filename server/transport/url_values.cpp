#include "server/transport/url_values.h"

#include <nlohmann/json.hpp>

#include "protocol/cpp/json_fields.h"

namespace de {

namespace {

nlohmann::json number_text(const std::string& text, const std::string& field) {
  try {
    const nlohmann::json v = nlohmann::json::parse(text);
    if (v.is_number()) return v;
  } catch (const nlohmann::json::exception&) {
  }
  throw RequestError(field, "expected a number, got '" + text + "'");
}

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

double url_number(const std::string& text, const std::string& field, double lo, double hi) {
  return json_number(number_text(text, field), field, lo, hi);
}

std::int64_t url_integer(const std::string& text, const std::string& field, std::int64_t lo, std::int64_t hi) {
  return json_integer(number_text(text, field), field, lo, hi);
}

double QueryParameters::number(const std::string& key, double lo, double hi, double fallback) const {
  const auto text = lookup_(key);
  return text ? url_number(*text, key, lo, hi) : fallback;
}

std::optional<std::vector<double>> QueryParameters::numbers(const std::string& key, std::size_t count, double lo,
                                                            double hi) const {
  const auto text = lookup_(key);
  if (!text) return std::nullopt;
  std::vector<std::string> parts;
  std::size_t from = 0;
  for (;;) {
    const std::size_t comma = text->find(',', from);
    parts.push_back(text->substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos || parts.size() > count) break;
    from = comma + 1;
  }
  if (parts.size() != count) throw RequestError(key, "expected " + std::to_string(count) + " numbers separated by commas");
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) out.push_back(url_number(parts[i], key + "[" + std::to_string(i) + "]", lo, hi));
  return out;
}

std::int64_t QueryParameters::integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::int64_t fallback) const {
  const auto text = lookup_(key);
  return text ? url_integer(*text, key, lo, hi) : fallback;
}

std::size_t QueryParameters::choice(const std::string& key, const std::vector<std::string>& words) const {
  const auto text = lookup_(key);
  if (!text) return 0;
  for (std::size_t i = 0; i < words.size(); ++i)
    if (words[i] == *text) return i;
  std::string list;
  for (const auto& w : words) list += (list.empty() ? "" : ", ") + w;
  throw RequestError(key, "expected one of " + list + ", got '" + *text + "'");
}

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
