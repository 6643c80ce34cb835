// Phases 1 and 2 of DE extraction, one direction after the other: the trajectories of every own
// grid point traced down (level_tracing.h) and their ends named as minima (the registry, in
// seed order over the ranks), then the same up to the maxima. What is kept of the first
// direction while the second is traced is the extremum's id, 4 bytes a grid point, and the few
// non-zero periods: a rank holds the gradient, one direction's ends and those ids, not both
// directions' ends (ARCHITECTURE.md, "Distributed extraction", says where the bytes go).
#pragma once

#include <compare>
#include <cstdint>
#include <memory>
#include <vector>

#include "approx/comm/communicator.h"
#include "approx/extract/extremum_registry.h"
#include "approx/extract/level_tracing.h"

namespace de {

// An extremum as the end of a grid point's trajectory sees it: its id, and the whole periods
// between the end (unwrapped, continuous from the grid point) and the extremum's folded
// position. Grid points of one DE share a few of these, so a grid point holds an index into a
// table of them (4 bytes) rather than the periods themselves.
struct ExtremumImage {
  std::int32_t id = -1;
  std::int16_t periods[3] = {0, 0, 0};
  auto operator<=>(const ExtremumImage&) const = default;
};

// Per grid point an index into a table of images, or −1: 2 bytes each while the table has
// fewer than 65,535 entries (a rank's grid points rarely see more extrema), 4 from then on.
class ImageIndices {
 public:
  void assign(std::size_t count);  // all −1
  std::size_t size() const { return wide_ ? wide_values_.size() : narrow_values_.size(); }
  std::int32_t operator[](std::size_t n) const {
    if (wide_) return wide_values_[n];
    return narrow_values_[n] == kNone ? -1 : std::int32_t(narrow_values_[n]);
  }
  void set(std::size_t n, std::int32_t index);  // widens all on the first index ≥ 65,535
  bool wide() const { return wide_; }

 private:
  static constexpr std::uint16_t kNone = 0xFFFF;
  bool wide_ = false;
  std::vector<std::uint16_t> narrow_values_;
  std::vector<std::int32_t> wide_values_;
};

struct SeedExtrema {
  // Per own grid point: its minimum's image in `min_images` and its maximum's in `max_images`,
  // −1 where either trajectory reached no end (both are then −1).
  ImageIndices min, max;
  std::vector<ExtremumImage> min_images, max_images;  // this rank's, each once
  // Every rank's extrema, in the order they were found (their ids).
  std::vector<ExtremumRegistry::Added> minima, maxima;
  TraceCounts counts;
};

// Collective. `g` is let go of as soon as the last trajectory has ended, before the maxima are
// named: a caller that keeps no copy of it has it freed there.
SeedExtrema find_seed_extrema(const Communicator& comm, std::shared_ptr<const GradientField> g, const SlabDecomposition& slabs,
                              const ExtractionSettings& s);

}  // namespace de
