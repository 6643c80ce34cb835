#include "server/transport/content_coding.h"

#include <algorithm>
#include <cctype>

namespace de {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool same_coding(std::string_view a, std::string_view b) {
  return a.size() == b.size() &&
         std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) { return std::tolower((unsigned char)x) == std::tolower((unsigned char)y); });
}

}  // namespace

std::string accept_encoding_without(const std::string& header, std::string_view coding) {
  std::string out;
  std::string_view rest = header;
  while (true) {
    const std::size_t comma = rest.find(',');
    const std::string_view item = trim(rest.substr(0, comma));
    const std::string_view name = trim(item.substr(0, item.find(';')));  // "br;q=0.9" names br
    if (!item.empty() && !same_coding(name, coding)) {
      if (!out.empty()) out += ", ";
      out += item;
    }
    if (comma == std::string_view::npos) break;
    rest.remove_prefix(comma + 1);
  }
  return out;
}

}  // namespace de
