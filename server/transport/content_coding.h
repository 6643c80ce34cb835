// Which response codings a request accepts. cpp-httplib compresses JSON and text for a client
// that accepts Brotli with Brotli at its slowest quality (11): 3.4 s for the 1.3 MB statistics
// of 20,000 elements on two cores, where gzip takes tens of milliseconds. The server takes
// "br" out of Accept-Encoding before cpp-httplib reads it, so browsers get gzip.
#pragma once

#include <string>
#include <string_view>

namespace de {

// The Accept-Encoding value without the coding `coding` (compared without regard to case, with
// or without a q-value); the others, and their order and parameters, are kept.
std::string accept_encoding_without(const std::string& header, std::string_view coding);

}  // namespace de
