#include "approx/extract/level_tracing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <mutex>

namespace de {

namespace {

// A trajectory under way, and the grid point it started from.
struct Traveller {
  TrajectoryState state;
  std::uint64_t seed = 0;  // grid index
  std::uint32_t hops = 0;  // hand-offs so far
};

// A trajectory's end, on its way back to the rank of its seed.
struct Arrival {
  std::uint64_t seed = 0;
  Vec3f position;
  std::int8_t direction = 1;
  bool reached = false;
};

// One message: how many travellers, the travellers, then the arrivals.
Bytes pack(const std::vector<Traveller>& travellers, const std::vector<Arrival>& arrivals) {
  const Bytes t = bytes_of(travellers), a = bytes_of(arrivals);
  const std::uint64_t n = travellers.size();
  Bytes out(sizeof n + t.size() + a.size());
  std::memcpy(out.data(), &n, sizeof n);
  std::copy(t.begin(), t.end(), out.begin() + sizeof n);
  std::copy(a.begin(), a.end(), out.begin() + std::ptrdiff_t(sizeof n + t.size()));
  return out;
}

void unpack(const Bytes& message, std::vector<Traveller>& travellers, std::vector<Arrival>& arrivals) {
  std::uint64_t n = 0;
  if (message.size() < sizeof n) throw std::logic_error("level tracing: a message without its header");
  std::memcpy(&n, message.data(), sizeof n);
  const std::size_t t_bytes = std::size_t(n) * sizeof(Traveller);
  if (message.size() < sizeof n + t_bytes) throw std::logic_error("level tracing: a message shorter than its travellers");
  const auto t = values_of<Traveller>(Bytes(message.begin() + sizeof n, message.begin() + std::ptrdiff_t(sizeof n + t_bytes)));
  const auto a = values_of<Arrival>(Bytes(message.begin() + std::ptrdiff_t(sizeof n + t_bytes), message.end()));
  travellers.insert(travellers.end(), t.begin(), t.end());
  arrivals.insert(arrivals.end(), a.begin(), a.end());
}

// The rank's part of tracing one level.
class LevelTracer {
 public:
  LevelTracer(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs, const ExtractionSettings& s,
              std::vector<GridPointEnds>& ends, TraceCounts& counts)
      : comm_(comm), g_(g), f_(g.field()), slabs_(slabs), s_(s), own_(slabs.owned(comm.rank())), ends_(ends), counts_(counts) {}

  // Both trajectories of every own grid point on the lattice with the given stride. With
  // `known` (a finer level) only the points not on the coarser lattice, done before, and their
  // trajectories stop where the ends of the coarser lattice's cells are known; without (the
  // coarsest level) all of them, traced in full.
  void trace(int stride, const KnownEnds* known_down, const KnownEnds* known_up, std::atomic<std::uint64_t>& done,
             std::uint64_t total) {
    known_down_ = known_down;
    known_up_ = known_up;
    std::vector<Traveller> travellers = starts(stride, known_down != nullptr);
    for (;;) {
      step_all(travellers, done, total);
      std::vector<Bytes> out(std::size_t(comm_.size()));
      for (int r = 0; r < comm_.size(); ++r) {
        out[std::size_t(r)] = pack(leaving_[std::size_t(r)], returning_[std::size_t(r)]);
        if (r != comm_.rank()) counts_.bytes_sent += out[std::size_t(r)].size();
        counts_.handoffs += leaving_[std::size_t(r)].size();
      }
      travellers.clear();
      std::vector<Arrival> arrivals;
      for (const Bytes& message : comm_.exchange(out)) unpack(message, travellers, arrivals);
      for (const Arrival& a : arrivals) arrive(a);
      ++counts_.rounds;
      if (comm_.sum(travellers.size()) == 0) return;
    }
  }

 private:
  std::vector<Traveller> starts(int stride, bool skip_coarser) const {
    std::vector<Traveller> out;
    const int first = (own_.first + stride - 1) / stride * stride;
    for (int k = first; k < own_.end; k += stride)
      for (int j = 0; j < f_.dims[1]; j += stride)
        for (int i = 0; i < f_.dims[0]; i += stride) {
          if (skip_coarser && (i | j | k) % (2 * stride) == 0) continue;
          const Vec3d start{double(i), double(j), double(k)};
          const std::uint64_t seed = f_.index(i, j, k), key = seed_key(f_, i, j, k);
          out.push_back({start_trajectory(f_, start, -1, s_.trajectory, key), seed, 0});
          out.push_back({start_trajectory(f_, start, +1, s_.trajectory, key ^ 0xA5A5A5A5ull), seed, 0});
        }
    return out;
  }

