// How a distributed extraction cuts the grid among its ranks: into slabs of whole z planes, one
// per rank, in rank order. Slabs rather than pencils or blocks: a slab is one contiguous
// hyperslab of the field file; seed order (x fastest, z slowest) is rank order, so what must
// happen in seed order (the extremum registry, extremum_registry.h) passes once from rank to
// rank; and a rank has two neighbours, so ghost planes and most hand-offs go to them only
// (ARCHITECTURE.md, "Distributed extraction").
//
// A slab starts on a multiple of `align` planes: the coarsest stride of trajectory merging, so
// that no cell of a coarser lattice (known_end_cells.h) straddles two ranks.
#pragma once

#include <string>
#include <vector>

#include "approx/extract/gradient_trajectory.h"
#include "approx/field/field_block.h"

namespace de {

class SlabDecomposition {
 public:
  // Throws std::invalid_argument when there are fewer runs of `align` planes than ranks.
  SlabDecomposition(const GridShape& f, int ranks, int align);

  int ranks() const { return int(starts_.size()) - 1; }
  const GridShape& shape() const { return shape_; }
  OwnedPlanes owned(int rank) const { return {starts_[std::size_t(rank)], starts_[std::size_t(rank) + 1]}; }
  int owner(int plane) const;  // the rank owning a plane 0..nz−1
  // The planes whose gradient a rank holds: its own, 1 below and 2 above (gradient_trajectory.h),
  // cut at the faces of a non-periodic grid, the whole grid when that is as much.
  PlaneRun gradient_planes(int rank) const;
  // The planes of φ for those gradients: one more on either side.
  PlaneRun field_planes(int rank) const;

 private:
  PlaneRun around(int rank, int below, int above) const;
  GridShape shape_;
  std::vector<int> starts_;  // rank r owns planes starts_[r] .. starts_[r + 1] − 1
};

}  // namespace de
