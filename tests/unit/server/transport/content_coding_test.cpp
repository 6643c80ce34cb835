// The coding a response gets from what browsers send, odd spellings and hostile ones.
#include "server/transport/content_coding.h"

#include <gtest/gtest.h>

namespace de {
namespace {

TEST(AcceptEncoding, BrowsersGetGzipNeverBrotli) {
  EXPECT_EQ(served_content_coding("gzip, deflate, br"), "gzip");
  EXPECT_EQ(served_content_coding("gzip, deflate, br, zstd"), "gzip");
  EXPECT_EQ(served_content_coding("br;q=1.0, gzip;q=0.8, *;q=0.1"), "gzip");
  EXPECT_EQ(served_content_coding(" GZIP ,br"), "gzip");
  EXPECT_EQ(served_content_coding("x-gzip"), "gzip");
  EXPECT_EQ(served_content_coding("*"), "gzip");
}

TEST(AcceptEncoding, NamesThatMerelyContainACodingAreNotIt) {
  // cpp-httplib looked for the substring: each of these once got Brotli.
  EXPECT_EQ(served_content_coding("xbr"), "");
  EXPECT_EQ(served_content_coding("brotli"), "");
  EXPECT_EQ(served_content_coding("br"), "");
  EXPECT_EQ(served_content_coding("gzip, abr"), "gzip");
  EXPECT_EQ(served_content_coding("gzipped, xgzip"), "");
  EXPECT_EQ(served_content_coding(""), "");
  EXPECT_EQ(served_content_coding(",, ,"), "");
}

TEST(AcceptEncoding, QValuesOfZeroRefuse) {
  // "gzip;q=0" was served gzip.
  EXPECT_EQ(served_content_coding("gzip;q=0"), "");
  EXPECT_EQ(served_content_coding("gzip; q=0.000"), "");
  EXPECT_EQ(served_content_coding("gzip;Q=0, *;q=1"), "") << "gzip named and refused; * does not bring it back";
  EXPECT_EQ(served_content_coding("*;q=0"), "");
  EXPECT_EQ(served_content_coding("deflate, *;q=0.5"), "gzip");
  EXPECT_EQ(served_content_coding("gzip;q=0.001"), "gzip");
  EXPECT_EQ(served_content_coding("gzip;q=1.000"), "gzip");
  EXPECT_EQ(served_content_coding("gzip;level=9;q=0.5"), "gzip");
}

TEST(AcceptEncoding, MalformedQValuesRefuseTheirCoding) {
  for (const char* bad :
       {"gzip;q=", "gzip;q=2", "gzip;q=1.5", "gzip;q=0.0001", "gzip;q=-1", "gzip;q=abc", "gzip;q=0x1", "gzip;q=1e0", "gzip;q=.5"})
    EXPECT_EQ(served_content_coding(bad), "") << bad;
}

}  // namespace
}  // namespace de
