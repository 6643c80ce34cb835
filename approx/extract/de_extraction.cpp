#include "approx/extract/de_extraction.h"

#include "approx/extract/extremum_registry.h"
#include "approx/extract/known_end_cells.h"
#include "approx/extract/level_tracing.h"

#include "core/util/random.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>

namespace de {

namespace {

struct SeedResult {
  std::int32_t min = -1, max = -1;
  std::int16_t periods[3] = {0, 0, 0};  // max's image − min's image
};

struct Key {
  std::int32_t min, max;
  std::int16_t p0, p1, p2;
  bool operator<(const Key& o) const {
    if (min != o.min) return min < o.min;
    if (max != o.max) return max < o.max;
    if (p0 != o.p0) return p0 < o.p0;
    if (p1 != o.p1) return p1 < o.p1;
    return p2 < o.p2;
  }
};

Key key_of(const SeedResult& r) { return {r.min, r.max, r.periods[0], r.periods[1], r.periods[2]}; }
bool same_key(const Key& a, const Key& b) {
  return a.min == b.min && a.max == b.max && a.p0 == b.p0 && a.p1 == b.p1 && a.p2 == b.p2;
}

Vec3d physical(const GridShape& f, const Vec3d& p) { return {p.x * f.spacing.x, p.y * f.spacing.y, p.z * f.spacing.z}; }

}  // namespace

std::array<int, 3> periods_of(const GridShape& f, const Vec3d& end, const Vec3d& canonical) {
  if (!f.periodic) return {0, 0, 0};
  const Vec3d d = end - canonical;
  return {int(std::lround(d.x / f.dims[0])), int(std::lround(d.y / f.dims[1])), int(std::lround(d.z / f.dims[2]))};
}

std::uint64_t seed_key(const GridShape& f, int i, int j, int k) { return f.index(i, j, k) * kGoldenGamma + 1; }

int merge_alignment(const ExtractionSettings& s) { return 1 << (std::clamp(s.merge_levels, 1, 8) - 1); }

ExtractionResult extract_dissipation_elements(const ScalarField& f, const ExtractionSettings& s) {
  if (const std::string bad = check_field(f); !bad.empty()) throw std::invalid_argument("scalar field: " + bad);
  const GradientField g(f);
  return extract_dissipation_elements(Communicator::self(), g, SlabDecomposition(f, 1, merge_alignment(s)), s);
}

namespace {

// Phase 2, in seed order: end points to extrema (a few distance tests a seed), on the rank's
// own grid points, with the registry as the ranks before it left it. Merged trajectories copy
// their end, so runs of grid points share one: the registry would answer an end the same as
// the one before it (nothing was added in between but that answer).
std::vector<SeedResult> register_ends(const GridShape& f, const std::vector<GridPointEnds>& ends, ExtremumRegistry& registry) {
  std::vector<SeedResult> seeds(ends.size());
  struct Answer {
    Vec3f end;
    std::int32_t id = -1;
    Vec3d canonical;
  } last_min, last_max;
  auto find = [&](const Vec3f& end, bool is_max, Vec3d& canonical) {
    Answer& last = is_max ? last_max : last_min;
    if (last.id < 0 || !(last.end == end)) {
      last.end = end;
      last.id = registry.find_or_add(Vec3d(end), is_max, last.canonical);
    }
    canonical = last.canonical;
    return last.id;
  };
  for (std::size_t n = 0; n < ends.size(); ++n) {
    if (!ends[n].reached()) continue;
    const Vec3d down(ends[n].down), up(ends[n].up);
    Vec3d cmin, cmax;
    SeedResult& out = seeds[n];
    out.min = find(ends[n].down, false, cmin);
    out.max = find(ends[n].up, true, cmax);
    const auto kmin = periods_of(f, down, cmin), kmax = periods_of(f, up, cmax);
    for (int a = 0; a < 3; ++a) out.periods[a] = std::int16_t(kmax[a] - kmin[a]);
  }
  return seeds;
}

// The registry passes from rank to rank in seed order; the last rank's is everyone's.
std::vector<ExtremumRegistry::Added> register_in_rank_order(const Communicator& comm, const GridShape& f, double radius,
                                                            const std::vector<GridPointEnds>& ends,
                                                            std::vector<SeedResult>& seeds) {
  ExtremumRegistry registry(f, radius);
  const int rank = comm.rank(), last = comm.size() - 1;
  if (rank > 0) registry.add_all(values_of<ExtremumRegistry::Added>(comm.receive(rank - 1)));
  seeds = register_ends(f, ends, registry);
  const Bytes mine = bytes_of(registry.added());
  if (rank < last) comm.send(rank + 1, mine);
  return values_of<ExtremumRegistry::Added>(comm.broadcast(mine, last));
}

// φ at each extremum, from the rank that holds it.
void fill_values(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                 std::vector<Extremum>& extrema) {
  struct Value {
    std::uint64_t at;
    double value;
  };
  std::vector<Value> mine;
  for (std::size_t n = 0; n < extrema.size(); ++n)
    if (slabs.owner(plane_of(g.field(), extrema[n].position.z)) == comm.rank()) mine.push_back({n, g.value(extrema[n].position)});
  for (const Bytes& from : comm.all_gather(bytes_of(mine)))
    for (const Value& v : values_of<Value>(from)) extrema[std::size_t(v.at)].value = v.value;
}

// Grid points per DE key, over all ranks, in key order.
struct KeyCount {
  std::int32_t min, max;
  std::int16_t p0, p1, p2, unused;
  std::uint64_t count;
};

std::map<Key, std::uint64_t> count_keys(const Communicator& comm, const std::vector<SeedResult>& seeds) {
  // Grid points next to each other mostly share their DE: the last key's entry is kept, which
  // spares most of the map lookups.
  std::map<Key, std::uint64_t> counts;
  auto last_count = counts.end();
  for (const SeedResult& r : seeds) {
    if (r.min < 0) continue;
    const Key key = key_of(r);
    if (last_count == counts.end() || !same_key(last_count->first, key)) last_count = counts.try_emplace(key, 0).first;
    ++last_count->second;
  }
  if (comm.size() == 1) return counts;
  std::vector<KeyCount> mine;
  for (const auto& [k, c] : counts) mine.push_back({k.min, k.max, k.p0, k.p1, k.p2, 0, c});
  std::map<Key, std::uint64_t> all;
  for (const Bytes& from : comm.all_gather(bytes_of(mine)))
    for (const KeyCount& k : values_of<KeyCount>(from)) all[Key{k.min, k.max, k.p0, k.p1, k.p2}] += k.count;
  return all;
}

}  // namespace

ExtractionResult extract_dissipation_elements(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                                              const ExtractionSettings& s) {
  const GridShape& f = g.field();
  if (slabs.ranks() != comm.size()) throw std::invalid_argument("extraction: the slabs are not one per rank");
  if (comm.size() > 1 && !(s.trajectory.step > 0 && s.trajectory.step <= 0.5))
    throw std::invalid_argument("extraction: a distributed run needs RK4 steps of at most half a cell (the ghost planes)");
  ExtractionResult result;
  TraceCounts counts;
  std::vector<GridPointEnds> ends = trace_all_grid_points(comm, g, slabs, s, counts);
  result.merged = counts.merged;
  result.steps = counts.steps;
  result.handoffs = counts.handoffs;
  result.most_handoffs = counts.most_hops;
  result.exchange_rounds = counts.rounds;
  result.bytes_sent = counts.bytes_sent;

  std::vector<SeedResult> seeds;
  const auto added = register_in_rank_order(comm, f, s.merge_radius, ends, seeds);
  ends = {};
  ExtremumRegistry registry(f, s.merge_radius);
  registry.add_all(added);
  std::vector<std::int32_t> renumber;
  result.extrema = registry.take(renumber);
  fill_values(comm, g, slabs, result.extrema);
  result.trajectories = 2 * f.size();
  for (SeedResult& r : seeds) {
    if (r.min < 0) continue;
    r.min = renumber[std::size_t(r.min)];
    r.max = renumber[std::size_t(r.max)];
  }

  // DEs: one per (min, max, periods) key, numbered in key order (independent of scheduling).
  const std::map<Key, std::uint64_t> counts_by_key = count_keys(comm, seeds);
  std::map<Key, std::int32_t> position;
  std::vector<DissipationElement> all;
  all.reserve(counts_by_key.size());
  for (const auto& [key, count] : counts_by_key) {
    DissipationElement e;
    e.id = all.size();
    e.min_extremum = key.min;
    e.max_extremum = key.max;
    e.periods = {key.p0, key.p1, key.p2};
    const Extremum& lo = result.extrema[key.min];
    const Extremum& hi = result.extrema[key.max];
    const Vec3d hi_unwrapped =
        hi.position + Vec3d{double(key.p0) * f.dims[0], double(key.p1) * f.dims[1], double(key.p2) * f.dims[2]};
    e.min_position = physical(f, lo.position);
    e.max_position = physical(f, hi_unwrapped);
    e.phi_min = lo.value;
    e.phi_max = hi.value;
    e.linear_length = length(e.max_position - e.min_position);
    e.grid_points = count;
    position[key] = std::int32_t(all.size());
    all.push_back(e);
  }
  // The crossing filter, then labels pointing at the kept elements.
  std::vector<std::int32_t> kept_at(all.size(), -1);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const DissipationElement& e = all[i];
    if (s.crossing && !(e.phi_min < *s.crossing && *s.crossing < e.phi_max)) continue;
    kept_at[i] = std::int32_t(result.elements.size());
    result.elements.push_back(e);
  }
  result.labels.assign(seeds.size(), -1);
  result.labels_first = f.plane_size() * std::size_t(slabs.owned(comm.rank()).first);
  auto last_position = position.end();
  for (std::size_t n = 0; n < seeds.size(); ++n) {
    const SeedResult& r = seeds[n];
    if (r.min < 0) {
      ++result.unassigned;
      continue;
    }
    const Key key = key_of(r);
    if (last_position == position.end() || !same_key(last_position->first, key)) last_position = position.find(key);
    result.labels[n] = kept_at[std::size_t(last_position->second)];
  }
  result.unassigned = comm.sum(result.unassigned);
  return result;
}

}  // namespace de
