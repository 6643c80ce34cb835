// Ids no client can guess (sessions, jobs) and the default access token.
#pragma once

#include <string>

namespace de {

// 32 hex digits (128 bits) from the system's random source.
std::string random_hex_id();

}  // namespace de
