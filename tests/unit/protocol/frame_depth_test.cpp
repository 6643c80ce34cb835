// The depth section of session frames (protocol/session.md, "Depth"): each texel decodes to the
// nearest hit of its block within half a quantisation step (against a double reference on
// random frames with holes, odd sizes and a wide range of distances), blocks without a hit are
// 0, and pack_frame lays the section after the JPEG.
#include "protocol/cpp/frame_depth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "protocol/cpp/session_messages.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

TEST(FrameDepth, TexelsHoldTheNearestHitOfTheirBlock) {
  std::mt19937_64 rng(test_seed());
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const int w = 1 + int(rng() % 67), h = 1 + int(rng() % 53);
    const double lo = std::pow(10.0, -3 + 6 * u(rng)), hi = lo * (1 + std::pow(10.0, -4 + 7 * u(rng)));
    const double holes = u(rng);
    std::vector<float> d(std::size_t(w) * h);
    for (float& v : d) {
      const double r = u(rng);
      v = r < holes * 0.8 ? kInf : r < holes * 0.9 ? std::numeric_limits<float>::quiet_NaN() : float(lo + (hi - lo) * u(rng));
    }
    const FrameDepth fd = encode_frame_depth(d.data(), w, h);
    ASSERT_EQ(fd.width, (w + 3) / 4);
    ASSERT_EQ(fd.height, (h + 3) / 4);
    ASSERT_EQ(fd.values.size(), std::size_t(fd.width) * fd.height);
    const double step = (double(fd.far) - double(fd.near)) / kDepthLevels;
    for (int ty = 0; ty < fd.height; ++ty)
      for (int tx = 0; tx < fd.width; ++tx) {
        double nearest = std::numeric_limits<double>::infinity();  // the reference, in double
        for (int y = 4 * ty; y < std::min(h, 4 * ty + 4); ++y)
          for (int x = 4 * tx; x < std::min(w, 4 * tx + 4); ++x) {
            const float v = d[std::size_t(y) * w + x];
            if (std::isfinite(v)) nearest = std::min(nearest, double(v));
          }
        const std::uint16_t value = fd.values[std::size_t(ty) * fd.width + tx];
        if (!std::isfinite(nearest)) {
          ASSERT_EQ(value, kDepthNone) << tx << "," << ty;
          continue;
        }
        ASSERT_NE(value, kDepthNone);
        ASSERT_NEAR(decode_frame_depth(fd, value), nearest, 0.5 * step + 1e-6 * nearest) << "frame " << w << "x" << h;
      }
  }
}

TEST(FrameDepth, ExtremeFrames) {
  const float one = 7.5f;
  FrameDepth fd = encode_frame_depth(&one, 1, 1);  // a single pixel: near = far
  ASSERT_EQ(fd.values.size(), 1u);
  EXPECT_EQ(decode_frame_depth(fd, fd.values[0]), 7.5);
  const std::vector<float> nothing(9 * 5, kInf);
  fd = encode_frame_depth(nothing.data(), 9, 5);  // nothing hit
  EXPECT_EQ(fd.width, 3);
  EXPECT_EQ(fd.height, 2);
  for (const std::uint16_t v : fd.values) EXPECT_EQ(v, kDepthNone);
  const std::vector<float> bad = {-1.0f, -kInf, std::numeric_limits<float>::quiet_NaN(), 2.0f};
  fd = encode_frame_depth(bad.data(), 4, 1);  // negatives and infinities are no hits
  ASSERT_EQ(fd.values.size(), 1u);
  EXPECT_EQ(decode_frame_depth(fd, fd.values[0]), 2.0);
  EXPECT_TRUE(encode_frame_depth(nullptr, 0, 0).values.empty());
  const std::vector<float> wide = {1e-6f, 1e30f, 3e38f, 5.0f};
  fd = encode_frame_depth(wide.data(), 2, 2);
  EXPECT_EQ(decode_frame_depth(fd, fd.values[0]), double(1e-6f));
}

TEST(FrameDepth, PackedAfterTheJpeg) {
  FrameHeader h;
  h.seq = 3;
  h.width = 6;
  h.height = 5;
  std::vector<float> d(30, kInf);
  d[0] = 2;
  d[29] = 4;
  const FrameDepth fd = encode_frame_depth(d.data(), 6, 5);
  const std::vector<unsigned char> jpeg = {0xFF, 0xD8, 0xFF, 0xD9};
  const std::string packed = pack_frame(h, jpeg, &fd);
  const std::uint32_t n = std::uint32_t(std::uint8_t(packed[0])) | std::uint32_t(std::uint8_t(packed[1])) << 8;
  const nlohmann::json header = nlohmann::json::parse(packed.substr(4, n));
  EXPECT_EQ(header["jpeg_bytes"], 4);
  EXPECT_EQ(header["depth"]["width"], 2);
  EXPECT_EQ(header["depth"]["height"], 2);
  EXPECT_EQ(header["depth"]["block"], 4);
  EXPECT_EQ(header["depth"]["bytes"], 8);
  EXPECT_EQ(header["depth"]["near"], 2.0);
  EXPECT_EQ(header["depth"]["far"], 4.0);
  ASSERT_EQ(packed.size(), 4 + n + 4 + 8);
  EXPECT_EQ(packed.substr(4 + n, 4), std::string("\xFF\xD8\xFF\xD9", 4));
  auto value = [&](int i) {
    return std::uint16_t(std::uint8_t(packed[4 + n + 4 + 2 * i]) | std::uint8_t(packed[4 + n + 5 + 2 * i]) << 8);
  };
  EXPECT_EQ(value(0), 1);  // near
  EXPECT_EQ(value(1), kDepthNone);
  EXPECT_EQ(value(2), kDepthNone);
  EXPECT_EQ(value(3), 65535);  // far
  // Without a depth section the frame ends with its JPEG, as for older clients.
  const std::string plain = pack_frame(h, jpeg);
  const std::uint32_t m = std::uint32_t(std::uint8_t(plain[0])) | std::uint32_t(std::uint8_t(plain[1])) << 8;
  EXPECT_EQ(plain.size(), 4 + m + 4);
  EXPECT_FALSE(nlohmann::json::parse(plain.substr(4, m)).contains("depth"));
}

}  // namespace
}  // namespace de
