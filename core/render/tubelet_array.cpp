#include "core/render/tubelet_array.h"

#include <tbb/parallel_for.h>

namespace de {

TubeletArray::TubeletArray(const std::vector<Tubelet>& tubelets) : size_(tubelets.size()) {
  if (size_ == 0) return;
  data_ = {std::allocator<Tubelet>().allocate(size_), Free{size_}};
  std::uninitialized_copy(tubelets.begin(), tubelets.end(), data_.get());
}

TubeletArray TubeletArray::gather(std::vector<std::vector<Tubelet>>& blocks) {
  std::vector<std::size_t> offset(blocks.size() + 1, 0);
  for (std::size_t b = 0; b < blocks.size(); ++b) offset[b + 1] = offset[b] + blocks[b].size();
  TubeletArray out;
  out.size_ = offset.back();
  if (out.size_ == 0) return out;
  // Storage without constructing: every tubelet is copied in once, by the thread that copies
  // its block (so the pages are first touched in parallel too).
  out.data_ = {std::allocator<Tubelet>().allocate(out.size_), Free{out.size_}};
  tbb::parallel_for(std::size_t(0), blocks.size(), [&](std::size_t b) {
    std::uninitialized_copy(blocks[b].begin(), blocks[b].end(), out.data_.get() + offset[b]);
    std::vector<Tubelet>().swap(blocks[b]);
  });
  return out;
}

}  // namespace de
