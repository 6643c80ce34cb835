#include "approx/extract/gradient_field.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace de {

GradientField::GradientField(const ScalarField& f) : GradientField(block_of(f, 0, f.dims[2]), 0, f.dims[2]) {}

GradientField::GradientField(FieldBlock phi, int first, int planes) : phi_(std::move(phi)), first_(first), planes_(planes) {
  const GridShape& f = phi_.shape;
  const int n[3] = {f.dims[0], f.dims[1], f.dims[2]};
  const double h[3] = {f.spacing.x, f.spacing.y, f.spacing.z};
  if (planes < 1 || planes > n[2] || (!f.periodic && (first < 0 || first + planes > n[2])))
    throw std::invalid_argument("GradientField: planes " + std::to_string(first) + " .. " + std::to_string(first + planes - 1) +
                                " are not in a field of " + std::to_string(n[2]));
  g_.resize(3 * f.plane_size() * std::size_t(planes));
  for (int s = 0; s < planes; ++s)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const int k = ((first + s) % n[2] + n[2]) % n[2];
        const int at[3] = {i, j, k};
        float* out = &g_[3 * (std::size_t(i) + std::size_t(n[0]) * (std::size_t(j) + std::size_t(n[1]) * s))];
        for (int a = 0; a < 3; ++a) {
          int lo[3] = {i, j, k}, hi[3] = {i, j, k};
          double span = 2 * h[a];
          if (f.periodic) {
            lo[a] = (at[a] + n[a] - 1) % n[a];
            hi[a] = (at[a] + 1) % n[a];
          } else {
            lo[a] = std::max(at[a] - 1, 0);
            hi[a] = std::min(at[a] + 1, n[a] - 1);
            span = (hi[a] - lo[a]) * h[a];
          }
          if (phi_.slot(hi[2]) < 0 || phi_.slot(lo[2]) < 0)
            throw std::invalid_argument("GradientField: the block of planes " + std::to_string(phi_.first) + " .. " +
                                        std::to_string(phi_.first + phi_.planes - 1) + " lacks plane " +
                                        std::to_string(phi_.slot(hi[2]) < 0 ? hi[2] : lo[2]) + " for the gradient");
          out[a] = float((phi_.at(hi[0], hi[1], hi[2]) - phi_.at(lo[0], lo[1], lo[2])) / span);
        }
      }
}

void GradientField::outside_held_planes(int plane) const {
  throw std::logic_error("GradientField: asked about plane " + std::to_string(plane) + ", it holds planes " +
                         std::to_string(first_) + " .. " + std::to_string(first_ + planes_ - 1));
}

Vec3d fold_position(const GridShape& f, const Vec3d& p) {
  Vec3d q = p;
  for (int a = 0; a < 3; ++a) {
    const double n = f.dims[a];
    double& c = a == 0 ? q.x : (a == 1 ? q.y : q.z);
    if (f.periodic) c -= n * std::floor(c / n);
    else c = std::clamp(c, 0.0, n - 1);
  }
  return q;
}

double GradientField::value(const Vec3d& p) const {
  const Cell c = locate(p);
  auto v = [&](int i, int j, int k) { return phi_.at(i, j, k); };
  const double x00 = v(c.i0, c.j0, c.k0) + c.fx * (v(c.i1, c.j0, c.k0) - v(c.i0, c.j0, c.k0));
  const double x10 = v(c.i0, c.j1, c.k0) + c.fx * (v(c.i1, c.j1, c.k0) - v(c.i0, c.j1, c.k0));
  const double x01 = v(c.i0, c.j0, c.k1) + c.fx * (v(c.i1, c.j0, c.k1) - v(c.i0, c.j0, c.k1));
  const double x11 = v(c.i0, c.j1, c.k1) + c.fx * (v(c.i1, c.j1, c.k1) - v(c.i0, c.j1, c.k1));
  const double y0 = x00 + c.fy * (x10 - x00), y1 = x01 + c.fy * (x11 - x01);
  return y0 + c.fz * (y1 - y0);
}

Vec3d GradientField::gradient(const Vec3d& p) const {
  const Cell c = locate(p);
  Corners g;
  gather(c, g);
  return blend(c, g);
}

}  // namespace de
