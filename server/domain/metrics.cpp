#include "server/domain/metrics.h"

#include <algorithm>
#include <sstream>

namespace de {

void Metrics::frame_rendered(FrameKind kind, double render_ms, const RayCounts& rays) {
  ++frames_[int(kind)];
  rays_[0] += rays.primary;
  rays_[1] += rays.shadow;
  rays_[2] += rays.ao;
  std::lock_guard<std::mutex> g(lock_);
  const auto b = std::lower_bound(kRenderMsBuckets.begin(), kRenderMsBuckets.end(), render_ms) - kRenderMsBuckets.begin();
  ++buckets_[std::size_t(b)];
  render_ms_sum_ += render_ms;
  ++render_count_;
}

void Metrics::request(int status) {
  std::lock_guard<std::mutex> g(lock_);
  auto it = std::find_if(requests_.begin(), requests_.end(), [&](const auto& p) { return p.first == status; });
  if (it == requests_.end()) requests_.push_back({status, 1});
  else ++it->second;
}

void Metrics::add_gauge(Gauge g) {
  std::lock_guard<std::mutex> l(lock_);
  gauges_.push_back(std::move(g));
}

std::string Metrics::prometheus_text() const {
  std::ostringstream o;
  o.precision(10);
  static const char* kFrameKinds[] = {"interactive", "rest", "batch"};
  static const char* kRayKinds[] = {"primary", "shadow", "ao"};
  o << "# HELP de_frames_total Frames rendered, by what asked for them.\n# TYPE de_frames_total counter\n";
  for (int k = 0; k < 3; ++k) o << "de_frames_total{kind=\"" << kFrameKinds[k] << "\"} " << frames_[k] << "\n";
  o << "# HELP de_rays_total Rays traced, by kind.\n# TYPE de_rays_total counter\n";
  for (int k = 0; k < 3; ++k) o << "de_rays_total{kind=\"" << kRayKinds[k] << "\"} " << rays_[k] << "\n";
  o << "# HELP de_camera_messages_coalesced_total Camera messages replaced by a newer one before being rendered.\n"
       "# TYPE de_camera_messages_coalesced_total counter\n"
    << "de_camera_messages_coalesced_total " << coalesced_ << "\n";
  std::lock_guard<std::mutex> g(lock_);
  o << "# HELP de_render_milliseconds Time to render one frame (all kinds).\n# TYPE de_render_milliseconds histogram\n";
  std::uint64_t cumulative = 0;
  for (std::size_t b = 0; b < kRenderMsBuckets.size(); ++b) {
    cumulative += buckets_[b];
    o << "de_render_milliseconds_bucket{le=\"" << kRenderMsBuckets[b] << "\"} " << cumulative << "\n";
  }
  cumulative += buckets_.back();
  o << "de_render_milliseconds_bucket{le=\"+Inf\"} " << cumulative << "\n"
    << "de_render_milliseconds_sum " << render_ms_sum_ << "\n"
    << "de_render_milliseconds_count " << render_count_ << "\n";
  o << "# HELP de_http_requests_total HTTP requests answered, by status.\n# TYPE de_http_requests_total counter\n";
  auto sorted = requests_;
  std::sort(sorted.begin(), sorted.end());
  for (const auto& [status, n] : sorted) o << "de_http_requests_total{status=\"" << status << "\"} " << n << "\n";
  for (const Gauge& gauge : gauges_)
    o << "# HELP " << gauge.name << " " << gauge.help << "\n# TYPE " << gauge.name << " gauge\n" << gauge.name << " " << gauge.value() << "\n";
  return o.str();
}

}  // namespace de
