#include "approx/extract/level_tracing.h"

#include <tbb/task_arena.h>

#include <algorithm>

#include "approx/extract/trajectory_handoff.h"

namespace de {

namespace {

// The trajectory in one direction of every own grid point on the lattice with the given stride
// (HandoffRounds takes them as it has room). With `known` (a finer level) only the points not on
// the coarser lattice, done before, and their trajectories stop where the ends of the coarser
// lattice's cells are known; without (the coarsest level) all of them, in full.
class LevelStarts {
 public:
  LevelStarts(const GridShape& f, const OwnedPlanes& own, const TrajectorySettings& s, int direction, int stride,
              bool skip_coarser)
      : f_(f), s_(s), direction_(direction), stride_(stride), skip_(skip_coarser), end_(own.end),
        k_((own.first + stride - 1) / stride * stride) {}

  bool operator()(Walker& w) {
    for (; k_ < end_; k_ += stride_, j_ = 0)
      for (; j_ < f_.dims[1]; j_ += stride_, i_ = 0)
        for (; i_ < f_.dims[0]; i_ += stride_) {
          if (skip_ && (i_ | j_ | k_) % (2 * stride_) == 0) continue;
          const Vec3d start{double(i_), double(j_), double(k_)};
          const std::uint64_t seed = f_.index(i_, j_, k_);
          w = {start_trajectory(f_, start, direction_, s_, seed_key(f_, i_, j_, k_, direction_)), seed, 0, 0};
          i_ += stride_;
          return true;
        }
    return false;
  }

 private:
  const GridShape& f_;
  const TrajectorySettings& s_;
  int direction_, stride_;
  bool skip_;
  int end_, k_, j_ = 0, i_ = 0;
};

// The ghost plane of ends a rank's cells of the coarser lattice reach into: its upper
// neighbour's first plane, or on a periodic grid rank 0's plane 0 for the last rank. Each rank
// sends its first plane down (rank 0 to the last rank on a periodic grid).
std::vector<PointEnd> ghost_plane(const Communicator& comm, const SlabDecomposition& slabs, const std::vector<PointEnd>& ends) {
  const GridShape& f = slabs.shape();
  const int rank = comm.rank(), ranks = comm.size();
  std::vector<Bytes> out(static_cast<std::size_t>(ranks));
  const int below = rank > 0 ? rank - 1 : f.periodic ? ranks - 1 : -1;
  if (below >= 0)
    out[std::size_t(below)] = bytes_of(std::vector<PointEnd>(ends.begin(), ends.begin() + std::ptrdiff_t(f.plane_size())));
  const int above = rank + 1 < ranks ? rank + 1 : f.periodic ? 0 : -1;
  std::vector<Bytes> in = comm.exchange(out);
  if (above < 0) return {};
  return values_of<PointEnd>(in[std::size_t(above)]);
}

}  // namespace

std::vector<PointEnd> trace_all_grid_points(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                                            const ExtractionSettings& s, int direction, TraceCounts& counts,
                                            const std::function<void(double)>& progress) {
  const GridShape& f = g.field();
  const OwnedPlanes own = slabs.owned(comm.rank());
  const int planes = own.end - own.first;
  std::vector<PointEnd> ends(f.plane_size() * std::size_t(planes));
  const int levels = std::clamp(s.merge_levels, 1, 8);
  // Corner ends of one extremum agree to ~1e-9 cells after Newton refinement, and to float
  // rounding after storage; unrefined ends (on a non-periodic face) less well. Half the merge
  // radius keeps a cell's corners within what the registry would call one extremum.
  const double tolerance = 0.5 * s.merge_radius;
  const std::uint64_t total = ends.size();
  std::uint64_t before = 0;  // trajectories ended here in the levels done
  std::function<void(std::uint64_t)> stepped;
  if (progress) stepped = [&](std::uint64_t now) { progress(std::min(1.0, double(before + now) / double(total))); };
  const std::size_t first_index = f.plane_size() * std::size_t(own.first);
  auto ended = [&](const WalkEnd& w, std::vector<Vec3d>&&) {
    if (w.end.reached) ends[std::size_t(w.seed) - first_index].at = Vec3f(w.end.position);
  };
  HandoffRounds rounds(comm, g, slabs, s.trajectory, false, 0.3, s.max_walkers);
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    for (int level = levels - 1; level >= 0; --level) {
      const int stride = 1 << level;
      LevelStarts starts(f, own, s.trajectory, direction, stride, level != levels - 1);
      const std::uint64_t before_level = rounds.counts().ended;
      if (level == levels - 1) {
        rounds.walk(starts, nullptr, nullptr, ended, stepped);
      } else {
        const std::vector<PointEnd> ghost = ghost_plane(comm, slabs, ends);
        const int ghost_at = own.end < f.dims[2] ? own.end : 0;
        const EndsView view{f, ends, own.first, planes, ghost.empty() ? nullptr : &ghost, ghost_at};
        const KnownEndCells known(view, 2 * stride, tolerance, own);
        rounds.walk(starts, direction < 0 ? &known : nullptr, direction > 0 ? &known : nullptr, ended, stepped);
      }
      before += rounds.counts().ended - before_level;
    }
  });
  const HandoffCounts& c = rounds.counts();
  counts.merged += comm.sum(c.merged);
  counts.steps += comm.sum(c.steps);
  counts.handoffs += comm.sum(c.handoffs);
  counts.most_hops = std::max(counts.most_hops, std::uint64_t(comm.max(double(c.most_hops))));
  counts.rounds += c.rounds;
  counts.bytes_sent += c.bytes_sent;
  return ends;
}

}  // namespace de
