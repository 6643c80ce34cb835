// Taking one coding out of Accept-Encoding (what browsers send, and odd spellings of it).
#include "server/transport/content_coding.h"

#include <gtest/gtest.h>

namespace de {
namespace {

TEST(AcceptEncoding, WithoutBrotliKeepsTheOthersInOrder) {
  EXPECT_EQ(accept_encoding_without("gzip, deflate, br", "br"), "gzip, deflate");
  EXPECT_EQ(accept_encoding_without("gzip, deflate, br, zstd", "br"), "gzip, deflate, zstd");
  EXPECT_EQ(accept_encoding_without("br;q=1.0, gzip;q=0.8, *;q=0.1", "br"), "gzip;q=0.8, *;q=0.1");
  EXPECT_EQ(accept_encoding_without(" BR ,gzip", "br"), "gzip");
  EXPECT_EQ(accept_encoding_without("br", "br"), "");
  EXPECT_EQ(accept_encoding_without("", "br"), "");
  EXPECT_EQ(accept_encoding_without("gzip", "br"), "gzip");
  // Only the coding itself: names that merely contain it stay.
  EXPECT_EQ(accept_encoding_without("brotli-x, xbr, gzip", "br"), "brotli-x, xbr, gzip");
  EXPECT_EQ(accept_encoding_without(",, br ,, gzip,", "br"), "gzip");
}

}  // namespace
}  // namespace de
