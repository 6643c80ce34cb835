#include "approx/extract/trajectory_handoff.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>

namespace de {

namespace {

// One message from a rank to another: the walkers it hands over, the ends it sends home, and
// their paths (a length each, then the points).
struct Parcel {
  std::vector<Walker> walkers;
  std::vector<std::vector<Vec3d>> walker_paths;
  std::vector<WalkEnd> ends;
  std::vector<std::vector<Vec3d>> end_paths;
};

void put(Bytes& out, const void* data, std::size_t bytes) {
  const auto* p = static_cast<const std::byte*>(data);
  out.insert(out.end(), p, p + bytes);
}

template <class T>
void put_all(Bytes& out, const std::vector<T>& v) {
  const std::uint64_t n = v.size();
  put(out, &n, sizeof n);
  if (n) put(out, v.data(), n * sizeof(T));
}

void put_paths(Bytes& out, const std::vector<std::vector<Vec3d>>& paths) {
  std::vector<std::uint32_t> sizes;
  for (const auto& p : paths) sizes.push_back(std::uint32_t(p.size()));
  put_all(out, sizes);
  for (const auto& p : paths)
    if (!p.empty()) put(out, p.data(), p.size() * sizeof(Vec3d));
}

Bytes pack(const Parcel& p) {
  Bytes out;
  put_all(out, p.walkers);
  put_paths(out, p.walker_paths);
  put_all(out, p.ends);
  put_paths(out, p.end_paths);
  return out;
}

// Reads what pack() wrote; a message from another rank of this program, so a short one is a
// bug, not bad input.
class Reader {
 public:
  explicit Reader(const Bytes& b) : b_(b) {}
  void get(void* out, std::size_t bytes) {
    if (bytes > b_.size() - at_) throw std::logic_error("trajectory hand-off: a message ends early");
    if (bytes) std::memcpy(out, b_.data() + at_, bytes);
    at_ += bytes;
  }
  template <class T>
  std::vector<T> get_all() {
    std::uint64_t n = 0;
    get(&n, sizeof n);
    if (n > (b_.size() - at_) / sizeof(T)) throw std::logic_error("trajectory hand-off: a message ends early");
    std::vector<T> v(static_cast<std::size_t>(n));
    get(v.data(), v.size() * sizeof(T));
    return v;
  }
  std::vector<std::vector<Vec3d>> get_paths() {
    std::vector<std::vector<Vec3d>> out;
    for (std::uint32_t n : get_all<std::uint32_t>()) {
      std::vector<Vec3d> p(n);
      get(p.data(), p.size() * sizeof(Vec3d));
      out.push_back(std::move(p));
    }
    return out;
  }

 private:
  const Bytes& b_;
  std::size_t at_ = 0;
};

Parcel unpack(const Bytes& b) {
  Reader r(b);
  Parcel p;
  p.walkers = r.get_all<Walker>();
  p.walker_paths = r.get_paths();
  p.ends = r.get_all<WalkEnd>();
  p.end_paths = r.get_paths();
  return p;
}

}  // namespace

HandoffRounds::HandoffRounds(const Communicator& comm, const GradientField& g, const SlabDecomposition& slabs,
                             const TrajectorySettings& s, bool paths, double spacing, std::size_t max_walkers)
    : comm_(comm), g_(g), slabs_(slabs), s_(s), paths_(paths), spacing_(spacing),
      max_walkers_(std::max<std::size_t>(1, max_walkers)) {}

void HandoffRounds::walk(std::vector<Walker> walkers, const KnownEnds* known_down, const KnownEnds* known_up, const Ended& ended,
                         const std::function<void(std::uint64_t)>& stepped) {
  std::size_t at = 0;
  walk([&](Walker& w) { return at < walkers.size() ? (w = walkers[at++], true) : false; }, known_down, known_up, ended, stepped);
}

void HandoffRounds::walk(const Starts& next, const KnownEnds* known_down, const KnownEnds* known_up, const Ended& ended,
                         const std::function<void(std::uint64_t)>& stepped) {
  const GridShape& f = g_.field();
  const OwnedPlanes own = slabs_.owned(comm_.rank());
  const std::size_t ranks = std::size_t(comm_.size());
  std::vector<Walker> walkers;
  std::vector<std::vector<Vec3d>> paths;
  bool more = true;  // `next` may have walkers yet
  std::atomic<std::uint64_t> done{0};
  for (;;) {
    // New walkers up to the bound (those handed over count too).
    for (Walker w; more && walkers.size() < max_walkers_;) {
      more = next(w);
      if (!more) break;
      walkers.push_back(w);
      if (paths_) paths.emplace_back();
    }
    // Every walker on until it ends or leaves, in parallel.
    std::vector<TrajectoryEnd> ends(walkers.size());
    std::vector<std::uint8_t> finished(walkers.size(), 0);
    std::mutex report;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, walkers.size(), 64), [&](const tbb::blocked_range<std::size_t>& r) {
      std::uint64_t here = 0;
      for (std::size_t n = r.begin(); n != r.end(); ++n) {
        Walker& w = walkers[n];
        const KnownEnds* known = w.state.direction > 0 ? known_up : known_down;
        finished[n] = continue_trajectory(g_, s_, known, own, w.state, ends[n], paths_ ? &paths[n] : nullptr, spacing_);
        here += finished[n];
      }
      const std::uint64_t now = done += here;
      if (stepped && report.try_lock()) {
        stepped(now);
        report.unlock();
      }
    });
    // Sorted into what leaves for which rank and what ended for which seed's rank.
    std::vector<Parcel> out(ranks);
    for (std::size_t n = 0; n < walkers.size(); ++n) {
      Walker& w = walkers[n];
      std::vector<Vec3d> path = paths_ ? std::move(paths[n]) : std::vector<Vec3d>{};
      if (!finished[n]) {
        ++w.hops;
        Parcel& p = out[std::size_t(slabs_.owner(plane_of(f, w.state.p.z)))];
        p.walkers.push_back(w);
        if (paths_) p.walker_paths.push_back(std::move(path));
        ++counts_.handoffs;
        continue;
      }
      ++counts_.ended;
      counts_.steps += std::uint64_t(ends[n].steps);
      counts_.merged += ends[n].merged;
      counts_.most_hops = std::max<std::uint64_t>(counts_.most_hops, w.hops);
      const WalkEnd e{w.seed, w.tag, w.state.direction, ends[n]};
      const int home = slabs_.owner(int(w.seed / f.plane_size()));
      if (home == comm_.rank()) {
        ended(e, std::move(path));
        continue;
      }
      Parcel& p = out[std::size_t(home)];
      p.ends.push_back(e);
      if (paths_) p.end_paths.push_back(std::move(path));
    }
    std::vector<Bytes> messages(ranks);
    for (std::size_t r = 0; r < ranks; ++r) {
      messages[r] = pack(out[r]);
      if (int(r) != comm_.rank()) counts_.bytes_sent += messages[r].size();
    }
    out.clear();
    walkers.clear();
    paths.clear();
    for (const Bytes& m : comm_.exchange(messages)) {
      Parcel p = unpack(m);
      for (std::size_t n = 0; n < p.walkers.size(); ++n) {
        walkers.push_back(p.walkers[n]);
        if (paths_) paths.push_back(std::move(p.walker_paths[n]));
      }
      for (std::size_t n = 0; n < p.ends.size(); ++n) ended(p.ends[n], paths_ ? std::move(p.end_paths[n]) : std::vector<Vec3d>{});
    }
    ++counts_.rounds;
    if (comm_.sum(walkers.size() + (more ? 1 : 0)) == 0) return;
  }
}

}  // namespace de
