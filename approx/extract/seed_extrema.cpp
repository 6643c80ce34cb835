#include "approx/extract/seed_extrema.h"

#include <algorithm>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>

namespace de {

void ImageIndices::assign(std::size_t count) {
  wide_ = false;
  wide_values_ = {};
  narrow_values_.assign(count, kNone);
}

void ImageIndices::set(std::size_t n, std::int32_t index) {
  if (!wide_ && index >= std::int32_t(kNone)) {
    wide_values_.resize(narrow_values_.size());
    for (std::size_t i = 0; i < narrow_values_.size(); ++i) wide_values_[i] = (*this)[i];
    narrow_values_ = {};
    wide_ = true;
  }
  if (wide_) wide_values_[n] = index;
  else narrow_values_[n] = index < 0 ? kNone : std::uint16_t(index);
}

namespace {

// The ends of one direction named as extrema, in seed order (whether or not the grid point's
// other trajectory reached an end, which is not known yet), on the rank's own grid points, with
// the registry as the ranks before it left it: per grid point the index of its image. Merged
// trajectories copy their end, so runs of grid points share one: the registry would answer an
// end the same as the one before it (nothing was added in between but that answer).
void name_ends(const GridShape& f, const std::vector<PointEnd>& ends, bool is_max, ExtremumRegistry& registry,
               ImageIndices& images_of, std::vector<ExtremumImage>& images) {
  images_of.assign(ends.size());
  images.clear();
  std::map<ExtremumImage, std::int32_t> index;
  Vec3f last_end;
  std::int32_t last_id = -1, last_image = -1;
  Vec3d last_canonical;
  ExtremumImage last_seen;
  for (std::size_t n = 0; n < ends.size(); ++n) {
    if (!ends[n].reached()) continue;
    if (last_id < 0 || !(last_end == ends[n].at)) {
      last_end = ends[n].at;
      last_id = registry.find_or_add(Vec3d(last_end), is_max, last_canonical);
    }
    const auto k = periods_of(f, Vec3d(ends[n].at), last_canonical);
    for (int axis = 0; axis < 3; ++axis)
      if (k[axis] < INT16_MIN || k[axis] > INT16_MAX)
        throw std::runtime_error("extraction: a trajectory ended " + std::to_string(k[axis]) + " periods from its grid point");
    const ExtremumImage image{last_id, {std::int16_t(k[0]), std::int16_t(k[1]), std::int16_t(k[2])}};
    if (last_image < 0 || image != last_seen) {
      last_seen = image;
      last_image = index.try_emplace(image, std::int32_t(images.size())).first->second;
      if (std::size_t(last_image) == images.size()) images.push_back(image);
    }
    images_of.set(n, last_image);
  }
}

// The registry of one kind passes from rank to rank in seed order; the last rank's is everyone's.
std::vector<ExtremumRegistry::Added> name_in_rank_order(const Communicator& comm, const GridShape& f, double radius,
                                                        const std::vector<PointEnd>& ends, bool is_max, ImageIndices& images_of,
                                                        std::vector<ExtremumImage>& images) {
  ExtremumRegistry registry(f, radius);
  const int rank = comm.rank(), last = comm.size() - 1;
  if (rank > 0) registry.add_all(values_of<ExtremumRegistry::Added>(comm.receive(rank - 1)));
  name_ends(f, ends, is_max, registry, images_of, images);
  const Bytes mine = bytes_of(registry.added());
  if (rank < last) comm.send(rank + 1, mine);
  return values_of<ExtremumRegistry::Added>(comm.broadcast(mine, last));
}

}  // namespace

SeedExtrema find_seed_extrema(const Communicator& comm, std::shared_ptr<const GradientField> g, const SlabDecomposition& slabs,
                              const ExtractionSettings& s) {
  if (slabs.ranks() != comm.size()) throw std::invalid_argument("extraction: the slabs are not one per rank");
  if (comm.size() > 1 && !(s.trajectory.step > 0 && s.trajectory.step <= 0.5))
    throw std::invalid_argument("extraction: a distributed run needs RK4 steps of at most half a cell (the ghost planes)");
  const GridShape f = g->field();
  SeedExtrema out;
  std::function<void(double)> half[2];
  if (s.progress && comm.rank() == 0)
    for (int h = 0; h < 2; ++h) half[h] = [&s, h](double fraction) { s.progress(0.5 * (h + fraction)); };

  {
    const std::vector<PointEnd> down = trace_all_grid_points(comm, *g, slabs, s, -1, out.counts, half[0]);
    out.minima = name_in_rank_order(comm, f, s.merge_radius, down, false, out.min, out.min_images);
  }
  {
    const std::vector<PointEnd> up = trace_all_grid_points(comm, *g, slabs, s, +1, out.counts, half[1]);
    g.reset();
    out.maxima = name_in_rank_order(comm, f, s.merge_radius, up, true, out.max, out.max_images);
  }
  // try_lock may skip the last chunk's report; the bar must still end at 100%.
  if (s.progress && comm.rank() == 0) s.progress(1.0);
  for (std::size_t n = 0; n < out.min.size(); ++n)
    if (out.min[n] < 0 || out.max[n] < 0) {
      out.min.set(n, -1);
      out.max.set(n, -1);
    }
  return out;
}

}  // namespace de
