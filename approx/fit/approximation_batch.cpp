#include "approx/fit/approximation_batch.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>
#include <sstream>
#include <type_traits>

#include "core/geometry/dee_file.h"
#include "core/util/quantile.h"

namespace de {

namespace {

constexpr std::size_t kBatch = 64;  // elements in memory at once
constexpr std::size_t kProblemsKept = 5;

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// One element at every δ_e: its approximations, their metrics and times, or why it failed.
struct ElementWork {
  std::vector<std::optional<Element>> made;
  std::vector<ElementMetrics> measured;
  std::vector<double> took;
  std::string error;
  std::uint64_t points = 0;
};

ElementWork approximate_one(const TrajectoryFile& file, std::size_t e, const BatchSettings& s, double cell) {
  const StoredElement& se = file.elements()[e];
  const std::vector<Trajectory> t = file.load(e);
  ElementWork w;
  w.made.resize(s.deltas.size());
  w.measured.resize(s.deltas.size());
  w.took.assign(s.deltas.size(), 0.0);
  for (const Trajectory& tr : t) w.points += tr.size();
  std::vector<Vec3d> centre;  // the dense isopoint centre, the same for every δ_e
  for (std::size_t d = 0; d < s.deltas.size(); ++d) {
    ApproximationSettings a = s.base;
    a.delta_e = s.deltas[d];
    a.cell = cell;
    try {
      const auto a0 = std::chrono::steady_clock::now();
      w.made[d] = approximate_element(t, se.id, se.phi_min, se.phi_max, a).element;
      w.took[d] = seconds_since(a0);
      w.made[d]->grid_points = se.grid_points;
      if (s.metrics) {
        if (centre.empty()) centre = dense_centre(t, *w.made[d]);
        w.measured[d] = measure_element(t, *w.made[d], centre);
      }
    } catch (const ApproximationError& err) {
      w.error = err.what();
    }
  }
  return w;
}

// ElementWork as bytes, for the rank that writes (approximate_file over ranks).
template <class T>
void put(Bytes& out, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof v);
}
template <class T>
void put_vector(Bytes& out, const std::vector<T>& v) {
  put(out, std::uint64_t(v.size()));
  const Bytes b = bytes_of(v);
  out.insert(out.end(), b.begin(), b.end());
}

void pack_work(Bytes& out, const ElementWork& w) {
  put(out, w.points);
  put_vector(out, std::vector<char>(w.error.begin(), w.error.end()));
  put_vector(out, w.took);
  for (std::size_t d = 0; d < w.made.size(); ++d) {
    put(out, std::uint8_t(w.made[d].has_value()));
    if (w.made[d]) {
      const Element& e = *w.made[d];
      put(out, e.id);
      put(out, e.phi_min);
      put(out, e.phi_max);
      put(out, e.grid_points);
      put_vector(out, e.samples);
    }
    const ElementMetrics& m = w.measured[d];
    put(out, m.centre_error_max);
    put(out, m.centre_error_mean);
    put(out, m.coverage);
    put(out, m.surface_distance_p50);
    put(out, m.surface_distance_p95);
    put(out, std::uint64_t(m.points));
    put(out, std::uint64_t(m.ellipses));
    put_vector(out, m.scale_to_cover);
  }
}

// Reads pack_work's records (a message of this program: short is a bug).
class WorkReader {
 public:
  explicit WorkReader(const Bytes& b) : b_(b) {}
  bool done() const { return at_ == b_.size(); }
  ElementWork next(std::size_t deltas) {
    ElementWork w;
    w.points = get<std::uint64_t>();
    const auto error = get_vector<char>();
    w.error.assign(error.begin(), error.end());
    w.took = get_vector<double>();
    w.made.resize(deltas);
    w.measured.resize(deltas);
    for (std::size_t d = 0; d < deltas; ++d) {
      if (get<std::uint8_t>()) {
        Element e;
        e.id = get<std::uint64_t>();
        e.phi_min = get<double>();
        e.phi_max = get<double>();
        e.grid_points = get<std::uint64_t>();
        e.samples = get_vector<Sample>();
        w.made[d] = std::move(e);
      }
      ElementMetrics& m = w.measured[d];
      m.centre_error_max = get<double>();
      m.centre_error_mean = get<double>();
      m.coverage = get<double>();
      m.surface_distance_p50 = get<double>();
      m.surface_distance_p95 = get<double>();
      m.points = std::size_t(get<std::uint64_t>());
      m.ellipses = std::size_t(get<std::uint64_t>());
      m.scale_to_cover = get_vector<float>();
    }
    return w;
  }

 private:
  void take(void* out, std::size_t bytes) {
    if (bytes > b_.size() - at_) throw std::logic_error("approximation: a work message ends early");
    if (bytes) std::memcpy(out, b_.data() + at_, bytes);
    at_ += bytes;
  }
  template <class T>
  T get() {
    T v;
    take(&v, sizeof v);
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (b_.size() - at_) / sizeof(T)) throw std::logic_error("approximation: a work message ends early");
    std::vector<T> v(static_cast<std::size_t>(n));
    take(v.data(), v.size() * sizeof(T));
    return v;
  }
  const Bytes& b_;
  std::size_t at_ = 0;
};

