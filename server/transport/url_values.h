// Values a client puts in a URL (query parameters, path segments). Numbers are read as JSON
// numbers, so that they are checked by the same rules as the fields of a request body, and every
// rejection is a RequestError naming the parameter.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace de {

// Text read as a number in [lo, hi] / an integer in [lo, hi]; `field` names it in the error.
double url_number(const std::string& text, const std::string& field, double lo, double hi);
std::int64_t url_integer(const std::string& text, const std::string& field, std::int64_t lo, std::int64_t hi);

// The query parameters of a request, each read with a fallback for when it is absent.
class QueryParameters {
 public:
  using Lookup = std::function<std::optional<std::string>(const std::string& key)>;
  explicit QueryParameters(Lookup lookup) : lookup_(std::move(lookup)) {}

  double number(const std::string& key, double lo, double hi, double fallback) const;
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::int64_t fallback) const;
  // Exactly `count` comma-separated numbers, each in [lo, hi] (none when absent); an error names
  // the parameter and the position ("box[3]").
  std::optional<std::vector<double>> numbers(const std::string& key, std::size_t count, double lo, double hi) const;
  // One of `words` (the first when absent); its position in the list.
  std::size_t choice(const std::string& key, const std::vector<std::string>& words) const;

 private:
  Lookup lookup_;
};

// The value of `key` in a URL's query string ("/p?a=1&token=x" → "x"), percent-decoded; "" if absent.
std::string query_parameter(const std::string& target, const std::string& key);

}  // namespace de
