// de-bench-stability: the numerical stability table of the ray–tubelet intersection.
// For each ray family (tests/stability/ray_families.h) and each intersector variant: relative
// error of t against the long-double reference (median, p99, max), false hits and false misses
// per million rays, and ns per intersection (one thread). Fresh random inputs every run unless
// --seed is given; the seed is printed so that any run can be repeated.
//
//   de-bench-stability [--rays N] [--family-rays M] [--seed S] [--families a,b] [--json]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/stability/stability_eval.h"

using namespace de::stability;

namespace {

int usage(const std::string& problem) {
  if (!problem.empty()) std::cerr << "de-bench-stability: " << problem << "\n";
  std::cerr << "usage: de-bench-stability [--rays N] [--family-rays M] [--seed S] [--families a,b,...] [--json]\n"
               "  --rays N         rays in the 'random' family (default 1000000)\n"
               "  --family-rays M  rays in each extreme family (default 200000)\n"
               "  --seed S         repeat a run (default: fresh random seed)\n"
               "  --families LIST  only these families (default: all)\n"
               "  --json           one JSON object instead of the table\n";
  return 2;
}

bool parse_count(const char* s, std::size_t& out) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (end == s || *end != '\0' || v == 0 || v > 100000000ull) return false;
  out = std::size_t(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t rays = 1000000, family_rays = 200000;
  std::uint64_t seed = std::random_device{}();
  bool json = false;
  std::vector<Family> families = all_families();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--rays" && i + 1 < argc) {
      if (!parse_count(argv[++i], rays)) return usage("--rays takes a count from 1 to 1e8");
    } else if (a == "--family-rays" && i + 1 < argc) {
      if (!parse_count(argv[++i], family_rays)) return usage("--family-rays takes a count from 1 to 1e8");
    } else if (a == "--seed" && i + 1 < argc) {
      char* end = nullptr;
      seed = std::strtoull(argv[++i], &end, 10);
      if (*end != '\0') return usage("--seed takes a non-negative integer");
    } else if (a == "--families" && i + 1 < argc) {
      families.clear();
      std::stringstream list(argv[++i]);
      for (std::string name; std::getline(list, name, ',');) {
        bool found = false;
        for (Family f : all_families())
          if (family_name(f) == name) {
            families.push_back(f);
            found = true;
          }
        if (!found) return usage("unknown family '" + name + "'");
      }
    } else if (a == "--json") {
      json = true;
    } else if (a == "-h" || a == "--help") {
      return usage("");
    } else {
      return usage("unexpected argument '" + a + "'");
    }
  }

  nlohmann::json out;
  out["seed"] = seed;
  out["ambiguity_eta"] = double(kAmbiguityEta);
  out["threads_reference"] = std::thread::hardware_concurrency();
  out["default_variant"] = variants().front().name;
  out["results"] = nlohmann::json::array();
  if (!json) {
    std::printf("ray-tubelet stability, seed %llu (ambiguity band eta = %.0e; ns/ray on one thread)\n", (unsigned long long)seed,
                double(kAmbiguityEta));
    std::printf("%-17s %-17s %9s %9s %7s %10s %10s %10s %10s %10s %8s\n", "family", "variant", "rays", "hits", "ambig",
                "falseHit/M", "falseMis/M", "relT_med", "relT_p99", "relT_max", "ns/ray");
  }
  for (Family f : families) {
    const std::size_t n = f == Family::random ? rays : family_rays;
    const auto cases = make_family(f, n, seed);
    const auto refs = reference_all(cases);
    for (const Variant& v : variants()) {
      const FamilyStats s = evaluate(f, cases, refs, v, true);
      if (json) {
        out["results"].push_back({{"family", s.family},
                                  {"description", family_description(f)},
                                  {"variant", s.variant},
                                  {"rays", s.rays},
                                  {"robust_hits", s.robust_hits},
                                  {"robust_misses", s.robust_misses},
                                  {"ambiguous", s.ambiguous},
                                  {"false_hits", s.false_hits},
                                  {"false_misses", s.false_misses},
                                  {"false_hits_per_million", s.false_hits_per_million()},
                                  {"false_misses_per_million", s.false_misses_per_million()},
                                  {"t_compared", s.t_compared},
                                  {"rel_t_err_median", s.rel_t_err_median},
                                  {"rel_t_err_p99", s.rel_t_err_p99},
                                  {"rel_t_err_max", s.rel_t_err_max},
                                  {"ns_per_intersection", s.ns_per_ray}});
      } else {
        std::printf("%-17s %-17s %9zu %9zu %7zu %10.2f %10.2f %10.2e %10.2e %10.2e %8.1f\n", s.family.c_str(), s.variant.c_str(),
                    s.rays, s.robust_hits, s.ambiguous, s.false_hits_per_million(), s.false_misses_per_million(),
                    s.rel_t_err_median, s.rel_t_err_p99, s.rel_t_err_max, s.ns_per_ray);
        std::fflush(stdout);
      }
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
  return 0;
}
