// The server's counters, exposed at GET /api/v1/metrics in Prometheus' text format. Counters
// and the render-time histogram are updated by whoever renders; gauges (sessions, cache bytes,
// queue lengths) are read from their owners when the page is made.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "core/render/renderer.h"

namespace de {

enum class FrameKind { interactive = 0, rest = 1, batch = 2 };

class Metrics {
 public:
  // Upper bounds (ms) of the render-time histogram's buckets; +Inf is implied.
  static constexpr std::array<double, 12> kRenderMsBuckets{1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000};

  void frame_rendered(FrameKind kind, double render_ms, const RayCounts& rays);
  void camera_coalesced(std::uint64_t n = 1) { coalesced_ += n; }
  void request(int status);

  struct Gauge {
    std::string name, help;
    std::function<double()> value;
  };
  void add_gauge(Gauge g);

  std::string prometheus_text() const;
  std::uint64_t frames(FrameKind kind) const { return frames_[int(kind)]; }

 private:
  std::array<std::atomic<std::uint64_t>, 3> frames_{};
  std::array<std::atomic<std::uint64_t>, 3> rays_{};  // primary, shadow, ao
  std::atomic<std::uint64_t> coalesced_{0};
  mutable std::mutex lock_;
  std::array<std::uint64_t, kRenderMsBuckets.size() + 1> buckets_{};
  double render_ms_sum_ = 0;
  std::uint64_t render_count_ = 0;
  std::vector<std::pair<int, std::uint64_t>> requests_;  // status → count
  std::vector<Gauge> gauges_;
};

}  // namespace de
