// de-approx: the paper's approximation (approx/fit/de_approximation.h) of every element of a
// trajectory file, written as .dee files, one per δ_e.
//
//   de-approx des.h5 --delta 5 -o des-d5.dee
//   de-approx des.h5 --delta 5,10,20 -o 'des-d{delta}.dee'      (several files in one pass)
//             [--threads N] [--strict] [--orientation-continuity] [--radius-scale K] [--min-radius R]
//             [--metrics [--metrics-csv FILE]] [--json]
// --metrics measures every element (approx/fit/approximation_metrics.h) and adds the data set's
// figures to the summary: centre-line error, coverage, surface distance, size and ratio.
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "approx/fit/approximation_batch.h"
#include "core/tools/cli_main.h"
#include "core/util/atomic_file.h"

using namespace de;

int main(int argc, char** argv) {
  CLI::App app{"Approximate dissipation elements by centre lines with elliptical sections", "de-approx"};
  std::string in;
  BatchSettings s;
  bool json = false;
  std::string metrics_csv;
  app.add_option("trajectories", in, "trajectory file from de-extract")->required();
  app.add_option("--delta", s.deltas, "centre-line error bound(s) in cell edge lengths, comma separated")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 1e6));
  app.add_option("-o,--output", s.output_pattern, "output .dee ({delta} is replaced by each δ_e)")->required();
  app.add_option("--threads", s.threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_flag("--orientation-continuity", s.base.orientation_continuity, "keep ellipse axes turning least");
  app.add_option("--radius-scale", s.base.radius_scale, "r = k·sqrt(λ)")->check(CLI::Range(1e-3, 1e3));
  app.add_option("--min-radius", s.base.min_radius, "floor on radii, cells")->check(CLI::Range(0.0, 1e3));
  app.add_flag("--strict", s.base.strict, "hold the centre-line error to δ_e at 256 dense levels, not only at midpoints");
  app.add_flag("--metrics", s.metrics, "measure every element's error, coverage and surface distance");
  app.add_option("--metrics-csv", metrics_csv, "with --metrics: one row per element and delta to this CSV file");
  app.add_flag("--json", json, "print the summary as one JSON object");
  return run_cli(app, argc, argv, "de-approx TRAJECTORIES.h5 --delta D -o OUT.dee [options]", [&] {
    if (!metrics_csv.empty() && !s.metrics) throw CLI::ValidationError("--metrics-csv needs --metrics");
    if (s.deltas.size() > 1 && s.output_pattern.find("{delta}") == std::string::npos)
      throw CLI::ValidationError("-o must contain {delta} when several --delta values are given");
    const TrajectoryFile file(in);
    const bool tty = ::isatty(2);
    const BatchResult r = approximate_file(file, s, [&](double done) {
      if (tty) std::fprintf(stderr, "\rapproximating %3d%%%s", int(100 * done), done >= 1 ? "\n" : "");
    });
    if (!metrics_csv.empty()) {
      const std::string text = element_rows_csv(r);
      write_file_atomically(metrics_csv, text.data(), text.size());
    }
    if (json) {
      std::cout << batch_summary(r, s.metrics).dump(2) << "\n";
    } else {
      for (const OutputTotals& o : r.outputs)
        std::printf("%s: δ_e = %g, %llu elements, %llu ellipses\n", o.file.c_str(), o.delta_e,
                    (unsigned long long)r.elements, (unsigned long long)o.ellipses);
      if (r.skipped)
        std::printf("%llu elements skipped, e.g. %s\n", (unsigned long long)r.skipped, r.problems.front().c_str());
      std::printf("%.1f s\n", r.seconds);
    }
    return 0;
  });
}
