// The framebuffer's 8-bit output: the sRGB code of the mean of the accumulated frames, against
// the sRGB formula in double on fresh random values and at the edges (0, 1, beyond, NaN).
#include "core/render/framebuffer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace de {
namespace {

double srgb_code(double linear) {
  const double c = std::clamp(linear, 0.0, 1.0);
  return 255 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055);
}

TEST(Framebuffer, Rgb8IsTheSrgbCodeOfTheMeanWithinOneStep) {
  const int w = 37, h = 29;  // rows not a multiple of the parallel grain
  Framebuffer fb(w, h);
  std::mt19937 rng(std::random_device{}());
  std::uniform_real_distribution<float> u(-0.2f, 1.3f);
  std::vector<double> sum(std::size_t(w) * h * 3, 0.0);
  const int frames = 3;
  for (int f = 0; f < frames; ++f) {
    for (std::size_t p = 0; p < std::size_t(w) * h; ++p) {
      const Vec3f c{u(rng), u(rng), u(rng)};
      fb.add(p, c);
      sum[3 * p] += c.x;
      sum[3 * p + 1] += c.y;
      sum[3 * p + 2] += c.z;
    }
    fb.finish_frame();
  }
  const std::vector<unsigned char> got = fb.rgb8();
  ASSERT_EQ(got.size(), sum.size());
  double worst = 0;
  for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::abs(double(got[i]) - srgb_code(sum[i] / frames)));
  EXPECT_LE(worst, 1.0);  // rounding to the code, plus the table's step near black
}

TEST(Framebuffer, Rgb8ClampsOutOfRangeAndNaN) {
  Framebuffer fb(4, 1);
  fb.add(0, {0, 0, 0});
  fb.add(1, {1, 1, 1});
  fb.add(2, {-5, 7, 1e30f});
  const float nan = std::numeric_limits<float>::quiet_NaN();
  fb.add(3, {nan, std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()});
  fb.finish_frame();
  const std::vector<unsigned char> want = {0, 0, 0, 255, 255, 255, 0, 255, 255, 0, 255, 0};
  EXPECT_EQ(fb.rgb8(), want);
}

}  // namespace
}  // namespace de
