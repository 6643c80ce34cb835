// Trajectories walked across the ranks of a distributed extraction (slab_decomposition.h):
// each rank steps every trajectory standing on its own planes; one that steps off is handed,
// with its whole state (TrajectoryState) and the path it keeps, to the rank owning where it
// went; its end, with the path, goes back to the rank of its seed. This happens in rounds:
// every rank steps what it holds until each trajectory has ended or left, then all ranks trade
// what left and what ended in one exchange, until nothing is under way anywhere. A trajectory
// ends where it would in one process, after however many hops.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "approx/comm/communicator.h"
#include "approx/extract/gradient_trajectory.h"
#include "approx/extract/slab_decomposition.h"

namespace de {

// A trajectory to walk, and whom its end is for.
struct Walker {
  TrajectoryState state;
  std::uint64_t seed = 0;  // grid index: the end goes to the rank owning it
  std::uint32_t tag = 0;   // the seed rank's own reference (which of its trajectories)
  std::uint32_t hops = 0;  // hand-offs so far
};

struct WalkEnd {
  std::uint64_t seed = 0;
  std::uint32_t tag = 0;
  std::int8_t direction = 1;
  TrajectoryEnd end;
};

struct HandoffCounts {
  std::uint64_t handoffs = 0;           // trajectories handed from one rank to another (this rank's)
  std::uint64_t most_hops = 0;          // the most hand-offs of one trajectory ended here
  std::uint64_t rounds = 0;             // exchanges
  std::uint64_t bytes_sent = 0;         // by this rank
  std::uint64_t ended = 0;              // trajectories that ended on this rank
  std::uint64_t steps = 0, merged = 0;  // of those
};

class HandoffRounds {
 public:
  // With `paths`, every trajectory keeps its path (follow_gradient's, points `spacing` apart).
  HandoffRounds(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs, const TrajectorySettings& s,
                bool paths = false, double spacing = 0.3, std::size_t max_walkers = kMaxWalkers);

  // Walks the walkers started on this rank, and those handed to it, to their ends; on the seed's
  // rank, on this thread, `ended` gets each end and its path (empty without paths). `known`
  // (per direction, may be null) stops trajectories early (known_end_cells.h). `stepped` is
  // told, now and then from one thread, how many trajectories ended here so far. Collective.
  // The walkers come from `next` (false when there are no more), at most max_walkers under way
  // on a rank at a time: memory holds that many, however large the grid.
  using Ended = std::function<void(const WalkEnd&, std::vector<Vec3d>&& path)>;
  using Starts = std::function<bool(Walker&)>;
  void walk(const Starts& next, const KnownEnds* known_down, const KnownEnds* known_up, const Ended& ended,
            const std::function<void(std::uint64_t)>& stepped = {});
  void walk(std::vector<Walker> walkers, const KnownEnds* known_down, const KnownEnds* known_up, const Ended& ended,
            const std::function<void(std::uint64_t)>& stepped = {});

  static constexpr std::size_t kMaxWalkers = std::size_t(1) << 16;  // ~9 MB of them, with their ends

  const HandoffCounts& counts() const { return counts_; }

 private:
  const Communicator& comm_;
  const GradientField& g_;
  const SlabDecomposition& slabs_;
  const TrajectorySettings& s_;
  bool paths_;
  double spacing_;
  std::size_t max_walkers_;
  HandoffCounts counts_;
};

}  // namespace de
