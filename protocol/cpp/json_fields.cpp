#include "protocol/cpp/json_fields.h"

#include <cmath>

namespace de {

nlohmann::json parse_json_body(const std::string& body) {
  using json = nlohmann::json;
  std::string last_key;  // the number that overflows belongs to the key read last
  const json::parser_callback_t watch = [&](int depth, json::parse_event_t event, json& parsed) {
    if (depth > kMaxJsonDepth) throw RequestError("", "the body nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    if (event == json::parse_event_t::key) last_key = parsed.get<std::string>();
    return true;
  };
  try {
    return json::parse(body, watch);
  } catch (const json::parse_error& e) {
    throw RequestError("", "the body is not valid JSON (at byte " + std::to_string(e.byte) + ")");
  } catch (const json::out_of_range&) {
    throw RequestError(last_key, "a number is beyond the range of a double");
  } catch (const json::exception&) {
    throw RequestError("", "the body is not valid JSON");
  }
}

std::string json_text(const nlohmann::json& j) { return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace); }

JsonFields::JsonFields(const nlohmann::json& object, std::string path) : object_(object), path_(std::move(path)) {
  if (!object_.is_object()) throw RequestError(path_, "expected a JSON object");
}

bool JsonFields::has(const std::string& key) const { return object_.contains(key) && !object_.at(key).is_null(); }

const nlohmann::json* JsonFields::need(const std::string& key, bool has_fallback) {
  read_.insert(key);
  if (has(key)) return &object_.at(key);
  if (!has_fallback) throw RequestError(path_of(key), "is required");
  return nullptr;
}

bool JsonFields::null(const std::string& key) {
  if (!object_.contains(key) || !object_.at(key).is_null()) return false;
  read_.insert(key);
  return true;
}

const nlohmann::json& JsonFields::raw(const std::string& key) { return *need(key, false); }

std::string JsonFields::string(const std::string& key, std::optional<std::string> fallback) {
  const nlohmann::json* v = need(key, fallback.has_value());
  if (!v) return *fallback;
  if (!v->is_string()) throw RequestError(path_of(key), "expected a string");
  return v->get<std::string>();
}

bool JsonFields::boolean(const std::string& key, std::optional<bool> fallback) {
  const nlohmann::json* v = need(key, fallback.has_value());
  if (!v) return *fallback;
  if (!v->is_boolean()) throw RequestError(path_of(key), "expected true or false");
  return v->get<bool>();
}

double JsonFields::number(const std::string& key, double lo, double hi, std::optional<double> fallback) {
  const nlohmann::json* v = need(key, fallback.has_value());
  if (!v) return *fallback;
  return json_number(*v, path_of(key), lo, hi);
}

std::int64_t JsonFields::integer(const std::string& key, std::int64_t lo, std::int64_t hi, std::optional<std::int64_t> fallback) {
  const nlohmann::json* v = need(key, fallback.has_value());
  if (!v) return *fallback;
  return json_integer(*v, path_of(key), lo, hi);
}

std::string JsonFields::choice(const std::string& key, const std::set<std::string>& words, std::optional<std::string> fallback) {
  const std::string s = string(key, std::move(fallback));
  if (words.count(s)) return s;
  std::string list;
  for (const std::string& w : words) list += (list.empty() ? "" : ", ") + w;
  throw RequestError(path_of(key), "expected one of " + list + ", got '" + s + "'");
}

void JsonFields::finish() const {
  for (const auto& [key, value] : object_.items())
    if (!read_.count(key)) throw RequestError(path_of(key), "unknown field");
}

double json_number(const nlohmann::json& v, const std::string& path, double lo, double hi) {
  if (!v.is_number()) throw RequestError(path, "expected a number");
  const double d = v.get<double>();
  if (!std::isfinite(d)) throw RequestError(path, "expected a finite number");
  if (d < lo || d > hi) {
    throw RequestError(
        path, nlohmann::json(d).dump() + " is outside [" + nlohmann::json(lo).dump() + ", " + nlohmann::json(hi).dump() + "]");
  }
  return d;
}

std::int64_t json_integer(const nlohmann::json& v, const std::string& path, std::int64_t lo, std::int64_t hi) {
  if (v.is_number_integer()) {
    // Unsigned values beyond int64 are out of range for every field we have.
    if (v.is_number_unsigned() && v.get<std::uint64_t>() > std::uint64_t(INT64_MAX))
      throw RequestError(path, v.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    const std::int64_t i = v.get<std::int64_t>();
    if (i < lo || i > hi)
      throw RequestError(path, std::to_string(i) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return i;
  }
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && d == std::floor(d) && d >= double(lo) && d <= double(hi)) return std::int64_t(d);
    throw RequestError(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + v.dump());
  }
  throw RequestError(path, "expected an integer");
}

}  // namespace de
