// libFuzzer target: the WebSocket session messages (protocol/session.md) on arbitrary text.
// Every message must be accepted or refused with RequestError, never anything else.
#include <cstddef>
#include <cstdint>
#include <string>

#include "protocol/cpp/session_messages.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    (void)de::parse_client_message(text, de::SessionSettings{});
  } catch (const de::RequestError&) {
  }
  return 0;
}
