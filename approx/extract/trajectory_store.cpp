#include "approx/extract/trajectory_store.h"

#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>

#include "approx/extract/trajectory_file.h"

namespace de {

std::vector<std::vector<std::array<int, 3>>> choose_stored_seeds(const ScalarField& f, const ExtractionResult& r,
                                                                 const StorageSettings& s) {
  const int stride = std::max(1, s.stride);
  std::vector<std::vector<std::array<int, 3>>> every(r.elements.size());
  std::vector<std::uint64_t> seen(r.elements.size(), 0);
  for (int k = 0; k < f.dims[2]; ++k)
    for (int j = 0; j < f.dims[1]; ++j)
      for (int i = 0; i < f.dims[0]; ++i) {
        const std::int32_t e = r.labels[f.index(i, j, k)];
        if (e < 0) continue;
        if (seen[std::size_t(e)]++ % std::uint64_t(stride) == 0) every[std::size_t(e)].push_back({i, j, k});
      }
  for (auto& seeds : every) {
    const std::size_t cap = std::size_t(std::max(0, s.max_per_element));
    if (seeds.size() <= cap) continue;
    std::vector<std::array<int, 3>> spread;
    for (std::size_t n = 0; n < cap; ++n) spread.push_back(seeds[n * seeds.size() / cap]);
    seeds = std::move(spread);
  }
  return every;
}

StorageSummary store_trajectories(const std::string& path, const ScalarField& f, const ExtractionResult& r,
                                  const StorageSettings& s, const std::string& source) {
  const GradientField g(f);
  const auto seeds = choose_stored_seeds(f, r, s);
  TrajectoryFileWriter writer(path, f, source);
  StorageSummary summary;
  struct Traced {
    std::size_t element = 0;
    std::vector<Trajectory> trajectories;
  };
  auto trace = [&](std::size_t e) {
    Traced out{e, {}};
    for (const auto& seed : seeds[e]) {
      Trajectory t = trace_trajectory(g, seed, r, std::int32_t(e), s.trajectory, s.point_spacing);
      if (!t.empty()) out.trajectories.push_back(std::move(t));
    }
    return out;
  };
  auto write = [&](const Traced& t) {
    summary.trajectories += t.trajectories.size();
    summary.failed += seeds[t.element].size() - t.trajectories.size();
    for (const Trajectory& x : t.trajectories) summary.points += x.size();
    writer.add_element(t.trajectories);
    if (s.progress && ((t.element + 1) % 64 == 0 || t.element + 1 == seeds.size()))
      s.progress(double(t.element + 1) / double(seeds.size()));
  };
  // Elements are taken in order, traced in parallel, and written in order while later ones are
  // traced (the writing is serial, and would otherwise leave the other cores idle). A few
  // elements in flight per thread bound the memory.
  std::size_t next = 0;
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_pipeline(std::size_t(4 * arena.max_concurrency()),
                           tbb::make_filter<void, std::size_t>(tbb::filter_mode::serial_in_order,
                                                               [&](tbb::flow_control& control) -> std::size_t {
                                                                 if (next == seeds.size()) control.stop();
                                                                 return next++;
                                                               }) &
                               tbb::make_filter<std::size_t, Traced>(tbb::filter_mode::parallel, trace) &
                               tbb::make_filter<Traced, void>(tbb::filter_mode::serial_in_order, write));
  });
  writer.finish(r);
  return summary;
}

}  // namespace de
