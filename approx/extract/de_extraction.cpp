#include "approx/extract/de_extraction.h"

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
#include <unordered_map>

namespace de {

namespace {

// The extrema found so far: end points within merge_radius (cells, minimal image on a periodic
// grid) of a known extremum are that extremum. Which end points merge depends on the order they
// come in (a chain of points each within the radius of the next), so the registry is filled in
// seed order, after the parallel trajectories: the result does not depend on the threads.
class ExtremumRegistry {
 public:
  ExtremumRegistry(const GradientField& g, double radius) : g_(g), radius_(radius) {}

  // The extremum's id, and its folded position: that of the first end point that reached it.
  std::int32_t find_or_add(const Vec3d& end, bool is_max, Vec3d& canonical) {
    const Vec3d w = g_.fold(end);
    const int cx = int(std::floor(w.x)), cy = int(std::floor(w.y)), cz = int(std::floor(w.z));
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto it = cells_.find(key(cx + dx, cy + dy, cz + dz));
          if (it == cells_.end()) continue;
          for (std::int32_t id : it->second) {
            const Entry& x = list_[std::size_t(id)];
            if (x.is_max != is_max || distance(x.position, w) >= radius_) continue;
            canonical = x.position;
            return id;
          }
        }
    const auto id = std::int32_t(list_.size());
    list_.push_back({w, is_max});
    cells_[key(cx, cy, cz)].push_back(id);
    canonical = w;
    return id;
  }

  // The extrema in a canonical order (minima, then maxima, each by position), and for every id
  // handed out its place in that order.
  std::vector<Extremum> take(std::vector<std::int32_t>& renumber) const {
    std::vector<std::int32_t> order(list_.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::int32_t(i);
    std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
      const Entry &x = list_[std::size_t(a)], &y = list_[std::size_t(b)];
      if (x.is_max != y.is_max) return y.is_max;
      if (x.position.z != y.position.z) return x.position.z < y.position.z;
      if (x.position.y != y.position.y) return x.position.y < y.position.y;
      return x.position.x < y.position.x;
    });
    renumber.assign(list_.size(), -1);
    std::vector<Extremum> out;
    for (std::int32_t id : order) {
      renumber[std::size_t(id)] = std::int32_t(out.size());
      const Entry& x = list_[std::size_t(id)];
      out.push_back({x.position, g_.value(x.position), x.is_max});
    }
    return out;
  }

 private:
  std::int64_t key(int x, int y, int z) const {
    const auto& d = g_.field().dims;
    if (g_.field().periodic) {
      x = ((x % d[0]) + d[0]) % d[0];
      y = ((y % d[1]) + d[1]) % d[1];
      z = ((z % d[2]) + d[2]) % d[2];
    }
    return (std::int64_t(z + 1) * (d[1] + 2) + (y + 1)) * (d[0] + 2) + (x + 1);
  }
  double distance(const Vec3d& a, const Vec3d& b) const {
    Vec3d d = a - b;
    if (g_.field().periodic) {
      const auto& n = g_.field().dims;
      d.x -= n[0] * std::round(d.x / n[0]);
      d.y -= n[1] * std::round(d.y / n[1]);
      d.z -= n[2] * std::round(d.z / n[2]);
    }
    return length(d);
  }

  const GradientField& g_;
  double radius_;
  struct Entry {
    Vec3d position;
    bool is_max;
  };
  std::unordered_map<std::int64_t, std::vector<std::int32_t>> cells_;
  std::vector<Entry> list_;
};

// Whole periods between an unwrapped end point and the extremum's folded position.
std::array<int, 3> periods_of(const ScalarField& f, const Vec3d& end, const Vec3d& canonical) {
  if (!f.periodic) return {0, 0, 0};
  const Vec3d d = end - canonical;
  return {int(std::lround(d.x / f.dims[0])), int(std::lround(d.y / f.dims[1])), int(std::lround(d.z / f.dims[2]))};
}

// Where a seed's two trajectories ended (unwrapped), from the parallel phase. Float: positions
// are within a few boxes of the origin, and the merge radius and period rounding need far less.
struct SeedEnds {
  Vec3f down, up;
  bool reached = false;
};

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

