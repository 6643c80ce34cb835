// Phases 1 and 2 of DE extraction, one direction after the other: the trajectories of every own
// grid point traced down (level_tracing.h) and their ends named as minima (the registry, in
// seed order over the ranks), then the same up to the maxima. What is kept of the first
// direction while the second is traced is the extremum's id, 4 bytes a grid point, and the few
// non-zero periods: a rank holds the gradient, one direction's ends and those ids, not both
// directions' ends (ARCHITECTURE.md, "Distributed extraction", says where the bytes go).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "approx/comm/communicator.h"
#include "approx/extract/extremum_registry.h"
#include "approx/extract/level_tracing.h"

namespace de {

// Whole periods of one grid point's DE (max's image − min's image), where they are not zero.
struct SeedPeriods {
  std::uint64_t at = 0;  // own grid point (x fastest, from the rank's first plane)
  std::int16_t periods[3] = {0, 0, 0};
};

struct SeedExtrema {
  // Per own grid point: the minimum's id in `minima` and the maximum's in `maxima`, −1 where
  // either trajectory reached no end (both are then −1).
  std::vector<std::int32_t> min, max;
  std::vector<SeedPeriods> periods;  // in grid order
  // Every rank's extrema, in the order they were found (their ids).
  std::vector<ExtremumRegistry::Added> minima, maxima;
  TraceCounts counts;
};

// Collective. `g` is let go of as soon as the last trajectory has ended, before the maxima are
// named: a caller that keeps no copy of it has it freed there.
SeedExtrema find_seed_extrema(const Communicator& comm, std::shared_ptr<const GradientField> g, const SlabDecomposition& slabs,
                              const ExtractionSettings& s);

}  // namespace de
