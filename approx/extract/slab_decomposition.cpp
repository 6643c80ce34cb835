#include "approx/extract/slab_decomposition.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>

namespace de {

SlabDecomposition::SlabDecomposition(const GridShape& f, int ranks, int align) : shape_(f) {
  const int nz = f.dims[2], runs = nz / std::max(1, align);
  if (ranks == 1) {  // one slab is the whole grid, however it aligns
    starts_ = {0, nz};
    return;
  }
  if (ranks < 1 || runs < ranks)
    throw std::invalid_argument(std::to_string(ranks) + " ranks need at least " + std::to_string(ranks) + " runs of " +
                                std::to_string(align) + " z planes (the coarsest merge stride), and the field has " +
                                std::to_string(nz) + " planes");
  // Equal shares of the runs; the last slab also takes the planes past the last whole run.
  for (int r = 0; r < ranks; ++r) starts_.push_back(align * int(std::int64_t(r) * runs / ranks));
  starts_.push_back(nz);
}

int SlabDecomposition::owner(int plane) const {
  return int(std::upper_bound(starts_.begin() + 1, starts_.end(), plane) - (starts_.begin() + 1));
}

PlaneRun SlabDecomposition::around(int rank, int below, int above) const {
  const int nz = shape_.dims[2];
  const OwnedPlanes own = owned(rank);
  int first = own.first - below, end = own.end + above;
  if (!shape_.periodic) {
    first = std::max(first, 0);
    end = std::min(end, nz);
  }
  if (end - first >= nz) return {shape_.periodic ? first : 0, nz};
  return {first, end - first};
}

PlaneRun SlabDecomposition::gradient_planes(int rank) const { return around(rank, 1, 2); }
PlaneRun SlabDecomposition::field_planes(int rank) const { return around(rank, 2, 3); }

}  // namespace de
