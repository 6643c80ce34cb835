// Phase 1 of DE extraction: where every grid point's trajectory in one direction ends, level by
// level, coarse to fine (ExtractionSettings::merge_levels, known_end_cells.h). Each level reads only
// the ends of the levels before it, which are complete, so the ends depend neither on threads
// nor on ranks.
//
// Over several ranks (slab_decomposition.h) each rank starts the trajectories of its own grid
// points, and they are walked across the ranks (trajectory_handoff.h). Between levels, each
// rank sends its first plane of ends to the rank below, whose cells of the coarser lattice
// have their upper corners there.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "approx/comm/communicator.h"
#include "approx/extract/de_extraction.h"
#include "approx/extract/known_end_cells.h"

namespace de {

struct TraceCounts {
  std::uint64_t merged = 0;      // trajectories that stopped early, taking a known end
  std::uint64_t steps = 0;       // RK4 steps, accepted or not
  std::uint64_t handoffs = 0;    // trajectories handed from one rank to another
  std::uint64_t most_hops = 0;   // the most hand-offs of one trajectory
  std::uint64_t rounds = 0;      // exchanges, all levels
  std::uint64_t bytes_sent = 0;  // by this rank (the others' counts are theirs)
};

// The ends in `direction` (−1 down, +1 up) of the rank's own grid points (x fastest, from the
// first of its planes). Collective. Adds to `counts`: all but bytes_sent are sums over all ranks.
// `progress` (may be empty) hears the share of them done, now and then.
std::vector<PointEnd> trace_all_grid_points(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                                            const ExtractionSettings& s, int direction, TraceCounts& counts,
                                            const std::function<void(double)>& progress);

}  // namespace de
