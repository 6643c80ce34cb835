// The tubelets of a scene in one block of memory, gathered in parallel from the blocks of
// elements they were built in. A std::vector would be written on one thread first (value-
// initialised, or grown by copying into it): on a scene of 10⁷ tubelets, first touching its
// gigabytes from one thread took longer than building the tubelets (docs/decisions.md).
#pragma once

#include <cstddef>
#include <memory>
#include <span>
#include <type_traits>
#include <vector>

#include "core/geometry/tubelet.h"

namespace de {

class TubeletArray {
 public:
  TubeletArray() = default;
  // The tubelets of a vector, as they are (a vector converts, as to a span).
  TubeletArray(const std::vector<Tubelet>& tubelets);  // NOLINT(google-explicit-constructor)
  // The blocks one after another; each block is let go once it is copied.
  static TubeletArray gather(std::vector<std::vector<Tubelet>>& blocks);

  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  const Tubelet& operator[](std::size_t i) const { return data_[i]; }
  const Tubelet* begin() const { return data_.get(); }
  const Tubelet* end() const { return data_.get() + size_; }
  std::span<const Tubelet> span() const { return {begin(), size_}; }

 private:
  static_assert(std::is_trivially_destructible_v<Tubelet> && std::is_trivially_copyable_v<Tubelet>);
  struct Free {
    std::size_t count = 0;
    void operator()(Tubelet* p) const { std::allocator<Tubelet>().deallocate(p, count); }
  };
  std::unique_ptr<Tubelet[], Free> data_{nullptr, Free{}};
  std::size_t size_ = 0;
};

}  // namespace de
