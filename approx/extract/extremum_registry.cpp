#include "approx/extract/extremum_registry.h"

#include <algorithm>
#include <cmath>

namespace de {

// Each axis of n cells is cut into equal bins at least max(4, 2·radius) wide, so the ball of
// the radius around a point meets at most two of them (neighbours, cyclically on a periodic
// grid). Equal widths matter: a narrower last bin could be skipped by a ball that wraps round.
// At most kMaxBinsPerAxis a side: every rank holds a registry, and bins of the whole grid's
// size would make that memory grow with the grid rather than the rank's slab (8 MB at most;
// on a 2048³ grid bins 16 cells wide). Which extremum an end gets does not depend on the bins.
constexpr int kMaxBinsPerAxis = 128;

ExtremumRegistry::ExtremumRegistry(const GridShape& f, double radius) : f_(f), radius_(radius) {
  const double least = std::max(4.0, 2 * radius);
  std::size_t count = 1;
  for (int a = 0; a < 3; ++a) {
    const double n = f.dims[a];
    bins_[a] = std::clamp(int(n / least), 1, kMaxBinsPerAxis);
    bin_width_[a] = n / bins_[a];
    count *= std::size_t(bins_[a]);
  }
  head_.assign(count, -1);
}

std::int32_t ExtremumRegistry::find_or_add(const Vec3d& end, bool is_max, Vec3d& canonical) {
  const Vec3d w = fold_position(f_, end);
  int near[3][2], count[3];
  for (int a = 0; a < 3; ++a) {
    near[a][0] = bin(w[a] - radius_, a);
    near[a][1] = bin(w[a] + radius_, a);
    count[a] = near[a][1] == near[a][0] ? 1 : 2;
  }
  std::int32_t found = -1;
  for (int z = 0; z < count[2]; ++z)
    for (int y = 0; y < count[1]; ++y)
      for (int x = 0; x < count[0]; ++x)
        for (std::int32_t id = head_[index(near[0][x], near[1][y], near[2][z])]; id >= 0; id = list_[std::size_t(id)].next) {
          const Entry& e = list_[std::size_t(id)];
          if (e.is_max == is_max && distance(e.position, w) < radius_ && (found < 0 || comes_first(id, found, w))) found = id;
        }
  if (found >= 0) {
    canonical = list_[std::size_t(found)].position;
    return found;
  }
  const auto id = std::int32_t(list_.size());
  insert(w, is_max);
  canonical = w;
  return id;
}

void ExtremumRegistry::insert(const Vec3d& w, bool is_max) {
  std::int32_t& head = head_[index(bin(w.x, 0), bin(w.y, 1), bin(w.z, 2))];
  const auto id = std::int32_t(list_.size());
  list_.push_back({w, is_max, head});
  head = id;
}

std::vector<ExtremumRegistry::Added> ExtremumRegistry::added() const {
  std::vector<Added> out;
  out.reserve(list_.size());
  for (const Entry& e : list_) out.push_back({e.position, e.is_max});
  return out;
}

void ExtremumRegistry::add_all(const std::vector<Added>& extrema) {
  for (const Added& e : extrema) insert(e.position, e.is_max != 0);
}

std::vector<Extremum> ExtremumRegistry::take(std::vector<std::int32_t>& renumber) const {
  std::vector<std::int32_t> order(list_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = std::int32_t(i);
  std::sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) {
    const Entry &x = list_[std::size_t(a)], &y = list_[std::size_t(b)];
    if (x.is_max != y.is_max) return y.is_max;
    if (x.position.z != y.position.z) return x.position.z < y.position.z;
    if (x.position.y != y.position.y) return x.position.y < y.position.y;
    return x.position.x < y.position.x;
  });
  renumber.assign(list_.size(), -1);
  std::vector<Extremum> out;
  for (std::int32_t id : order) {
    renumber[std::size_t(id)] = std::int32_t(out.size());
    const Entry& x = list_[std::size_t(id)];
    out.push_back({x.position, 0.0, x.is_max});
  }
  return out;
}

// The bin of coordinate x on an axis: wrapped on a periodic grid, clamped otherwise.
int ExtremumRegistry::bin(double x, int axis) const {
  const double n = f_.dims[axis];
  if (f_.periodic) x -= n * std::floor(x / n);
  else x = std::clamp(x, 0.0, n - 1);
  return std::min(int(x / bin_width_[axis]), bins_[axis] - 1);
}

// Should two extrema be within the radius of w, the one an earlier version took: the first in
// a scan of the unit cells around w's (z, then y, then x from −1 to +1), and within a cell the
// earlier. Kept so that results did not change with the lookup.
bool ExtremumRegistry::comes_first(std::int32_t a, std::int32_t b, const Vec3d& w) const {
  const int ra = scan_rank(list_[std::size_t(a)].position, w), rb = scan_rank(list_[std::size_t(b)].position, w);
  return ra != rb ? ra < rb : a < b;
}

int ExtremumRegistry::scan_rank(const Vec3d& at, const Vec3d& w) const {
  int rank = 0;
  for (int axis = 2; axis >= 0; --axis) {
    const int n = f_.dims[axis], from = int(std::floor(w[axis])), cell = int(std::floor(at[axis]));
    int offset = -1;  // the first of −1, 0, +1 that reaches the cell (wrapped on a periodic grid)
    while (offset < 1 && (f_.periodic ? ((from + offset) % n + n) % n != cell : from + offset != cell)) ++offset;
    rank = 3 * rank + offset + 1;
  }
  return rank;
}

double ExtremumRegistry::distance(const Vec3d& a, const Vec3d& b) const {
  Vec3d d = a - b;
  if (f_.periodic) {
    const auto& n = f_.dims;
    d.x -= n[0] * std::round(d.x / n[0]);
    d.y -= n[1] * std::round(d.y / n[1]);
    d.z -= n[2] * std::round(d.z / n[2]);
  }
  return length(d);
}

}  // namespace de
