#include "approx/extract/de_extraction.h"

#include "approx/extract/extremum_registry.h"
#include "approx/extract/known_end_cells.h"
#include "approx/extract/seed_extrema.h"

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

// The DE key of an own grid point: its extrema's ids and the periods from the min's image to the max's.
bool key_of(const SeedExtrema& s, std::size_t n, Key& out) {
  if (s.min[n] < 0) return false;
  const ExtremumImage &lo = s.min_images[std::size_t(s.min[n])], &hi = s.max_images[std::size_t(s.max[n])];
  out = {lo.id, hi.id, std::int16_t(hi.periods[0] - lo.periods[0]), std::int16_t(hi.periods[1] - lo.periods[1]),
         std::int16_t(hi.periods[2] - lo.periods[2])};
  return true;
}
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

std::uint64_t seed_key(const GridShape& f, int i, int j, int k, int direction) {
  const std::uint64_t key = f.index(i, j, k) * kGoldenGamma + 1;
  return direction > 0 ? key ^ 0xA5A5A5A5ull : key;
}

int merge_alignment(const ExtractionSettings& s) { return 1 << (std::clamp(s.merge_levels, 1, 8) - 1); }

ExtractionResult extract_dissipation_elements(const ScalarField& f, const ExtractionSettings& s) {
  if (const std::string bad = check_field(f); !bad.empty()) throw std::invalid_argument("scalar field: " + bad);
  const GradientField g(f);
  return extract_dissipation_elements(Communicator::self(), g, SlabDecomposition(f, 1, merge_alignment(s)), s);
}

namespace {

// φ at each extremum, from the rank that holds it.
void fill_values(const Communicator& comm, const FieldBlock& phi, const SlabDecomposition& slabs,
                 std::vector<Extremum>& extrema) {
  struct Value {
    std::uint64_t at;
    double value;
  };
  std::vector<Value> mine;
  for (std::size_t n = 0; n < extrema.size(); ++n)
    if (slabs.owner(plane_of(phi.shape, extrema[n].position.z)) == comm.rank())
      mine.push_back({n, interpolate_phi(phi, extrema[n].position)});
  for (const Bytes& from : comm.all_gather(bytes_of(mine)))
    for (const Value& v : values_of<Value>(from)) extrema[std::size_t(v.at)].value = v.value;
}

// Grid points per DE key, over all ranks, in key order.
struct KeyCount {
  std::int32_t min, max;
  std::int16_t p0, p1, p2, unused;
  std::uint64_t count;
};

std::map<Key, std::uint64_t> count_keys(const Communicator& comm, const SeedExtrema& seeds) {
  // Grid points next to each other mostly share their DE: the last key's entry is kept, which
  // spares most of the map lookups.
  std::map<Key, std::uint64_t> counts;
  auto last_count = counts.end();
  Key key;
  for (std::size_t n = 0; n < seeds.min.size(); ++n) {
    if (!key_of(seeds, n, key)) continue;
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
  // The caller keeps g: a pointer that owns nothing.
  return label_elements(comm, g.phi(), slabs, s,
                        find_seed_extrema(comm, std::shared_ptr<const GradientField>(std::shared_ptr<void>(), &g), slabs, s));
}

ExtractionResult label_elements(const Communicator& comm, const FieldBlock& phi, const SlabDecomposition& slabs,
                                const ExtractionSettings& s, SeedExtrema&& seeds_in) {
  const SeedExtrema seeds = std::move(seeds_in);  // freed on return
  const GridShape& f = phi.shape;
  ExtractionResult result;
  result.merged = seeds.counts.merged;
  result.steps = seeds.counts.steps;
  result.handoffs = seeds.counts.handoffs;
  result.most_handoffs = seeds.counts.most_hops;
  result.exchange_rounds = seeds.counts.rounds;
  result.bytes_sent = seeds.counts.bytes_sent;

  // Minima, then maxima: their ids in one registry.
  ExtremumRegistry registry(f, s.merge_radius);
  registry.add_all(seeds.minima);
  registry.add_all(seeds.maxima);
  const auto first_max = std::int32_t(seeds.minima.size());
  std::vector<std::int32_t> renumber;
  result.extrema = registry.take(renumber);
  fill_values(comm, phi, slabs, result.extrema);
  result.trajectories = 2 * f.size();
  auto extremum_of = [&](const Key& k) {
    return Key{renumber[std::size_t(k.min)], renumber[std::size_t(first_max + k.max)], k.p0, k.p1, k.p2};
  };

  // DEs: one per (min, max, periods) key, numbered in key order (independent of scheduling).
  // The keys are counted by registry ids, the same on every rank, and renumbered after.
  std::map<Key, std::uint64_t> counts_by_key;
  for (const auto& [ids, count] : count_keys(comm, seeds)) counts_by_key[extremum_of(ids)] = count;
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
  result.labels.assign(seeds.min.size(), -1);
  result.labels_first = f.plane_size() * std::size_t(slabs.owned(comm.rank()).first);
  auto last_position = position.end();
  Key ids, last_ids{-1, -1, 0, 0, 0};
  for (std::size_t n = 0; n < seeds.min.size(); ++n) {
    if (!key_of(seeds, n, ids)) {
      ++result.unassigned;
      continue;
    }
    if (last_position == position.end() || !same_key(last_ids, ids)) {
      last_ids = ids;
      last_position = position.find(extremum_of(ids));
    }
    result.labels[n] = kept_at[std::size_t(last_position->second)];
  }
  result.unassigned = comm.sum(result.unassigned);
  return result;
}

}  // namespace de