void add_to_totals(OutputTotals& o, const ElementMetrics& m, double seconds) {
  o.approximation_seconds += seconds;
  o.centre_error_max = std::max(o.centre_error_max, m.centre_error_max);
  o.centre_error_mean_sum += m.centre_error_mean;
  o.surface_p50_sum += m.surface_distance_p50;
  o.surface_p95_sum += m.surface_distance_p95;
  o.points_inside += m.coverage * double(m.points);
  o.points += double(m.points);
  o.scale_to_cover.insert(o.scale_to_cover.end(), m.scale_to_cover.begin(), m.scale_to_cover.end());
}

}  // namespace

std::string output_for(const std::string& pattern, double delta) {
  std::ostringstream d;
  d << delta;
  const auto at = pattern.find("{delta}");
  return at == std::string::npos ? pattern : pattern.substr(0, at) + d.str() + pattern.substr(at + 7);
}

AxisBox field_domain(const TrajectoryFile& file) {
  const double short_by = file.periodic() ? 0 : 1;  // a field that does not wrap ends at its last point
  const auto& n = file.dims();
  const Vec3d& h = file.spacing();
  return {{0, 0, 0}, {(n[0] - short_by) * h.x, (n[1] - short_by) * h.y, (n[2] - short_by) * h.z}};
}

std::string approximation_metadata(const std::string& source, double delta, const ApproximationSettings& s,
                                   const FieldScales& scales, const std::optional<AxisBox>& domain) {
  nlohmann::json m{{"source", source},
                   {"delta_e", delta},
                   {"orientation_continuity", s.orientation_continuity},
                   {"radius_scale", s.radius_scale},
                   {"min_radius", s.min_radius}};
  // Only calibrated files name their sections: a paper-mode file stays byte for byte what it
  // was before the mode existed.
  if (s.sections == SectionRadii::calibrated) {
    m["sections"] = std::string(section_radii_name(s.sections));
    m["section_coverage"] = s.section_coverage;
  }
  if (scales.scalar_taylor_cells > 0) m["taylor_scale_cells"] = scales.scalar_taylor_cells;
  if (scales.velocity_taylor_cells > 0) m["velocity_taylor_scale_cells"] = scales.velocity_taylor_cells;
  if (scales.kolmogorov_cells > 0) m["kolmogorov_scale_cells"] = scales.kolmogorov_cells;
  if (domain)
    m["domain"] = {{"lo", {domain->lo.x, domain->lo.y, domain->lo.z}}, {"hi", {domain->hi.x, domain->hi.y, domain->hi.z}}};
  return m.dump();
}

BatchResult approximate_file(const TrajectoryFile& file, const BatchSettings& s, const std::function<void(double)>& progress) {
  return approximate_file(Communicator::self(), file, s, progress);
}

BatchResult approximate_file(const Communicator& comm, const TrajectoryFile& file, const BatchSettings& s,
                             const std::function<void(double)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const bool writes = comm.rank() == 0;
  BatchResult r;
  r.source = file.path();
  r.cell = std::min({file.spacing().x, file.spacing().y, file.spacing().z});
  r.radius_scale = s.base.radius_scale;
  r.sections = s.base.sections;
  r.section_coverage = s.base.section_coverage;
  // Rank 0's failures (the disk, a path) are told to all at the next agree(), so that no rank
  // waits for a rank that has given up; the writers' destructors remove their temporary files.
  std::vector<std::unique_ptr<DeeWriter>> writers;
  DeferredFailure failure;
  auto on_writers = [&](auto&& act) {
    if (!writes) return;
    failure.attempt(act);
    if (failure.failed()) writers.clear();
  };
  for (double d : s.deltas) {
    OutputTotals o;
    o.delta_e = d;
    o.file = output_for(s.output_pattern, d);
    on_writers([&] {
      writers.push_back(std::make_unique<DeeWriter>(
          o.file, r.cell, approximation_metadata(r.source, d, s.base, file.scales(), field_domain(file))));
    });
    r.outputs.push_back(std::move(o));
  }
  failure.agree(comm);
  const std::size_t E = file.elements().size(), ranks = std::size_t(comm.size());
  const std::size_t batch = kBatch * ranks;
  tbb::task_arena arena(s.threads > 0 ? s.threads : tbb::task_arena::automatic);
  for (std::size_t first = 0; first < E; first += batch) {
    const std::size_t last = std::min(E, first + batch);
    // Rank q approximates every ranks-th element of the batch from the q-th on.
    std::vector<std::size_t> mine;
    for (std::size_t e = first + std::size_t(comm.rank()); e < last; e += ranks) mine.push_back(e);
    std::vector<ElementWork> work(mine.size());
    arena.execute([&] {
      tbb::parallel_for(std::size_t(0), mine.size(), [&](std::size_t n) { work[n] = approximate_one(file, mine[n], s, r.cell); });
    });
    std::vector<Bytes> out(ranks);
    for (const ElementWork& w : work) pack_work(out[0], w);
    const std::vector<Bytes> in = comm.exchange(out);
    // In file order, so the files and rows depend neither on threads nor on ranks.
    std::vector<WorkReader> from(in.begin(), in.end());
    for (std::size_t e = first; writes && e < last; ++e) {
      const ElementWork w = from[(e - first) % ranks].next(s.deltas.size());
      r.trajectory_points += w.points;
      if (!w.error.empty()) {
        ++r.skipped;
        if (r.problems.size() < kProblemsKept) r.problems.push_back(w.error);
        continue;
      }
      for (std::size_t d = 0; d < s.deltas.size(); ++d) {
        OutputTotals& o = r.outputs[d];
        o.ellipses += w.made[d]->samples.size();
        on_writers([&] { writers[d]->add(*w.made[d]); });
        add_to_totals(o, w.measured[d], w.took[d]);
        if (s.metrics) r.rows.push_back({w.made[d]->id, s.deltas[d], w.measured[d], w.took[d]});
      }
    }
    failure.agree(comm);
    if (progress && writes) progress(double(last) / double(E));
  }
  on_writers([&] {
    for (auto& w : writers) w->finish();
    for (OutputTotals& o : r.outputs) o.bytes = std::filesystem::file_size(o.file);
  });
  failure.agree(comm);
  r.elements = E - r.skipped;
  r.seconds = seconds_since(t0);
  return r;
}

