#include "tests/stability/stability_eval.h"

#include "core/util/quantile.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

namespace de::stability {

const std::vector<Variant>& variants() {
  static const std::vector<Variant> v = {
      {"double/bracketed", &intersect_tubelet<double, CubicMethod::bracketed>},
      {"double/blinn", &intersect_tubelet<double, CubicMethod::blinn>},
      {"float/blinn", &intersect_tubelet<float, CubicMethod::blinn>},
      {"float/bracketed", &intersect_tubelet<float, CubicMethod::bracketed>},
  };
  return v;
}

std::vector<ReferenceResult> reference_all(const std::vector<RayCase>& cases) {
  std::vector<ReferenceResult> refs(cases.size());
  const unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::thread> pool;
  for (unsigned w = 0; w < workers; ++w) {
    pool.emplace_back([&, w] {
      for (std::size_t i = w; i < cases.size(); i += workers) refs[i] = reference_classify(cases[i], kAmbiguityEta);
    });
  }
  for (auto& t : pool) t.join();
  return refs;
}

FamilyStats evaluate(Family f, const std::vector<RayCase>& cases, const std::vector<ReferenceResult>& refs, const Variant& v,
                     bool timed) {
  FamilyStats s;
  s.family = family_name(f);
  s.variant = v.name;
  s.rays = cases.size();
  std::vector<double> errors;
  errors.reserve(cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const RayCase& c = cases[i];
    const ReferenceResult& r = refs[i];
    TubeletHit hit;
    const bool got = v.fn(c.tubelet, c.org, c.dir, c.tnear, c.tfar, hit);
    if (r.robust_hit()) {
      ++s.robust_hits;
      if (!got) ++s.false_misses;
      else if (r.first_root_robust()) {
        const long double ref_t = r.exact.t;
        errors.push_back(double(std::fabs((long double)hit.t - ref_t) / std::fabs(ref_t)));
      }
    } else if (r.robust_miss()) {
      ++s.robust_misses;
      if (got) ++s.false_hits;
    } else {
      ++s.ambiguous;
    }
  }
  s.t_compared = errors.size();
  if (!errors.empty()) {
    s.rel_t_err_median = quantile(errors, 0.5);
    s.rel_t_err_p99 = quantile(errors, 0.99);
    s.rel_t_err_max = quantile(errors, 1.0);
  }
  if (timed && !cases.empty()) {
    // Median of five passes over all cases, one thread.
    std::vector<double> passes;
    volatile float sink = 0;
    for (int p = 0; p < 5; ++p) {
      const auto t0 = std::chrono::steady_clock::now();
      float acc = 0;
      for (const RayCase& c : cases) {
        TubeletHit hit;
        if (v.fn(c.tubelet, c.org, c.dir, c.tnear, c.tfar, hit)) acc += hit.t;
      }
      const auto t1 = std::chrono::steady_clock::now();
      sink = sink + acc;
      passes.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count() / double(cases.size()));
    }
    s.ns_per_ray = median(passes);
  }
  return s;
}

}  // namespace de::stability
