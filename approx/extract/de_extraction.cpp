#include "approx/extract/de_extraction.h"

#include "approx/extract/extremum_registry.h"
#include "approx/extract/known_end_cells.h"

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

// Whole periods between an unwrapped end point and the extremum's folded position.
std::array<int, 3> periods_of(const ScalarField& f, const Vec3d& end, const Vec3d& canonical) {
  if (!f.periodic) return {0, 0, 0};
  const Vec3d d = end - canonical;
  return {int(std::lround(d.x / f.dims[0])), int(std::lround(d.y / f.dims[1])), int(std::lround(d.z / f.dims[2]))};
}

// What the parallel loops of all levels count.
struct TraceCounts {
  std::atomic<std::uint64_t> done{0}, merged{0}, steps{0};
};

// Both trajectories of every grid point on the lattice with the given stride, in parallel. With
// `known` (a finer level) only the points not on the coarser lattice, done before, and their
// trajectories stop where the ends of the coarser lattice's cells are known; without (the
// coarsest level) all of them, traced in full.
void trace_level(const GradientField& g, const ExtractionSettings& s, int stride, const KnownEnds* known_down,
                 const KnownEnds* known_up, std::vector<GridPointEnds>& ends, TraceCounts& counts) {
  const ScalarField& f = g.field();
  const int m[3] = {(f.dims[0] - 1) / stride + 1, (f.dims[1] - 1) / stride + 1, (f.dims[2] - 1) / stride + 1};
  const std::size_t points = std::size_t(m[0]) * m[1] * m[2];
  const bool skip_coarser = known_down != nullptr;
  std::mutex progress_lock;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, points, 256), [&](const tbb::blocked_range<std::size_t>& r) {
    std::uint64_t traced = 0, stopped = 0, taken = 0;
    for (std::size_t n = r.begin(); n != r.end(); ++n) {
      const int i = stride * int(n % m[0]), j = stride * int((n / m[0]) % m[1]), k = stride * int(n / (std::size_t(m[0]) * m[1]));
      if (skip_coarser && (i | j | k) % (2 * stride) == 0) continue;
      const Vec3d start{double(i), double(j), double(k)};
      const std::uint64_t key = seed_key(f, i, j, k);
      const TrajectoryEnd down = known_down ? follow_gradient(g, start, -1, s.trajectory, key, *known_down)
                                            : follow_gradient(g, start, -1, s.trajectory, key);
      const TrajectoryEnd up = known_up ? follow_gradient(g, start, +1, s.trajectory, key ^ 0xA5A5A5A5ull, *known_up)
                                        : follow_gradient(g, start, +1, s.trajectory, key ^ 0xA5A5A5A5ull);
      ends[f.index(i, j, k)] = {Vec3f(down.position), Vec3f(up.position), down.reached, up.reached};
      ++traced;
      stopped += down.merged + up.merged;
      taken += std::uint64_t(down.steps) + std::uint64_t(up.steps);
    }
    counts.merged += stopped;
    counts.steps += taken;
    const std::uint64_t now = counts.done += traced;
    if (s.progress && progress_lock.try_lock()) {
      s.progress(double(now) / double(f.size()));
      progress_lock.unlock();
    }
  });
}

// Phase 1: where every grid point's two trajectories end. Level by level, coarse to fine (see
// ExtractionSettings::merge_levels): each level only reads the ends of the levels before it,
// which are complete, so the ends do not depend on the threads. The merged trajectories and
// the steps taken go into `result`.
std::vector<GridPointEnds> trace_all_grid_points(const GradientField& g, const ExtractionSettings& s, ExtractionResult& result) {
  const ScalarField& f = g.field();
  std::vector<GridPointEnds> ends(f.size());
  TraceCounts counts;
  const int levels = std::clamp(s.merge_levels, 1, 8);
  // Corner ends of one extremum agree to ~1e-9 cells after Newton refinement, and to float
  // rounding after storage; unrefined ends (on a non-periodic face) less well. Half the merge
  // radius keeps a cell's corners within what the registry would call one extremum.
  const double tolerance = 0.5 * s.merge_radius;
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    for (int level = levels - 1; level >= 0; --level) {
      const int stride = 1 << level;
      if (level == levels - 1) {
        trace_level(g, s, stride, nullptr, nullptr, ends, counts);
        continue;
      }
      const KnownEndCells down(f, ends, 2 * stride, -1, tolerance), up(f, ends, 2 * stride, +1, tolerance);
      trace_level(g, s, stride, &down, &up, ends, counts);
    }
  });
  // try_lock may skip the last chunk's report; the bar must still end at 100%.
  if (s.progress) s.progress(1.0);
  result.merged = counts.merged;
  result.steps = counts.steps;
  return ends;
}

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

