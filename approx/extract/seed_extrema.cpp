#include "approx/extract/seed_extrema.h"

#include <algorithm>

namespace de {

namespace {

// The ends of one direction named as extrema, in seed order (whether or not the grid point's
// other trajectory reached an end, which is not known yet), on the rank's own grid points, with
// the registry as the ranks before it left it: ids, and where the end lies in another period
// than the extremum's folded position, those periods. Merged trajectories copy their end, so
// runs of grid points share one: the registry would answer an end the same as the one before
// it (nothing was added in between but that answer).
void name_ends(const GridShape& f, const std::vector<PointEnd>& ends, bool is_max, ExtremumRegistry& registry,
               std::vector<std::int32_t>& ids, std::vector<SeedPeriods>& periods) {
  ids.assign(ends.size(), -1);
  periods.clear();
  Vec3f last_end;
  std::int32_t last_id = -1;
  Vec3d last_canonical;
  for (std::size_t n = 0; n < ends.size(); ++n) {
    if (!ends[n].reached()) continue;
    if (last_id < 0 || !(last_end == ends[n].at)) {
      last_end = ends[n].at;
      last_id = registry.find_or_add(Vec3d(last_end), is_max, last_canonical);
    }
    ids[n] = last_id;
    const auto k = periods_of(f, Vec3d(ends[n].at), last_canonical);
    if (k[0] || k[1] || k[2]) periods.push_back({n, {std::int16_t(k[0]), std::int16_t(k[1]), std::int16_t(k[2])}});
  }
}

// The registry of one kind passes from rank to rank in seed order; the last rank's is everyone's.
std::vector<ExtremumRegistry::Added> name_in_rank_order(const Communicator& comm, const GridShape& f, double radius,
                                                        const std::vector<PointEnd>& ends, bool is_max,
                                                        std::vector<std::int32_t>& ids, std::vector<SeedPeriods>& periods) {
  ExtremumRegistry registry(f, radius);
  const int rank = comm.rank(), last = comm.size() - 1;
  if (rank > 0) registry.add_all(values_of<ExtremumRegistry::Added>(comm.receive(rank - 1)));
  name_ends(f, ends, is_max, registry, ids, periods);
  const Bytes mine = bytes_of(registry.added());
  if (rank < last) comm.send(rank + 1, mine);
  return values_of<ExtremumRegistry::Added>(comm.broadcast(mine, last));
}

// max's periods − min's, where not zero; both lists and the result in grid order. A grid point
// whose ends are not both named has none.
std::vector<SeedPeriods> difference(const std::vector<SeedPeriods>& min, const std::vector<SeedPeriods>& max,
                                    const std::vector<std::int32_t>& min_ids, const std::vector<std::int32_t>& max_ids) {
  std::vector<SeedPeriods> out;
  auto a = min.begin(), b = max.begin();
  while (a != min.end() || b != max.end()) {
    const std::uint64_t at = std::min(a != min.end() ? a->at : UINT64_MAX, b != max.end() ? b->at : UINT64_MAX);
    SeedPeriods d{at, {0, 0, 0}};
    const bool in_a = a != min.end() && a->at == at, in_b = b != max.end() && b->at == at;
    for (int axis = 0; axis < 3; ++axis)
      d.periods[axis] = std::int16_t((in_b ? b->periods[axis] : 0) - (in_a ? a->periods[axis] : 0));
    if (in_a) ++a;
    if (in_b) ++b;
    if (min_ids[at] >= 0 && max_ids[at] >= 0 && (d.periods[0] || d.periods[1] || d.periods[2])) out.push_back(d);
  }
  return out;
}

}  // namespace

SeedExtrema find_seed_extrema(const Communicator& comm, std::shared_ptr<const GradientField> g, const SlabDecomposition& slabs,
                              const ExtractionSettings& s) {
  if (slabs.ranks() != comm.size()) throw std::invalid_argument("extraction: the slabs are not one per rank");
  if (comm.size() > 1 && !(s.trajectory.step > 0 && s.trajectory.step <= 0.5))
    throw std::invalid_argument("extraction: a distributed run needs RK4 steps of at most half a cell (the ghost planes)");
  const GridShape f = g->field();
  SeedExtrema out;
  std::function<void(double)> half[2];
  if (s.progress && comm.rank() == 0)
    for (int h = 0; h < 2; ++h) half[h] = [&s, h](double fraction) { s.progress(0.5 * (h + fraction)); };

  std::vector<SeedPeriods> min_periods, max_periods;
  {
    const std::vector<PointEnd> down = trace_all_grid_points(comm, *g, slabs, s, -1, out.counts, half[0]);
    out.minima = name_in_rank_order(comm, f, s.merge_radius, down, false, out.min, min_periods);
  }
  {
    const std::vector<PointEnd> up = trace_all_grid_points(comm, *g, slabs, s, +1, out.counts, half[1]);
    g.reset();
    out.maxima = name_in_rank_order(comm, f, s.merge_radius, up, true, out.max, max_periods);
  }
  // try_lock may skip the last chunk's report; the bar must still end at 100%.
  if (s.progress && comm.rank() == 0) s.progress(1.0);
  for (std::size_t n = 0; n < out.min.size(); ++n)
    if (out.min[n] < 0 || out.max[n] < 0) out.min[n] = out.max[n] = -1;
  out.periods = difference(min_periods, max_periods, out.min, out.max);
  return out;
}

}  // namespace de
