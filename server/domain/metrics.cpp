#include "server/domain/metrics.h"

#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/histogram.h>
#include <prometheus/metric_family.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

namespace de {

// The values owners keep, as prometheus-cpp collects them: one family of one sample each.
class Metrics::Readings : public prometheus::Collectable {
 public:
  void add(Reading r) {
    std::lock_guard<std::mutex> g(lock_);
    readings_.push_back(std::move(r));
  }

  std::vector<prometheus::MetricFamily> Collect() const override {
    std::lock_guard<std::mutex> g(lock_);
    std::vector<prometheus::MetricFamily> out;
    for (const Reading& r : readings_) {
      prometheus::MetricFamily family;
      family.name = r.name;
      family.help = r.help;
      prometheus::ClientMetric sample;
      if (r.type == ReadingType::counter) {
        family.type = prometheus::MetricType::Counter;
        sample.counter.value = r.value();
      } else {
        family.type = prometheus::MetricType::Gauge;
        sample.gauge.value = r.value();
      }
      family.metric.push_back(sample);
      out.push_back(std::move(family));
    }
    return out;
  }

 private:
  mutable std::mutex lock_;
  std::vector<Reading> readings_;
};

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()), readings_(std::make_unique<Readings>()) {
  auto& frames =
      prometheus::BuildCounter().Name("de_frames_total").Help("Frames rendered, by what asked for them.").Register(*registry_);
  static const char* kFrameKinds[] = {"interactive", "rest", "batch"};
  for (int k = 0; k < 3; ++k) frames_[std::size_t(k)] = &frames.Add({{"kind", kFrameKinds[k]}});
  auto& abandoned = prometheus::BuildCounter()
                        .Name("de_frames_abandoned_total")
                        .Help(
                            "Frames stopped before done (a newer camera came, the client went away, or the server stops), by "
                            "what asked for them.")
                        .Register(*registry_);
  for (int k = 0; k < 3; ++k) abandoned_[std::size_t(k)] = &abandoned.Add({{"kind", kFrameKinds[k]}});
  auto& rays = prometheus::BuildCounter().Name("de_rays_total").Help("Rays traced, by kind.").Register(*registry_);
  static const char* kRayKinds[] = {"primary", "shadow", "ao"};
  for (int k = 0; k < 3; ++k) rays_[std::size_t(k)] = &rays.Add({{"kind", kRayKinds[k]}});
  coalesced_ = &prometheus::BuildCounter()
                    .Name("de_camera_messages_coalesced_total")
                    .Help("Camera messages replaced by a newer one before being rendered.")
                    .Register(*registry_)
                    .Add({});
  preempted_ = &prometheus::BuildCounter()
                    .Name("de_moving_frames_preempted_total")
                    .Help("Moving frames stopped before half done because a newer camera arrived.")
                    .Register(*registry_)
                    .Add({});
  render_ms_ = &prometheus::BuildHistogram()
                    .Name("de_render_milliseconds")
                    .Help("Time to render one frame (all kinds).")
                    .Register(*registry_)
                    .Add({}, prometheus::Histogram::BucketBoundaries(kRenderMsBuckets.begin(), kRenderMsBuckets.end()));
  requests_ =
      &prometheus::BuildCounter().Name("de_http_requests_total").Help("HTTP requests answered, by status.").Register(*registry_);
}

Metrics::~Metrics() = default;

void Metrics::frame_rendered(FrameKind kind, double render_ms, const RayCounts& rays) {
  frames_[std::size_t(kind)]->Increment();
  rays_[0]->Increment(double(rays.primary));
  rays_[1]->Increment(double(rays.shadow));
  rays_[2]->Increment(double(rays.ao));
  render_ms_->Observe(render_ms);
}

void Metrics::frame_abandoned(FrameKind kind) { abandoned_[std::size_t(kind)]->Increment(); }

void Metrics::camera_coalesced(std::uint64_t n) { coalesced_->Increment(double(n)); }

void Metrics::moving_frame_preempted() { preempted_->Increment(); }

void Metrics::request(int status) { requests_->Add({{"status", std::to_string(status)}}).Increment(); }

void Metrics::add_reading(Reading r) { readings_->add(std::move(r)); }

std::string Metrics::prometheus_text() const {
  std::vector<prometheus::MetricFamily> families = registry_->Collect();
  for (auto& f : readings_->Collect()) families.push_back(std::move(f));
  return prometheus::TextSerializer().Serialize(families);
}

std::uint64_t Metrics::frames(FrameKind kind) const { return std::uint64_t(frames_[std::size_t(kind)]->Value()); }

std::uint64_t Metrics::frames_abandoned(FrameKind kind) const { return std::uint64_t(abandoned_[std::size_t(kind)]->Value()); }

std::uint64_t Metrics::cameras_coalesced() const { return std::uint64_t(coalesced_->Value()); }

std::uint64_t Metrics::moving_frames_preempted() const { return std::uint64_t(preempted_->Value()); }

}  // namespace de
