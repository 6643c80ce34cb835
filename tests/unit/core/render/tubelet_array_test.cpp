// The scene's tubelet array: blocks gathered in parallel keep their order and are let go; a
// vector converts as it is.
#include "core/render/tubelet_array.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace de {
namespace {

Tubelet numbered(std::uint32_t k) {
  Tubelet tb;
  tb.element = k;
  tb.segment = 3 * k + 1;
  tb.c0 = {float(k), -float(k), 0.5f};
  return tb;
}

TEST(TubeletArray, GatheredBlocksKeepTheirOrderAndAreLetGo) {
  std::vector<std::vector<Tubelet>> blocks(300);
  std::vector<Tubelet> expected;
  std::uint32_t k = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b)
    for (std::size_t n = 0; n < (b * 7) % 11; ++n) {  // some blocks empty
      blocks[b].push_back(numbered(k++));
      expected.push_back(blocks[b].back());
    }
  const TubeletArray array = TubeletArray::gather(blocks);
  ASSERT_EQ(array.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) ASSERT_EQ(std::memcmp(&array[i], &expected[i], sizeof(Tubelet)), 0) << i;
  for (const auto& b : blocks) EXPECT_EQ(b.capacity(), 0u);
  EXPECT_EQ(array.span().data(), array.begin());
  EXPECT_EQ(array.end() - array.begin(), std::ptrdiff_t(expected.size()));
}

TEST(TubeletArray, EmptyAndFromAVector) {
  std::vector<std::vector<Tubelet>> none(4);
  EXPECT_TRUE(TubeletArray::gather(none).empty());
  EXPECT_TRUE(TubeletArray().span().empty());
  const std::vector<Tubelet> v{numbered(5), numbered(9)};
  const TubeletArray array = v;
  ASSERT_EQ(array.size(), 2u);
  EXPECT_EQ(array[1].element, 9u);
  EXPECT_EQ(array[0].segment, 16u);
}

}  // namespace
}  // namespace de
