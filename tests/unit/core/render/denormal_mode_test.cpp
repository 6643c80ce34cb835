// The guard the render threads hold: denormals flushed while it lives, the mode restored after.
#include "core/render/denormal_mode.h"

#include <gtest/gtest.h>

#include <limits>

namespace de {
namespace {

float product(float a, float b) {
  volatile float x = a, y = b;  // computed at run time, under the thread's mode
  return x * y;
}

TEST(FlushDenormals, FlushesWhileItLivesAndRestoresTheMode) {
#if defined(__SSE__)
  const float tiny = std::numeric_limits<float>::min();  // the smallest normal float
  ASSERT_GT(product(tiny, 0.5f), 0.0f) << "denormals already flushed on the test thread";
  {
    const FlushDenormals guard;
    EXPECT_EQ(product(tiny, 0.5f), 0.0f) << "a denormal result is flushed to zero";
    EXPECT_EQ(product(tiny * 0.5f, 1.0f), 0.0f) << "a denormal input reads as zero";
  }
  EXPECT_GT(product(tiny, 0.5f), 0.0f) << "the mode is restored";
#else
  GTEST_SKIP() << "no MXCSR on this CPU";
#endif
}

}  // namespace
}  // namespace de
