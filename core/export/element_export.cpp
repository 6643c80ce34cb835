#include "core/export/element_export.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace de {

namespace {

VtkArray reals(const char* name, int components = 1) { return {name, components, false, {}, {}}; }
VtkArray integers(const char* name) { return {name, 1, true, {}, {}}; }

}  // namespace

VtkPolyData centre_lines(const std::vector<const Element*>& elements) {
  VtkPolyData d;
  VtkArray r1 = reals("r1"), r2 = reals("r2"), q1 = reals("q1", 3), q2 = reals("q2", 3), sigma = reals("sigma"),
           phi = reals("phi"), id = integers("element_id");
  VtkArray cell_id = integers("element_id");
  for (const Element* e : elements) {
    for (const Sample& s : e->samples) {
      d.line_connectivity.push_back(std::int64_t(d.points.size()));
      d.points.push_back({s.c.x, s.c.y, s.c.z});
      r1.reals.push_back(s.r1);
      r2.reals.push_back(s.r2);
      q1.reals.insert(q1.reals.end(), {s.q1.x, s.q1.y, s.q1.z});
      q2.reals.insert(q2.reals.end(), {s.q2.x, s.q2.y, s.q2.z});
      sigma.reals.push_back(s.sigma);
      phi.reals.push_back(e->phi_min + s.sigma * (e->phi_max - e->phi_min));
      id.integers.push_back(std::int64_t(e->id));
    }
    d.line_offsets.push_back(std::int64_t(d.line_connectivity.size()));
    cell_id.integers.push_back(std::int64_t(e->id));
  }
  d.point_data = {r1, r2, q1, q2, sigma, phi, id};
  d.cell_data = {cell_id};
  return d;
}

VtkPolyData tubelet_surfaces(const std::vector<const Element*>& elements, const SurfaceSettings& s) {
  if (s.ring_points < 3 || s.ring_points > kMaxRingPoints)
    throw std::invalid_argument("ring points must be 3 to " + std::to_string(kMaxRingPoints));
  if (s.rings_per_tubelet < 2 || s.rings_per_tubelet > kMaxRingsPerTubelet)
    throw std::invalid_argument("rings per tubelet must be 2 to " + std::to_string(kMaxRingsPerTubelet));
  VtkPolyData d;
  VtkArray point_id = integers("element_id"), cell_id = integers("element_id"), segment = integers("segment");
  const int n = s.ring_points, rings = s.rings_per_tubelet;
  std::vector<Tubelet> tubelets;
  for (std::size_t i = 0; i < elements.size(); ++i) {
    tubelets.clear();
    append_tubelets(*elements[i], std::uint32_t(i), s.tubelets, tubelets);
    const std::int64_t id = std::int64_t(elements[i]->id);
    const bool gap = s.tubelets.joints == JointMode::gap;
    for (std::size_t j = 0; j < tubelets.size(); ++j) {
      const Tubelet& tb = tubelets[j];
      const std::int64_t first = std::int64_t(d.points.size());
      // Inner faces are closed too (they close any crack between neighbours when rendering),
      // but only the element's ends show, and in gap mode every segment's.
      const bool starts = j == 0 || (gap && tubelets[j - 1].segment != tb.segment);
      const bool ends = j + 1 == tubelets.size() || (gap && tubelets[j + 1].segment != tb.segment);
      for (int r = 0; r < rings; ++r) {
        const double f = double(r) / double(rings - 1);
        for (int k = 0; k < n; ++k) {
          // The section's boundary in direction θ: w = ρ(θ)(cos θ, sin θ), ρ = 1/√(uᵀ M u).
          const double theta = 2 * std::numbers::pi * k / n, cx = std::cos(theta), cy = std::sin(theta);
          // Inner rings are spread over the slab; the end rings lie on the clip planes, where v
          // depends on w and the section on v: three rounds of that fixed point are plenty.
          double v = tb.vmin + f * (tb.vmax - tb.vmin), wx = 0, wy = 0;
          const bool at_start = r == 0, at_end = r == rings - 1;
          if (at_start) v = std::max(double(tb.vmin), double(tb.start.offset));
          if (at_end) v = std::min(double(tb.vmax), double(tb.end.offset));
          for (int round = 0; round < ((at_start || at_end) ? 3 : 1); ++round) {
            const Sym2<double> m = tb.section(std::clamp(v, 0.0, double(tb.length)));
            const double rho = 1 / std::sqrt(m.quad(cx, cy));
            wx = rho * cx;
            wy = rho * cy;
            if (at_start) v = std::max(double(tb.vmin), tb.start.v_at(wx, wy));
            if (at_end) v = std::min(double(tb.vmax), tb.end.v_at(wx, wy));
          }
          const Vec3d p = Vec3d(tb.c0) + v * Vec3d(tb.t) + wx * Vec3d(tb.u1) + wy * Vec3d(tb.u2);
          d.points.push_back({p.x, p.y, p.z});
          point_id.integers.push_back(id);
        }
      }
      // Closed element ends: the end ring as one polygon.
      for (const auto& [cap, ring] : {std::pair{Tubelet::kCapAtMin, 0}, std::pair{Tubelet::kCapAtMax, rings - 1}}) {
        if (!(tb.caps & cap) || !(ring == 0 ? starts : ends)) continue;
        for (int k = 0; k < n; ++k) d.poly_connectivity.push_back(first + std::int64_t(ring) * n + (ring == 0 ? n - 1 - k : k));
        d.poly_offsets.push_back(std::int64_t(d.poly_connectivity.size()));
        cell_id.integers.push_back(id);
        segment.integers.push_back(std::int64_t(tb.segment));
      }
      // Two triangles for each quad between consecutive rings.
      for (int r = 0; r + 1 < rings; ++r)
        for (int k = 0; k < n; ++k) {
          const std::int64_t a = first + r * n + k, b = first + r * n + (k + 1) % n, c = a + n, e = b + n;
          for (const std::int64_t tri : {a, b, e, a, e, c}) d.poly_connectivity.push_back(tri);
          d.poly_offsets.push_back(std::int64_t(d.poly_connectivity.size()) - 3);
          d.poly_offsets.push_back(std::int64_t(d.poly_connectivity.size()));
          cell_id.integers.insert(cell_id.integers.end(), {id, id});
          segment.integers.insert(segment.integers.end(), {std::int64_t(tb.segment), std::int64_t(tb.segment)});
        }
    }
  }
  d.point_data = {point_id};
  d.cell_data = {cell_id, segment};
  return d;
}

}  // namespace de
