// de-approx: the paper's approximation (approx/de_approximation.h) of every element of a
// trajectory file, written as .dee files, one per δ_e.
//
//   de-approx des.h5 --delta 5 -o des-d5.dee
//   de-approx des.h5 --delta 5,10,20 -o 'des-d{delta}.dee'      (several files in one pass)
//             [--threads N] [--strict] [--orientation-continuity] [--radius-scale K] [--min-radius R]
//             [--metrics [--metrics-csv FILE]] [--json]
// --metrics measures every element (approx/approximation_metrics.h) and adds the data set's
// figures to the summary: centre-line error, coverage, surface distance, size and ratio.
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "core/tools/cli_main.h"
#include "approx/fit/approximation_metrics.h"
#include "approx/fit/de_approximation.h"
#include "approx/field/field_io.h"
#include "approx/extract/trajectory_file.h"
#include "core/util/atomic_file.h"
#include "core/geometry/dee_file.h"

using namespace de;

namespace {

std::string output_for(const std::string& pattern, double delta) {
  std::ostringstream d;
  d << delta;
  const auto at = pattern.find("{delta}");
  return at == std::string::npos ? pattern : pattern.substr(0, at) + d.str() + pattern.substr(at + 7);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Approximate dissipation elements by centre lines with elliptical sections", "de-approx"};
  std::string in, out;
  std::vector<double> deltas = {5};
  ApproximationSettings base;
  int threads = 0;
  bool json = false, metrics = false;
  std::string metrics_csv;
  app.add_option("trajectories", in, "trajectory file from de-extract")->required();
  app.add_option("--delta", deltas, "centre-line error bound(s) in cell edge lengths, comma separated")
      ->delimiter(',')
      ->check(CLI::Range(1e-3, 1e6));
  app.add_option("-o,--output", out, "output .dee ({delta} is replaced by each δ_e)")->required();
  app.add_option("--threads", threads, "worker threads (0: all cores)")->check(CLI::Range(0, 1024));
  app.add_flag("--orientation-continuity", base.orientation_continuity, "keep ellipse axes turning least");
  app.add_option("--radius-scale", base.radius_scale, "r = k·sqrt(λ)")->check(CLI::Range(1e-3, 1e3));
  app.add_option("--min-radius", base.min_radius, "floor on radii, cells")->check(CLI::Range(0.0, 1e3));
  app.add_flag("--strict", base.strict, "hold the centre-line error to δ_e at 256 dense levels, not only at midpoints");
  app.add_flag("--metrics", metrics, "measure every element's error, coverage and surface distance");
  app.add_option("--metrics-csv", metrics_csv, "with --metrics: one row per element and delta to this CSV file");
  app.add_flag("--json", json, "print the summary as one JSON object");
  return run_cli(app, argc, argv, "de-approx TRAJECTORIES.h5 --delta D -o OUT.dee [options]", [&] {
    if (!metrics_csv.empty() && !metrics) throw CLI::ValidationError("--metrics-csv needs --metrics");
    if (deltas.size() > 1 && out.find("{delta}") == std::string::npos)
      throw CLI::ValidationError("-o must contain {delta} when several --delta values are given");
    const auto t0 = std::chrono::steady_clock::now();
    const TrajectoryFile file(in);
    base.cell = std::min({file.spacing().x, file.spacing().y, file.spacing().z});
    std::vector<std::unique_ptr<DeeWriter>> writers;
    for (double d : deltas) {
      std::ostringstream meta;
      meta << R"({"source": )" << nlohmann::json(in).dump() << R"(, "delta_e": )" << d
           << R"(, "orientation_continuity": )" << (base.orientation_continuity ? "true" : "false")
           << R"(, "radius_scale": )" << base.radius_scale << R"(, "min_radius": )" << base.min_radius << "}";
      writers.push_back(std::make_unique<DeeWriter>(output_for(out, d), base.cell, meta.str()));
    }
    const std::size_t E = file.elements().size();
    std::vector<std::uint64_t> samples(deltas.size(), 0);
    struct Totals {
      double centre_max = 0, centre_mean = 0, p50 = 0, p95 = 0, inside = 0, points = 0, seconds = 0;
    };
    std::vector<Totals> totals(deltas.size());
    std::vector<std::vector<float>> scales(deltas.size());  // per point: radius scale to contain it
    std::ostringstream csv;
    csv << "element_id,delta_e,ellipses,centre_error_max_cells,centre_error_mean_cells,coverage,"
           "surface_distance_p50_cells,surface_distance_p95_cells,trajectory_points,seconds\n";
    std::uint64_t skipped = 0, trajectory_points = 0;
    std::vector<std::string> problems;
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    constexpr std::size_t kBatch = 64;  // elements in memory at once
    for (std::size_t first = 0; first < E; first += kBatch) {
      const std::size_t last = std::min(E, first + kBatch);
      std::vector<std::vector<std::optional<Element>>> made(last - first, std::vector<std::optional<Element>>(deltas.size()));
      std::vector<std::vector<ElementMetrics>> measured(last - first, std::vector<ElementMetrics>(deltas.size()));
      std::vector<std::vector<double>> took(last - first, std::vector<double>(deltas.size(), 0.0));
      std::vector<std::string> errors(last - first);
      std::vector<std::uint64_t> points(last - first, 0);
      arena.execute([&] {
        tbb::parallel_for(first, last, [&](std::size_t e) {
          const StoredElement& se = file.elements()[e];
          const std::vector<Trajectory> t = file.load(e);
          for (const Trajectory& tr : t) points[e - first] += tr.size();
          for (std::size_t d = 0; d < deltas.size(); ++d) {
            ApproximationSettings s = base;
            s.delta_e = deltas[d];
            try {
              const auto a0 = std::chrono::steady_clock::now();
              made[e - first][d] = approximate_element(t, se.id, se.phi_min, se.phi_max, s).element;
              took[e - first][d] = std::chrono::duration<double>(std::chrono::steady_clock::now() - a0).count();
              made[e - first][d]->grid_points = se.grid_points;
              if (metrics) measured[e - first][d] = measure_element(t, *made[e - first][d]);
            } catch (const ApproximationError& err) {
              errors[e - first] = err.what();
            }
          }
        });
      });
      for (std::size_t e = first; e < last; ++e) {
        trajectory_points += points[e - first];
        if (!errors[e - first].empty()) {
          ++skipped;
          if (problems.size() < 5) problems.push_back(errors[e - first]);
          continue;
        }
        for (std::size_t d = 0; d < deltas.size(); ++d) {
          samples[d] += made[e - first][d]->samples.size();
          writers[d]->add(*made[e - first][d]);
          Totals& tt = totals[d];
          const ElementMetrics& m = measured[e - first][d];
          tt.seconds += took[e - first][d];
          tt.centre_max = std::max(tt.centre_max, m.centre_error_max);
          tt.centre_mean += m.centre_error_mean;
          tt.p50 += m.surface_distance_p50;
          tt.p95 += m.surface_distance_p95;
          tt.inside += m.coverage * double(m.points);
          tt.points += double(m.points);
          scales[d].insert(scales[d].end(), m.scale_to_cover.begin(), m.scale_to_cover.end());
          if (metrics)
            csv << made[e - first][d]->id << "," << deltas[d] << "," << m.ellipses << "," << m.centre_error_max / base.cell << ","
                << m.centre_error_mean / base.cell << "," << m.coverage << "," << m.surface_distance_p50 / base.cell << ","
                << m.surface_distance_p95 / base.cell << "," << m.points << "," << took[e - first][d] << "\n";
        }
      }
      if (::isatty(2)) std::fprintf(stderr, "\rapproximating %3d%%%s", int(100 * last / E), last == E ? "\n" : "");
    }
    for (auto& w : writers) w->finish();
    if (!metrics_csv.empty()) {
      const std::string text = csv.str();
      write_file_atomically(metrics_csv, text.data(), text.size());
    }
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json summary{{"trajectories", in},         {"elements", E - skipped}, {"skipped", skipped},
                           {"problems", problems},       {"seconds", sec},          {"trajectory_points", trajectory_points},
                           {"outputs", nlohmann::json::array()}};
    const double kept = double(std::max<std::uint64_t>(1, E - skipped));
    for (std::size_t d = 0; d < deltas.size(); ++d) {
      const std::string file_name = output_for(out, deltas[d]);
      const auto bytes = std::filesystem::file_size(file_name);
      nlohmann::json o{{"delta_e", deltas[d]},
                       {"file", file_name},
                       {"ellipses", samples[d]},
                       {"bytes", bytes},
                       {"bytes_full_geometry", 16 * trajectory_points},
                       {"ratio_to_full", double(16 * trajectory_points) / double(bytes)},
                       {"approximation_seconds_cpu", totals[d].seconds}};
      if (metrics) {
        const Totals& tt = totals[d];
        o["centre_error_max_cells"] = tt.centre_max / base.cell;
        o["centre_error_mean_cells"] = tt.centre_mean / kept / base.cell;
        o["coverage"] = tt.points > 0 ? tt.inside / tt.points : 0.0;
        o["surface_distance_p50_cells"] = tt.p50 / kept / base.cell;
        o["surface_distance_p95_cells"] = tt.p95 / kept / base.cell;
        // The radius scale k that would make the tubes cover a given fraction of the points;
        // points beyond every tubelet's ends (outside bends, past the extrema) no k can cover.
        std::vector<float>& k = scales[d];
        std::size_t reachable = 0;
        for (float x : k) reachable += std::isfinite(x);
        const double coverable = k.empty() ? 0.0 : double(reachable) / double(k.size());
        o["coverable_fraction"] = coverable;
        nlohmann::json for_coverage = nlohmann::json::object();
        for (double q : {0.25, 0.5, 0.75, 0.9})
          if (q < coverable) for_coverage[std::to_string(q).substr(0, 4)] = quantile(k, q) * base.radius_scale;
        o["radius_scale_for_coverage"] = for_coverage;
      }
      summary["outputs"].push_back(o);
    }
    if (json) {
      std::cout << summary.dump(2) << "\n";
    } else {
      for (std::size_t d = 0; d < deltas.size(); ++d)
        std::printf("%s: δ_e = %g, %zu elements, %llu ellipses\n", output_for(out, deltas[d]).c_str(), deltas[d],
                    std::size_t(E - skipped), (unsigned long long)samples[d]);
      if (skipped) std::printf("%llu elements skipped, e.g. %s\n", (unsigned long long)skipped, problems.front().c_str());
      std::printf("%.1f s\n", sec);
    }
    return 0;
  });
}