Vec3d physical(const ScalarField& f, const Vec3d& p) { return {p.x * f.spacing.x, p.y * f.spacing.y, p.z * f.spacing.z}; }

}  // namespace

std::uint64_t seed_key(const ScalarField& f, int i, int j, int k) { return f.index(i, j, k) * kGoldenGamma + 1; }

ExtractionResult extract_dissipation_elements(const ScalarField& f, const ExtractionSettings& s) {
  if (const std::string bad = check_field(f); !bad.empty()) throw std::invalid_argument("scalar field: " + bad);
  const GradientField g(f);
  ExtremumRegistry registry(g, s.merge_radius);
  std::vector<SeedEnds> ends(f.size());
  std::atomic<std::uint64_t> done{0};
  std::mutex progress_lock;
  const std::uint64_t total = f.size();
  const int nx = f.dims[0], ny = f.dims[1];

  // Phase 1, in parallel: both trajectories of every seed.
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, f.size(), 512), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t n = r.begin(); n != r.end(); ++n) {
        const int i = int(n % nx), j = int((n / nx) % ny), k = int(n / (std::size_t(nx) * ny));
        const Vec3d start{double(i), double(j), double(k)};
        const std::uint64_t key = seed_key(f, i, j, k);
        const TrajectoryEnd down = follow_gradient(g, start, -1, s.trajectory, key);
        const TrajectoryEnd up = follow_gradient(g, start, +1, s.trajectory, key ^ 0xA5A5A5A5ull);
        if (down.reached && up.reached) ends[n] = {Vec3f(down.position), Vec3f(up.position), true};
      }
      const std::uint64_t now = done += r.size();
      if (s.progress && progress_lock.try_lock()) {
        s.progress(double(now) / double(total));
        progress_lock.unlock();
      }
    });
  });
  // try_lock may skip the last chunk's report; the bar must still end at 100%.
  if (s.progress) s.progress(1.0);

  // Phase 2, in seed order: end points to extrema (a few distance tests a seed).
  std::vector<SeedResult> seeds(f.size());
  for (std::size_t n = 0; n < f.size(); ++n) {
    if (!ends[n].reached) continue;
    const Vec3d down(ends[n].down), up(ends[n].up);
    Vec3d cmin, cmax;
    SeedResult& out = seeds[n];
    out.min = registry.find_or_add(down, false, cmin);
    out.max = registry.find_or_add(up, true, cmax);
    const auto kmin = periods_of(f, down, cmin), kmax = periods_of(f, up, cmax);
    for (int a = 0; a < 3; ++a) out.periods[a] = std::int16_t(kmax[a] - kmin[a]);
  }
  ends = {};

  ExtractionResult result;
  std::vector<std::int32_t> renumber;
  result.extrema = registry.take(renumber);
  result.trajectories = 2 * total;
  for (SeedResult& r : seeds) {
    if (r.min < 0) continue;
    r.min = renumber[std::size_t(r.min)];
    r.max = renumber[std::size_t(r.max)];
  }

  // DEs: one per (min, max, periods) key, numbered in key order (independent of scheduling).
  std::map<Key, std::uint64_t> counts;
  for (const SeedResult& r : seeds)
    if (r.min >= 0) ++counts[{r.min, r.max, r.periods[0], r.periods[1], r.periods[2]}];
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
    const Vec3d hi_unwrapped = hi.position + Vec3d{double(key.p0) * f.dims[0], double(key.p1) * f.dims[1], double(key.p2) * f.dims[2]};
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
  for (std::size_t n = 0; n < seeds.size(); ++n) {
    const SeedResult& r = seeds[n];
    if (r.min < 0) {
      ++result.unassigned;
      continue;
    }
    result.labels[n] = kept_at[position[{r.min, r.max, r.periods[0], r.periods[1], r.periods[2]}]];
  }
  return result;
}

std::vector<TrajectoryPoint> trace_trajectory(const GradientField& g, const std::array<int, 3>& seed,
                                              const ExtractionResult& r, std::int32_t element,
                                              const TrajectorySettings& s, double spacing) {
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
