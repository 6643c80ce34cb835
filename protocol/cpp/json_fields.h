// Reading request JSON field by field, so that every rejection names the field it is about
// ("camera.position[2]: expected a finite number"). Unknown fields are errors too: a typo in a
// script ("shadow" for "shadows") should fail loudly, not render something else.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

namespace de {

// A request that cannot be served as asked; `field` is a dotted path into the request ("" for
// the request as a whole).
class RequestError : public std::runtime_error {
 public:
  RequestError(std::string field, const std::string& message)
      : std::runtime_error((field.empty() ? std::string("request") : field) + ": " + message), field_(std::move(field)),
        text_((field_.empty() ? std::string("request") : field_) + ": " + message) {}
  const std::string& field() const { return field_; }
  // what() as a std::string: the whole of it, where a NUL byte from outside ends what().
  const std::string& text() const { return text_; }

 private:
  std::string field_, text_;
};

// How deep JSON from outside may nest (request bodies, session messages, .dee metadata): deeper
// documents are refused while parsing, before any recursive walk over them could exhaust the stack.
inline constexpr int kMaxJsonDepth = 64;

// Parses a request body. A syntax error names the byte where it happened, a number beyond the
// range of a double names the key it belongs to, and nesting beyond kMaxJsonDepth is refused.
nlohmann::json parse_json_body(const std::string& body);

// JSON as the service sends it: compact, and with any invalid UTF-8 (a request's path, a
// header) replaced by U+FFFD rather than thrown over.
std::string json_text(const nlohmann::json& j);

// One JSON object being read; call finish() after the last field to reject unknown ones.
class JsonFields {
 public:
  JsonFields(const nlohmann::json& object, std::string path);

  bool has(const std::string& key) const;  // present and not null
  // Present and null (an explicit "none"); marks the field as read.
  bool null(const std::string& key);
  const nlohmann::json& raw(const std::string& key);  // marks the field as read; must exist

  std::string string(const std::string& key, std::optional<std::string> fallback = {});
  bool boolean(const std::string& key, std::optional<bool> fallback = {});
  double number(const std::string& key, double lo, double hi, std::optional<double> fallback = {});
  // An integer in [lo, hi] (a JSON number with no fractional part).
  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::optional<std::int64_t> fallback = {});
  // One of the given words.
  std::string choice(const std::string& key, const std::set<std::string>& words, std::optional<std::string> fallback = {});

  std::string path_of(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  void finish() const;

 private:
  const nlohmann::json* need(const std::string& key, bool has_fallback);

  const nlohmann::json& object_;
  std::string path_;
  std::set<std::string> read_;
};

// An integer in [lo, hi] read from a JSON value at `path`.
std::int64_t json_integer(const nlohmann::json& v, const std::string& path, std::int64_t lo, std::int64_t hi);
// A finite number in [lo, hi].
double json_number(const nlohmann::json& v, const std::string& path, double lo, double hi);

}  // namespace de
