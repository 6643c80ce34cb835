#include "server/domain/random_id.h"

#include <cstdint>
#include <random>

namespace de {

std::string random_hex_id() {
  std::random_device rd;  // the kernel's random source
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t v = rd();
    for (int k = 0; k < 8; ++k, v >>= 4) s.push_back(digits[v & 15]);
  }
  return s;
}

}  // namespace de
