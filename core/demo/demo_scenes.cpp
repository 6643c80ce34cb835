#include "core/demo/demo_scenes.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <stdexcept>

namespace de {

namespace {
constexpr double kPi = std::numbers::pi;
}

Element element_along(std::uint64_t id, const std::vector<Vec3d>& centres, const std::vector<double>& angle,
                      const std::vector<double>& r1, const std::vector<double>& r2) {
  const std::size_t n = centres.size();
  if (n < 2 || angle.size() != n || r1.size() != n || r2.size() != n)
    throw std::invalid_argument("element_along: need at least 2 centres and one angle and radius pair each");
  Element e;
  e.id = id;
  e.phi_min = 0;
  e.phi_max = 1;
  e.samples.resize(n);
  for (std::size_t k = 0; k < n; ++k) e.samples[k].c = centres[k];
  Vec3d normal;
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3d t = sample_tangent(e, k);
    // Parallel transport: the previous normal projected onto the new section plane.
    if (k == 0) {
      normal = any_perpendicular(t);
    } else {
      const Vec3d p = normal - dot(normal, t) * t;
      normal = length(p) > 1e-6 ? normalize(p) : any_perpendicular(t);
    }
    const Vec3d binormal = cross(t, normal);
    Sample& s = e.samples[k];
    s.q1 = std::cos(angle[k]) * normal + std::sin(angle[k]) * binormal;
    s.q2 = cross(t, s.q1);
    s.r1 = r1[k];
    s.r2 = r2[k];
    s.sigma = double(k) / double(n - 1);
  }
  return e;
}

Element straight_tube(std::uint64_t id, double length, double r1, double r2, int samples) {
  std::vector<Vec3d> c(samples);
  for (int k = 0; k < samples; ++k) c[k] = {length * k / (samples - 1), 0, 0};
  Element e =
      element_along(id, c, std::vector<double>(samples, 0.0), std::vector<double>(samples, r1), std::vector<double>(samples, r2));
  // Axes along y and z exactly, whatever frame the transport picked.
  for (Sample& s : e.samples) {
    s.q1 = {0, 1, 0};
    s.q2 = {0, 0, 1};
  }
  return e;
}

Element helix(std::uint64_t id, double R, double pitch, double turns, double r1, double r2, double section_turns, int samples) {
  std::vector<Vec3d> c(samples);
  std::vector<double> a(samples), ra(samples, r1), rb(samples, r2);
  for (int k = 0; k < samples; ++k) {
    const double u = double(k) / (samples - 1);
    const double phi = 2 * kPi * turns * u;
    c[k] = {R * std::cos(phi), R * std::sin(phi), pitch * turns * u};
    a[k] = 2 * kPi * section_turns * u;
  }
  return element_along(id, c, a, ra, rb);
}

Element torus(std::uint64_t id, double R, double r, int samples) {
  std::vector<Vec3d> c(samples);
  for (int k = 0; k < samples; ++k) {
    const double phi = 2 * kPi * k / (samples - 1);
    c[k] = {R * std::cos(phi), R * std::sin(phi), 0};
  }
  return element_along(id, c, std::vector<double>(samples, 0.0), std::vector<double>(samples, r),
                       std::vector<double>(samples, r));
}

DataSet random_population(int count, std::uint64_t seed, double extent) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0, 1);
  std::normal_distribution<double> gauss(0, 1);
  DataSet d;
  // The box the population is drawn in (walks start in its middle and may wander out), given as a
  // field's domain is.
  d.metadata =
      nlohmann::json{
          {"scene", "population"}, {"seed", seed}, {"domain", {{"lo", {0.0, 0.0, 0.0}}, {"hi", {extent, extent, extent}}}}}
          .dump();
  for (int i = 0; i < count; ++i) {
    // A smooth random walk: the direction turns a little each step.
    const int n = 6 + int(uni(rng) * 14);
    const double step = 1.5 + 3 * uni(rng);
    Vec3d dir = normalize(Vec3d{gauss(rng), gauss(rng), gauss(rng)});
    Vec3d p{extent * (0.15 + 0.7 * uni(rng)), extent * (0.15 + 0.7 * uni(rng)), extent * (0.15 + 0.7 * uni(rng))};
    const double r_peak = 0.8 + 2.5 * uni(rng);
    const double ecc = 1 + 2 * uni(rng);
    const double twist = (uni(rng) - 0.5) * kPi;
    std::vector<Vec3d> c(n);
    std::vector<double> a(n), r1(n), r2(n);
    for (int k = 0; k < n; ++k) {
      c[k] = p;
      const double sigma = double(k) / (n - 1);
      // DE-like profile: thin at the extrema (never exactly 0 here), widest in between.
      const double profile = 0.08 + std::sin(kPi * sigma);
      r1[k] = r_peak * profile;
      r2[k] = r_peak * profile / ecc;
      a[k] = twist * sigma;
      dir = normalize(dir + 0.35 * Vec3d{gauss(rng), gauss(rng), gauss(rng)});
      p += step * dir;
    }
    Element e = element_along(std::uint64_t(1000 + i), c, a, r1, r2);
    e.phi_min = -1 - uni(rng);
    e.phi_max = 1 + uni(rng);
    d.elements.push_back(std::move(e));
  }
  return d;
}

const std::vector<std::string>& demo_scene_names() {
  static const std::vector<std::string> names = {"straight", "helix", "torus", "population"};
  return names;
}

DataSet demo_scene(const std::string& name, std::uint64_t seed) {
  DataSet d;
  if (name == "straight") {
    d.elements.push_back(straight_tube(1, 40, 3, 1.5, 9));
  } else if (name == "helix") {
    d.elements.push_back(helix(1, 12, 10, 3, 2.5, 1.0, 3, 61));
  } else if (name == "torus") {
    d.elements.push_back(torus(1, 16, 3, 49));
  } else if (name == "population") {
    return random_population(200, seed);
  } else {
    throw std::invalid_argument("unknown demo scene '" + name + "' (known: straight, helix, torus, population)");
  }
  d.metadata = nlohmann::json{{"scene", name}}.dump();
  return d;
}

}  // namespace de
