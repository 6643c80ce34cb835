// de-extract: dissipation elements of a scalar field (approx/de_extraction.h), written as a
// trajectory file (protocol/trajectory-format.md).
//
//   de-extract field.h5 -o des.h5 [--dataset NAME] [--threads N] [--crossing VALUE]
//              [--store-stride S] [--max-traj-per-de M] [--point-spacing D] [--json]
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/tools/cli_main.h"
#include "approx/field/field_io.h"
#include "approx/field/synthetic_fields.h"
#include "approx/extract/trajectory_store.h"

using namespace de;

namespace {

// A one-line progress bar on a terminal; nothing when stderr is not a terminal.
std::function<void(double)> progress_bar(const char* what) {
  if (!::isatty(2)) return {};
  return [what, last = -1](double fraction) mutable {
    const int pct = int(100 * fraction);
    if (pct == last) return;
    last = pct;
    std::fprintf(stderr, "\r%s %3d%%", what, pct);
    if (pct >= 100) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  };
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Extract dissipation elements by gradient trajectories", "de-extract"};
  std::string in, out, dataset;
  ExtractionSettings es;
  StorageSettings ss;
  double crossing = 0;
  bool json = false;
  app.add_option("field", in, "scalar field (.h5, or raw with a .json sidecar)")->required();
  app.add_option("-o,--output", out, "trajectory file (.h5)")->required();
  app.add_option("--dataset", dataset, "HDF5 dataset of the field (default: the only 3-D one)");
  app.add_option("--threads", es.threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  auto* cross = app.add_option("--crossing", crossing, "keep only DEs whose scalar range contains this value");
  app.add_option("--store-stride", ss.stride, "store every S-th grid point's trajectory per DE")->check(CLI::Range(1, 1 << 20));
  app.add_option("--max-traj-per-de", ss.max_per_element, "at most M stored trajectories per DE")->check(CLI::Range(0, 1 << 20));
  app.add_option("--point-spacing", ss.point_spacing, "stored points at least this far apart, cells")->check(CLI::Range(0.01, 100.0));
  app.add_flag("--json", json, "print the summary as one JSON object");
  return run_cli(app, argc, argv, "de-extract FIELD -o OUT.h5 [options]", [&] {
    if (*cross) es.crossing = crossing;
    ss.threads = es.threads;
    es.progress = progress_bar("extracting");
    ss.progress = progress_bar("storing trajectories");
    const auto t0 = std::chrono::steady_clock::now();
    const ScalarField f = read_field(in, dataset);
    const auto t1 = std::chrono::steady_clock::now();
    const ExtractionResult r = extract_dissipation_elements(f, es);
    const auto t2 = std::chrono::steady_clock::now();
    const StorageSummary stored = store_trajectories(out, f, r, ss, in);
    const auto t3 = std::chrono::steady_clock::now();
    auto sec = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
    const double lambda = taylor_scale_cells(f);
    const double cell = std::min({f.spacing.x, f.spacing.y, f.spacing.z});
    double mean = 0, sq = 0;
    for (const auto& e : r.elements) mean += e.linear_length / cell / lambda;
    mean /= std::max<std::size_t>(1, r.elements.size());
    for (const auto& e : r.elements) sq += std::pow(e.linear_length / cell / lambda - mean, 2);
    const double spread = std::sqrt(sq / std::max<std::size_t>(1, r.elements.size()));
    std::size_t maxima = 0;
    for (const auto& x : r.extrema) maxima += x.is_max;
    const nlohmann::json summary{{"field", in},
                                 {"dims", {f.dims[0], f.dims[1], f.dims[2]}},
                                 {"elements", r.elements.size()},
                                 {"maxima", maxima},
                                 {"minima", r.extrema.size() - maxima},
                                 {"unassigned_grid_points", r.unassigned},
                                 {"taylor_scale_cells", lambda},
                                 {"linear_length_mean_taylor", mean},
                                 {"linear_length_std_taylor", spread},
                                 {"stored_trajectories", stored.trajectories},
                                 {"stored_points", stored.points},
                                 {"points_per_trajectory", stored.trajectories ? double(stored.points) / double(stored.trajectories) : 0.0},
                                 {"trajectories_per_element", r.elements.empty() ? 0.0 : double(stored.trajectories) / double(r.elements.size())},
                                 {"seconds_read", sec(t0, t1)},
                                 {"seconds_extract", sec(t1, t2)},
                                 {"seconds_store", sec(t2, t3)},
                                 {"trajectories_per_second", double(r.trajectories) / sec(t1, t2)}};
    if (json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      std::printf("%s: %zu DEs from %zu maxima and %zu minima (%llu grid points unassigned) in %.1f s; "
                  "%llu trajectories stored (%.0f per DE, %.0f points each)\n",
                  out.c_str(), r.elements.size(), maxima, r.extrema.size() - maxima, (unsigned long long)r.unassigned,
                  sec(t1, t3), (unsigned long long)stored.trajectories, summary["trajectories_per_element"].get<double>(),
                  summary["points_per_trajectory"].get<double>());
      std::printf("Taylor scale %.2f cells; linear length %.2f ± %.2f Taylor scales\n", lambda, mean, spread);
    }
    return 0;
  });
}