Vec3d physical(const ScalarField& f, const Vec3d& p) { return {p.x * f.spacing.x, p.y * f.spacing.y, p.z * f.spacing.z}; }

}  // namespace

std::uint64_t seed_key(const ScalarField& f, int i, int j, int k) { return f.index(i, j, k) * kGoldenGamma + 1; }

ExtractionResult extract_dissipation_elements(const ScalarField& f, const ExtractionSettings& s) {
  if (const std::string bad = check_field(f); !bad.empty()) throw std::invalid_argument("scalar field: " + bad);
  const GradientField g(f);
  ExtremumRegistry registry(g, s.merge_radius);
  const std::uint64_t total = f.size();
  ExtractionResult result;
  std::vector<GridPointEnds> ends = trace_all_grid_points(g, s, result);

  // Phase 2, in seed order: end points to extrema (a few distance tests a seed). Merged
  // trajectories copy their end, so runs of grid points share one: the registry would answer
  // an end the same as the one before it (nothing was added in between but that answer).
  std::vector<SeedResult> seeds(f.size());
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
  for (std::size_t n = 0; n < f.size(); ++n) {
    if (!ends[n].reached()) continue;
    const Vec3d down(ends[n].down), up(ends[n].up);
    Vec3d cmin, cmax;
    SeedResult& out = seeds[n];
    out.min = find(ends[n].down, false, cmin);
    out.max = find(ends[n].up, true, cmax);
    const auto kmin = periods_of(f, down, cmin), kmax = periods_of(f, up, cmax);
    for (int a = 0; a < 3; ++a) out.periods[a] = std::int16_t(kmax[a] - kmin[a]);
  }
  ends = {};

  std::vector<std::int32_t> renumber;
  result.extrema = registry.take(renumber);
  result.trajectories = 2 * total;
  for (SeedResult& r : seeds) {
    if (r.min < 0) continue;
    r.min = renumber[std::size_t(r.min)];
    r.max = renumber[std::size_t(r.max)];
  }

  // DEs: one per (min, max, periods) key, numbered in key order (independent of scheduling).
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
  std::map<Key, std::int32_t> position;
  std::vector<DissipationElement> all;
  all.reserve(counts.size());
  for (const auto& [key, count] : counts) {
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
  result.labels.assign(f.size(), -1);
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
  return result;
}

std::vector<TrajectoryPoint> trace_trajectory(const GradientField& g, const std::array<int, 3>& seed, const ExtractionResult& r,
                                              std::int32_t element, const TrajectorySettings& s, double spacing) {
  const ScalarField& f = g.field();
  const Vec3d start{double(seed[0]), double(seed[1]), double(seed[2])};
  const std::uint64_t key = seed_key(f, seed[0], seed[1], seed[2]);
  std::vector<Vec3d> down, up;
  const TrajectoryEnd a = follow_gradient(g, start, -1, s, key, &down, spacing);
  const TrajectoryEnd b = follow_gradient(g, start, +1, s, key ^ 0xA5A5A5A5ull, &up, spacing);
  if (!a.reached || !b.reached) return {};
  // Shift by whole periods so that the minimum lands on the element's (folded) minimum; the
  // maximum must then be the element's maximum in the element's frame.
  const DissipationElement& e = r.elements[std::size_t(element)];
  const Vec3d lo = r.extrema[std::size_t(e.min_extremum)].position;
  const auto k = periods_of(f, a.position, lo);
  const Vec3d shift{-double(k[0]) * f.dims[0], -double(k[1]) * f.dims[1], -double(k[2]) * f.dims[2]};
  const Vec3d hi = r.extrema[std::size_t(e.max_extremum)].position +
                   Vec3d{double(e.periods[0]) * f.dims[0], double(e.periods[1]) * f.dims[1], double(e.periods[2]) * f.dims[2]};
  if (length(a.position + shift - lo) > 0.2 || length(b.position + shift - hi) > 0.2) return {};
  // The polyline min → max, resampled every `spacing` cells of arc length (the steps are longer).
  std::vector<Vec3d> line(down.rbegin(), down.rend());
  line.insert(line.end(), up.begin() + 1, up.end());
  std::vector<TrajectoryPoint> out;
  Vec3d last;
  auto emit = [&](const Vec3d& p) {
    out.push_back({physical(f, p + shift), g.value(p)});
    last = p;
  };
  emit(line.front());
  double carried = 0;  // arc length since the last emitted point
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Vec3d a0 = line[i - 1], seg = line[i] - a0;
    const double len = length(seg);
    double at = spacing - carried;
    for (; at < len; at += spacing) emit(a0 + (at / len) * seg);
    carried = len - (at - spacing);
  }
  if (!(last == line.back())) emit(line.back());
  return out;
}

}  // namespace de
