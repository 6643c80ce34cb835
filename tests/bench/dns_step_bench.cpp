// de-bench-dns: the DNS solver's cost per step beside FFTW's own transforms, measured in the
// same run on the same grid and threads. A step makes 27 complex-to-real and 12 real-to-complex
// n³ transforms (per stage: velocity, vorticity and scalar gradient to the grid; u × ω and
// u·∇θ back); the rest is the solver's overhead, reported as step time / the transforms' time.
// FFTW's transforms are timed with the planner flags the solver uses (FFTW_ESTIMATE) and with
// FFTW_MEASURE. Medians over repeats; reports, never fails on time.
//
//   de-bench-dns [--sizes 64,128,256] [--steps N] [--threads T] [--json]
#include <fftw3.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "approx/field/dns_solver.h"

using namespace de;

namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

template <class F>
std::vector<double> time_ms(int repeats, F&& f) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  return ms;
}

// FFTW alone: an r2c and a c2r plan of n³ with `flags`, each executed `repeats` times.
nlohmann::json fftw_alone(int n, int threads, unsigned flags, int repeats) {
  const std::size_t real = std::size_t(n) * n * n, spectral = std::size_t(n) * n * (n / 2 + 1);
  double* r = fftw_alloc_real(real);
  fftw_complex* c = fftw_alloc_complex(spectral);
  std::lock_guard<std::mutex> lock(fftw_planner_lock());
  fftw_plan_with_nthreads(threads);
  const auto t0 = Clock::now();
  fftw_plan forward = fftw_plan_dft_r2c_3d(n, n, n, r, c, flags);
  fftw_plan backward = fftw_plan_dft_c2r_3d(n, n, n, c, r, flags);
  const double plan_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  fftw_plan_with_nthreads(1);
  for (std::size_t i = 0; i < real; ++i) r[i] = std::sin(0.37 * double(i % 1013));
  fftw_execute(forward);
  const double r2c = median(time_ms(repeats, [&] { fftw_execute(forward); }));
  const double c2r = median(time_ms(repeats, [&] { fftw_execute(backward); }));
  fftw_destroy_plan(forward);
  fftw_destroy_plan(backward);
  fftw_free(r);
  fftw_free(c);
  return {{"plan_ms", plan_ms}, {"r2c_ms", r2c}, {"c2r_ms", c2r}, {"step_transforms_ms", 27 * c2r + 12 * r2c}};
}

int usage(const std::string& problem) {
  std::cerr << "de-bench-dns: " << problem << "\nusage: de-bench-dns [--sizes 64,128,256] [--steps N] [--threads T] [--json]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> sizes = {64, 128, 256};
  int steps = 0, threads = 0;
  bool json_out = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(value());
      for (std::string s; std::getline(ss, s, ',');) {
        const int n = std::atoi(s.c_str());
        if (n < 8 || n > 1024 || n % 2) return usage("sizes must be even numbers 8..1024");
        sizes.push_back(n);
      }
      if (sizes.empty()) return usage("no sizes");
    } else if (a == "--steps") {
      steps = std::atoi(value().c_str());
      if (steps < 1 || steps > 100000) return usage("--steps must be 1..100000");
    } else if (a == "--threads") {
      threads = std::atoi(value().c_str());
      if (threads < 0 || threads > 1024) return usage("--threads must be 0..1024");
    } else if (a == "--json") {
      json_out = true;
    } else {
      return usage("unknown argument " + a);
    }
  }
  nlohmann::json report = {{"results", nlohmann::json::array()}};
  for (const int n : sizes) {
    DnsParameters p;
    p.n = n;
    p.threads = threads;
    DnsSolver dns(p);
    const int t = dns.box().threads();
    const int repeats = steps ? steps : n <= 64 ? 40 : n <= 128 ? 12 : 4;
    dns.step();  // warm caches and FFTW's threads
    std::vector<double> step_ms = time_ms(repeats, [&] { dns.step(); });
    const nlohmann::json estimate = fftw_alone(n, t, FFTW_ESTIMATE, std::max(4, 3 * repeats));
    const nlohmann::json measure = fftw_alone(n, t, FFTW_MEASURE, std::max(4, 3 * repeats));
    const double step = median(step_ms);
    const DnsStatistics st = dns.statistics();
    report["results"].push_back(
        {{"n", n},
         {"threads", t},
         {"step_ms_median", step},
         {"step_ms", step_ms},
         {"fftw_estimate", estimate},
         {"fftw_measure", measure},
         {"overhead_over_transforms", step / estimate["step_transforms_ms"].get<double>()},
         {"transform_ms_per_fft", (27 * estimate["c2r_ms"].get<double>() + 12 * estimate["r2c_ms"].get<double>()) / 39},
         {"reynolds_lambda_after", st.reynolds_lambda}});
    const auto& r = report["results"].back();
    if (!json_out)
      std::cout << "n=" << n << " threads=" << t << ": step " << step << " ms (median of " << repeats << "), FFTW estimate "
                << estimate["step_transforms_ms"] << " ms for the step's 39 transforms (r2c " << estimate["r2c_ms"] << ", c2r "
                << estimate["c2r_ms"] << "), measure " << measure["step_transforms_ms"] << " ms; overhead "
                << r["overhead_over_transforms"] << "x\n";
  }
  if (json_out) std::cout << report.dump(2) << "\n";
  return 0;
}
