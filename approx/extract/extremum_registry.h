// The extrema found so far during an extraction: end points within a merge radius (cells,
// minimal image on a periodic grid) of a known extremum are that extremum.
//
// Which end points merge depends on the order they come in (a chain of points each within the
// radius of the next), so the registry is filled in seed order, after the parallel
// trajectories: the result does not depend on the threads. It runs on one thread for every end
// point, so the lookup is a dense grid of bins, each with a list of its extrema. In a
// distributed extraction it passes from rank to rank (seed order is rank order) as its list of
// extrema, which rebuilds it as it was.
#pragma once

#include <cstdint>
#include <vector>

#include "approx/extract/de_extraction.h"
#include "approx/extract/gradient_field.h"

namespace de {

class ExtremumRegistry {
 public:
  ExtremumRegistry(const GridShape& f, double radius);

  // The extremum's id, and its folded position: that of the first end point that reached it.
  std::int32_t find_or_add(const Vec3d& end, bool is_max, Vec3d& canonical);

  // The extrema in a canonical order (minima, then maxima, each by position), and for every id
  // handed out its place in that order. Their values are left 0: φ there is the business of
  // whichever rank holds it.
  std::vector<Extremum> take(std::vector<std::int32_t>& renumber) const;

  // The extrema in the order they were added (ids), and a registry rebuilt from them.
  struct Added {
    Vec3d position;
    std::int32_t is_max;
  };
  std::vector<Added> added() const;
  void add_all(const std::vector<Added>& extrema);

 private:
  int bin(double x, int axis) const;
  std::size_t index(int x, int y, int z) const { return (std::size_t(z) * bins_[1] + y) * bins_[0] + x; }
  bool comes_first(std::int32_t a, std::int32_t b, const Vec3d& w) const;
  int scan_rank(const Vec3d& at, const Vec3d& w) const;
  double distance(const Vec3d& a, const Vec3d& b) const;

  void insert(const Vec3d& w, bool is_max);
  GridShape f_;
  double radius_;
  int bins_[3];          // per axis; the bins of an axis are equal and at least 2 radii wide
  double bin_width_[3];  // cells
  struct Entry {
    Vec3d position;
    bool is_max;
    std::int32_t next;  // the entry before it in its bin, −1
  };
  std::vector<std::int32_t> head_;  // per bin, x fastest: its latest entry, −1
  std::vector<Entry> list_;
};

}  // namespace de