nlohmann::json batch_summary(const BatchResult& r, bool metrics) {
  nlohmann::json summary{{"trajectories", r.source},
                         {"elements", r.elements},
                         {"skipped", r.skipped},
                         {"problems", r.problems},
                         {"seconds", r.seconds},
                         {"trajectory_points", r.trajectory_points},
                         {"sections", std::string(section_radii_name(r.sections))},
                         {"outputs", nlohmann::json::array()}};
  if (r.sections == SectionRadii::calibrated) summary["section_coverage"] = r.section_coverage;
  const double kept = double(std::max<std::uint64_t>(1, r.elements));
  const std::uint64_t full = kFullGeometryBytesPerPoint * r.trajectory_points;
  for (const OutputTotals& t : r.outputs) {
    nlohmann::json o{{"delta_e", t.delta_e},
                     {"file", t.file},
                     {"ellipses", t.ellipses},
                     {"bytes", t.bytes},
                     {"bytes_full_geometry", full},
                     {"ratio_to_full", double(full) / double(t.bytes)},
                     {"approximation_seconds_cpu", t.approximation_seconds}};
    if (metrics) {
      o["centre_error_max_cells"] = t.centre_error_max / r.cell;
      o["centre_error_mean_cells"] = t.centre_error_mean_sum / kept / r.cell;
      o["coverage"] = t.points > 0 ? t.points_inside / t.points : 0.0;
      o["surface_distance_p50_cells"] = t.surface_p50_sum / kept / r.cell;
      o["surface_distance_p95_cells"] = t.surface_p95_sum / kept / r.cell;
      // The radius scale k that would make the tubes cover a given fraction of the points;
      // points beyond every tubelet's ends (outside bends, past the extrema) no k can cover.
      std::vector<float> k = t.scale_to_cover;
      const auto reachable = std::size_t(std::count_if(k.begin(), k.end(), [](float x) { return std::isfinite(x); }));
      const double coverable = k.empty() ? 0.0 : double(reachable) / double(k.size());
      o["coverable_fraction"] = coverable;
      nlohmann::json for_coverage = nlohmann::json::object();
      for (double q : {0.25, 0.5, 0.75, 0.9})
        if (q < coverable) for_coverage[std::to_string(q).substr(0, 4)] = quantile(k, q) * r.radius_scale;
      o["radius_scale_for_coverage"] = for_coverage;
    }
    summary["outputs"].push_back(o);
  }
  return summary;
}

std::string element_rows_csv(const BatchResult& r) {
  std::ostringstream csv;
  csv << "element_id,delta_e,ellipses,centre_error_max_cells,centre_error_mean_cells,coverage,"
         "surface_distance_p50_cells,surface_distance_p95_cells,trajectory_points,seconds\n";
  for (const ElementRow& row : r.rows) {
    const ElementMetrics& m = row.metrics;
    csv << row.id << "," << row.delta_e << "," << m.ellipses << "," << m.centre_error_max / r.cell << ","
        << m.centre_error_mean / r.cell << "," << m.coverage << "," << m.surface_distance_p50 / r.cell << ","
        << m.surface_distance_p95 / r.cell << "," << m.points << "," << row.seconds << "\n";
  }
  return csv.str();
}

}  // namespace de
