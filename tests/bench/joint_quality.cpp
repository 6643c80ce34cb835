// de-bench-joints: how watertight each joint mode is (tests/stability/joint_rays.h). For bends
// from 0° to 175° and sections from circular to 20:1, rays at points well inside the tube near
// a joint, from random directions and from in, near and along the binormal of the plane that
// bisects the bend: see-through rays (no hit before the point) and back-face-first hits per
// million, per joint mode (and for the paper's own scheme: gap joints, open ends). Fresh random
// inputs every run unless --seed is given.
//
//   de-bench-joints [--elements N] [--rays N] [--seed S] [--json] [--check]
//
// --check exits 1 when the default mode lets any ray through or shows a back face first.
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "tests/stability/joint_rays.h"

using namespace de;
using namespace de::stability;

namespace {

int usage(const std::string& problem) {
  std::cerr << "de-bench-joints: " << problem << "\n"
            << "usage: de-bench-joints [--elements N] [--rays N] [--seed S] [--json] [--check]\n"
               "  --elements N  random bends per case (default 40)\n"
               "  --rays N      rays per bend (default 2500)\n";
  return 2;
}

bool parse_count(const char* s, int& out) {
  char* end = nullptr;
  const long v = std::strtol(s, &end, 10);
  if (end == s || *end != '\0' || v < 1 || v > 10000000) return false;
  out = int(v);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  int elements = 40, rays = 2500;
  std::uint64_t seed = std::random_device{}();
  bool json = false, check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--elements" && i + 1 < argc) {
      if (!parse_count(argv[++i], elements)) return usage("--elements takes a count from 1 to 1e7");
    } else if (a == "--rays" && i + 1 < argc) {
      if (!parse_count(argv[++i], rays)) return usage("--rays takes a count from 1 to 1e7");
    } else if (a == "--seed" && i + 1 < argc) {
      char* end = nullptr;
      seed = std::strtoull(argv[++i], &end, 10);
      if (*end != '\0') return usage("--seed takes a non-negative integer");
    } else if (a == "--json") {
      json = true;
    } else if (a == "--check") {
      check = true;
    } else {
      return usage("unknown argument '" + a + "'");
    }
  }
  const double bends[] = {0, 10, 20, 30, 45, 60, 75, 90, 105, 120, 135, 150, 165, 175};
  const double eccentricities[] = {1, 4, 20};
  nlohmann::json out{{"seed", seed},
                     {"elements_per_case", elements},
                     {"rays_per_element", rays},
                     {"default_joints", std::string(joint_mode_name(kDefaultJoints))}};
  nlohmann::json modes = nlohmann::json::object();
  std::uint64_t default_failures = 0;
  if (!json)
    std::printf("de-bench-joints: seed %llu, %d bends x %d rays per case; per million rays: see-through / back face\n",
                static_cast<unsigned long long>(seed), elements, rays);
  // The paper's scheme (gap, open ends), then each mode with the default closed ends.
  const std::pair<JointMode, bool> variants[] = {
      {JointMode::gap, false}, {JointMode::gap, true}, {JointMode::miter, true}, {JointMode::round, true}};
  for (const auto& [mode, closed] : variants) {
    TubeletSettings s;
    s.joints = mode;
    s.closed_ends = closed;
    const std::string name = std::string(joint_mode_name(mode)) + (closed ? "" : "_open_ends");
    nlohmann::json rows = nlohmann::json::array();
    if (!json) std::printf("\n%s\n  aim         bend  ecc     see-through    back-face   round joints\n", name.c_str());
    std::uint64_t case_seed = seed;
    for (const JointAim aim : kJointAims) {
      for (const double bend : bends) {
        for (const double ecc : eccentricities) {
          const JointCounts c = measure_joint({bend * std::numbers::pi / 180, ecc}, s, elements, rays, case_seed++, aim);
          rows.push_back({{"aim", joint_aim_name(aim)},
                          {"bend_degrees", bend},
                          {"eccentricity", ecc},
                          {"rays", c.rays},
                          {"see_through", c.see_through},
                          {"back_face", c.back_face},
                          {"see_through_per_million", c.per_million(c.see_through)},
                          {"back_face_per_million", c.per_million(c.back_face)},
                          {"round_joints", c.round_joints}});
          if (mode == kDefaultJoints && closed) default_failures += c.see_through + c.back_face;
          if (!json)
            std::printf("  %-10s  %4.0f  %4.0f  %14.1f %12.1f %14llu\n", joint_aim_name(aim), bend, ecc,
                        c.per_million(c.see_through), c.per_million(c.back_face),
                        static_cast<unsigned long long>(c.round_joints));
        }
      }
    }
    modes[name] = rows;
  }
  out["modes"] = modes;
  out["default_failures"] = default_failures;
  if (json) std::cout << out.dump(2) << "\n";
  else
    std::printf("\ndefault (%s): %llu rays saw through or hit a back face first\n",
                std::string(joint_mode_name(kDefaultJoints)).c_str(), static_cast<unsigned long long>(default_failures));
  return check && default_failures > 0 ? 1 : 0;
}
