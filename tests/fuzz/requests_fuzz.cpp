// libFuzzer target: the REST request parsers on arbitrary bodies. Each body is parsed as the
// server parses it, then read as a render, pick and job request; every input must be accepted
// or refused with RequestError (naming the field), never anything else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "protocol/cpp/render_request.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string body(reinterpret_cast<const char*>(data), size);
  nlohmann::json json;
  try {
    json = de::parse_json_body(body);
  } catch (const de::RequestError&) {
    return 0;
  }
  for (auto parse : {+[](const nlohmann::json& j) { (void)de::parse_render_request(j); },
                     +[](const nlohmann::json& j) { (void)de::parse_pick_request(j); },
                     +[](const nlohmann::json& j) { (void)de::parse_job_request(j); }}) {
    try {
      parse(json);
    } catch (const de::RequestError&) {
    }
  }
  return 0;
}
