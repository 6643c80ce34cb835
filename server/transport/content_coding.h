// Which response coding a request gets. cpp-httplib decides by looking for the substrings "br"
// and "gzip" in Accept-Encoding: "xbr", "brotli" or "gzip, abr" got Brotli at its slowest
// quality (11: 3.4 s for the 1.3 MB statistics of 20,000 elements on two cores, where gzip takes
// tens of milliseconds, 23 times the CPU), and "gzip;q=0" got gzip. So the server parses the
// header itself (RFC 9110, 12.5.3: tokens, q-values, "*") and hands cpp-httplib a value it
// cannot misread: "gzip" or nothing. Brotli is never chosen.
#pragma once

#include <string>

namespace de {

// "gzip" when the Accept-Encoding value accepts gzip (a gzip or x-gzip token, or "*" while gzip
// is not named, with a q-value above 0), else "" (identity). Tokens are compared without
// regard to case; a malformed q-value refuses its token.
std::string served_content_coding(const std::string& accept_encoding);

}  // namespace de
