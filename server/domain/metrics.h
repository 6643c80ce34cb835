// The server's metrics, exposed at GET /api/v1/metrics in Prometheus' text format, kept and
// written by prometheus-cpp. Counts of what renders (frames, rays, coalesced cameras, answered
// requests) are counters and the render time a histogram, updated by whoever renders; values
// their owners keep (sessions, cache bytes, queue lengths; scene builds and evictions, which
// only grow) are read from them when the page is made.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/render/renderer.h"

namespace prometheus {
class Counter;
class Histogram;
class Registry;
template <typename T>
class Family;
}  // namespace prometheus

namespace de {

enum class FrameKind { interactive = 0, rest = 1, batch = 2 };

class Metrics {
 public:
  // Upper bounds (ms) of the render-time histogram's buckets; +Inf is implied.
  static constexpr std::array<double, 12> kRenderMsBuckets{1, 2, 5, 10, 20, 50, 100, 200, 500, 1000, 2000, 5000};

  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  void frame_rendered(FrameKind kind, double render_ms, const RayCounts& rays);
  // A frame stopped before done: a newer camera came, its client went away, or the server stops.
  void frame_abandoned(FrameKind kind);
  void camera_coalesced(std::uint64_t n = 1);
  void moving_frame_preempted();
  void request(int status);

  // A value read from its owner at each scrape: a gauge, or a count that only grows (a counter).
  enum class ReadingType { gauge, counter };
  struct Reading {
    ReadingType type;
    std::string name, help;
    std::function<double()> value;
  };
  void add_reading(Reading r);

  std::string prometheus_text() const;
  std::uint64_t frames(FrameKind kind) const;
  std::uint64_t frames_abandoned(FrameKind kind) const;
  std::uint64_t cameras_coalesced() const;
  std::uint64_t moving_frames_preempted() const;

  class Readings;

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  std::array<prometheus::Counter*, 3> frames_{};
  std::array<prometheus::Counter*, 3> abandoned_{};  // by frame kind
  std::array<prometheus::Counter*, 3> rays_{};       // primary, shadow, ao
  prometheus::Counter* coalesced_ = nullptr;
  prometheus::Counter* preempted_ = nullptr;
  prometheus::Histogram* render_ms_ = nullptr;
  prometheus::Family<prometheus::Counter>* requests_ = nullptr;  // by status
  std::unique_ptr<Readings> readings_;
};

}  // namespace de
