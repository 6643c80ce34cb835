// de-approx: the paper's approximation (approx/fit/de_approximation.h) of every element of a
// trajectory file, written as .dee files, one per δ_e; its sections calibrated by default.
//
//   de-approx des.h5 --delta 5 -o des-d5.dee
//   de-approx des.h5 --delta 5,10,20 -o 'des-d{delta}.dee'      (several files in one pass)
//             [--threads N] [--strict] [--orientation-continuity] [--radius-scale K] [--min-radius R]
//             [--sections paper|calibrated [--section-coverage Q]]
//             [--metrics [--metrics-csv FILE]] [--json]
// --sections calibrated (the default, Q = 0.8) scales each ellipse to hold the share Q of its
// section's isopoints (approx/fit/section_radii.h); paper keeps the paper's r = k·sqrt(λ), and
// its files are byte-identical to those made before calibration existed.
// --metrics measures every element (approx/fit/approximation_metrics.h) and adds the data set's
// figures to the summary: centre-line error, coverage, surface distance, size and ratio.
// Under mpirun or srun the ranks share the elements, and rank 0 writes the files one process
// writes.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "approx/fit/approximation_batch.h"
#include "approx/tools/rank_main.h"
#include "core/tools/cli_main.h"
#include "core/util/atomic_file.h"

using namespace de;

namespace {

// A validator for a share q ∈ (0, 1]: CLI::Range includes 0, and validators see the text before
// it is converted. Empty when fine, else the message.
std::string share_in_unit_interval(const std::string& text) {
  char* end = nullptr;
  const double q = std::strtod(text.c_str(), &end);
  const bool number = !text.empty() && end == text.c_str() + text.size();
  return number && q > 0 && q <= 1 ? std::string() : "must be a number in (0, 1], not '" + text + "'";
}

}  // namespace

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
  app.add_option("--threads", s.threads, "worker threads of each rank (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_flag("--orientation-continuity", s.base.orientation_continuity, "keep ellipse axes turning least");
  app.add_option("--radius-scale", s.base.radius_scale, "r = k·sqrt(λ)")->check(CLI::Range(1e-3, 1e3));
  app.add_option("--min-radius", s.base.min_radius, "floor on radii, cells")->check(CLI::Range(0.0, 1e3));
  std::string sections{section_radii_name(s.base.sections)};
  app.add_option("--sections", sections, "cross-section radii: " + std::string(kSectionRadiiNames))
      ->check([](const std::string& name) {
        return parse_section_radii(name) ? std::string() : "'" + name + "' is not " + std::string(kSectionRadiiNames);
      })
      ->capture_default_str();
  auto* coverage = app.add_option("--section-coverage", s.base.section_coverage,
                                  "calibrated sections: share of each section's isopoints inside its ellipse, in (0, 1]")
                       ->check(share_in_unit_interval)
                       ->capture_default_str();
  app.add_flag("--strict", s.base.strict, "hold the centre-line error to δ_e at 256 dense levels, not only at midpoints");
  app.add_flag("--metrics", s.metrics, "measure every element's error, coverage and surface distance");
  app.add_option("--metrics-csv", metrics_csv, "with --metrics: one row per element and delta to this CSV file");
  app.add_flag("--json", json, "print the summary as one JSON object");
  // Ended by mpirun (another rank died) or scancel, a rank leaves no temporary file behind.
  remove_temporaries_on_signal();
  const Communicator& comm = Communicator::world();
  return run_cli(app, argc, argv, "de-approx TRAJECTORIES.h5 --delta D -o OUT.dee [options]", [&] {
    return run_on_ranks(comm, "de-approx", [&] {
      if (!metrics_csv.empty() && !s.metrics) throw CLI::ValidationError("--metrics-csv needs --metrics");
      s.base.sections = *parse_section_radii(sections);
      if (coverage->count() && s.base.sections != SectionRadii::calibrated)
        throw CLI::ValidationError("--section-coverage needs --sections calibrated");
      if (s.deltas.size() > 1 && s.output_pattern.find("{delta}") == std::string::npos)
        throw CLI::ValidationError("-o must contain {delta} when several --delta values are given");
      std::vector<NamedFile> files{{"the trajectory file", in}, {"--metrics-csv", metrics_csv}};
      for (const double d : s.deltas) files.push_back({"-o", output_for(s.output_pattern, d)});
      check_distinct_files(files);
      std::unique_ptr<TrajectoryFile> opened;
      DeferredFailure failure;
      failure.attempt([&] { opened = std::make_unique<TrajectoryFile>(in); });
      failure.agree(comm);
      const TrajectoryFile& file = *opened;
      const bool tty = ::isatty(2);
      const BatchResult r = approximate_file(comm, file, s, [&](double done) {
        if (tty) std::fprintf(stderr, "\rapproximating %3d%%%s", int(100 * done), done >= 1 ? "\n" : "");
      });
      if (comm.rank() != 0) return 0;
      if (!metrics_csv.empty()) {
        const std::string text = element_rows_csv(r);
        write_file_atomically(metrics_csv, text.data(), text.size());
      }
      if (json) {
        std::cout << batch_summary(r, s.metrics).dump(2) << "\n";
      } else {
        for (const OutputTotals& o : r.outputs)
          std::printf("%s: δ_e = %g, %llu elements, %llu ellipses\n", o.file.c_str(), o.delta_e, (unsigned long long)r.elements,
                      (unsigned long long)o.ellipses);
        if (r.skipped) std::printf("%llu elements skipped, e.g. %s\n", (unsigned long long)r.skipped, r.problems.front().c_str());
        std::printf("%.1f s\n", r.seconds);
      }
      return 0;
    });
  });
}
