#include "approx/extract/trajectory_store.h"

#include <tbb/parallel_for.h>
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
  constexpr std::size_t kBatch = 64;
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  for (std::size_t first = 0; first < seeds.size(); first += kBatch) {
    const std::size_t last = std::min(seeds.size(), first + kBatch);
    std::vector<std::vector<Trajectory>> batch(last - first);
    arena.execute([&] {
      tbb::parallel_for(first, last, [&](std::size_t e) {
        auto& out = batch[e - first];
        for (const auto& seed : seeds[e]) {
          Trajectory t = trace_trajectory(g, seed, r, std::int32_t(e), s.trajectory, s.point_spacing);
          if (!t.empty()) out.push_back(std::move(t));
        }
      });
    });
    for (std::size_t e = first; e < last; ++e) {
      const auto& ts = batch[e - first];
      summary.trajectories += ts.size();
      summary.failed += seeds[e].size() - ts.size();
      for (const Trajectory& t : ts) summary.points += t.size();
      writer.add_element(ts);
    }
    if (s.progress) s.progress(double(last) / double(seeds.size()));
  }
  writer.finish(r);
  return summary;
}

}  // namespace de