  // Every traveller stepped until it ends or leaves; then sorted into what leaves for which
  // rank and what ended for which seed's rank (its own are written in place).
  void step_all(std::vector<Traveller>& travellers, std::atomic<std::uint64_t>& done, std::uint64_t total) {
    std::vector<TrajectoryEnd> ends(travellers.size());
    std::vector<std::uint8_t> ended(travellers.size(), 0);
    std::mutex progress_lock;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, travellers.size(), 128), [&](const tbb::blocked_range<std::size_t>& r) {
      std::uint64_t finished = 0;
      for (std::size_t n = r.begin(); n != r.end(); ++n) {
        Traveller& t = travellers[n];
        const KnownEnds* known = t.state.direction > 0 ? known_up_ : known_down_;
        ended[n] = continue_trajectory(g_, s_.trajectory, known, own_, t.state, ends[n]);
        finished += ended[n];
      }
      const std::uint64_t now = done += finished;
      if (s_.progress && comm_.rank() == 0 && progress_lock.try_lock()) {
        s_.progress(std::min(1.0, double(now) / double(total)));
        progress_lock.unlock();
      }
    });
    leaving_.assign(std::size_t(comm_.size()), {});
    returning_.assign(std::size_t(comm_.size()), {});
    for (std::size_t n = 0; n < travellers.size(); ++n) {
      Traveller& t = travellers[n];
      if (!ended[n]) {
        ++t.hops;
        counts_.most_hops = std::max<std::uint64_t>(counts_.most_hops, t.hops);
        leaving_[std::size_t(slabs_.owner(plane_of(f_, t.state.p.z)))].push_back(t);
        continue;
      }
      counts_.steps += std::uint64_t(ends[n].steps);
      counts_.merged += ends[n].merged;
      const Arrival a{t.seed, Vec3f(ends[n].position), t.state.direction, ends[n].reached};
      const int home = slabs_.owner(int(t.seed / f_.plane_size()));
      if (home == comm_.rank()) arrive(a);
      else returning_[std::size_t(home)].push_back(a);
    }
  }

  void arrive(const Arrival& a) {
    GridPointEnds& e = ends_[std::size_t(a.seed) - f_.plane_size() * std::size_t(own_.first)];
    if (a.direction > 0) {
      e.up = a.position;
      e.up_reached = a.reached;
    } else {
      e.down = a.position;
      e.down_reached = a.reached;
    }
  }

  const Communicator& comm_;
  const GradientField& g_;
  const GridShape& f_;
  const SlabDecomposition& slabs_;
  const ExtractionSettings& s_;
  const OwnedPlanes own_;
  std::vector<GridPointEnds>& ends_;
  TraceCounts& counts_;
  const KnownEnds *known_down_ = nullptr, *known_up_ = nullptr;
  std::vector<std::vector<Traveller>> leaving_;
  std::vector<std::vector<Arrival>> returning_;
};

// The ghost plane of ends a rank's cells of the coarser lattice reach into: its upper
// neighbour's first plane, or on a periodic grid rank 0's plane 0 for the last rank. Each rank
// sends its first plane down (rank 0 to the last rank on a periodic grid).
std::vector<GridPointEnds> ghost_plane(const Communicator& comm, const SlabDecomposition& slabs,
                                       const std::vector<GridPointEnds>& ends) {
  const GridShape& f = slabs.shape();
  const int rank = comm.rank(), ranks = comm.size();
  std::vector<Bytes> out(static_cast<std::size_t>(ranks));
  const int below = rank > 0 ? rank - 1 : f.periodic ? ranks - 1 : -1;
  if (below >= 0)
    out[std::size_t(below)] = bytes_of(std::vector<GridPointEnds>(ends.begin(), ends.begin() + std::ptrdiff_t(f.plane_size())));
  const int above = rank + 1 < ranks ? rank + 1 : f.periodic ? 0 : -1;
  std::vector<Bytes> in = comm.exchange(out);
  if (above < 0) return {};
  return values_of<GridPointEnds>(in[std::size_t(above)]);
}

}  // namespace

std::vector<GridPointEnds> trace_all_grid_points(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                                                 const ExtractionSettings& s, TraceCounts& counts) {
  const GridShape& f = g.field();
  const OwnedPlanes own = slabs.owned(comm.rank());
  const int planes = own.end - own.first;
  std::vector<GridPointEnds> ends(f.plane_size() * std::size_t(planes));
  const int levels = std::clamp(s.merge_levels, 1, 8);
  // Corner ends of one extremum agree to ~1e-9 cells after Newton refinement, and to float
  // rounding after storage; unrefined ends (on a non-periodic face) less well. Half the merge
  // radius keeps a cell's corners within what the registry would call one extremum.
  const double tolerance = 0.5 * s.merge_radius;
  std::atomic<std::uint64_t> done{0};
  const std::uint64_t total = 2 * ends.size();
  LevelTracer tracer(comm, g, slabs, s, ends, counts);
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    for (int level = levels - 1; level >= 0; --level) {
      const int stride = 1 << level;
      if (level == levels - 1) {
        tracer.trace(stride, nullptr, nullptr, done, total);
        continue;
      }
      const std::vector<GridPointEnds> ghost = ghost_plane(comm, slabs, ends);
      const int ghost_at = own.end < f.dims[2] ? own.end : 0;
      const EndsView view{f, ends, own.first, planes, ghost.empty() ? nullptr : &ghost, ghost_at};
      const KnownEndCells down(view, 2 * stride, -1, tolerance, own), up(view, 2 * stride, +1, tolerance, own);
      tracer.trace(stride, &down, &up, done, total);
    }
  });
  // try_lock may skip the last chunk's report; the bar must still end at 100%.
  if (s.progress && comm.rank() == 0) s.progress(1.0);
  counts.merged = comm.sum(counts.merged);
  counts.steps = comm.sum(counts.steps);
  counts.handoffs = comm.sum(counts.handoffs);
  counts.most_hops = std::uint64_t(comm.max(double(counts.most_hops)));
  return ends;
}

}  // namespace de
