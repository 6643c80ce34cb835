// Stand-ins for what sessions and jobs depend on, driven by hand from a test on one thread:
// a render service whose scheduled tasks wait until the test runs them, a frame sink that holds
// each frame until the test releases it, and a clock that moves only when told.
#pragma once

#include <algorithm>
#include <deque>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "server/domain/clock.h"
#include "server/domain/domain_errors.h"
#include "server/domain/frame_sink.h"
#include "server/domain/render_service.h"

namespace de {

class FakeClock final : public Clock {
 public:
  time_point now() const override { return now_; }
  void advance(std::chrono::milliseconds t) { now_ += t; }

 private:
  time_point now_{std::chrono::hours(1)};
};

class FakeRenderService final : public RenderService {
 public:
  struct Task {
    Priority priority;
    std::uint64_t owner;
    std::function<void()> run;
  };

  std::set<std::string> datasets{"helix"};
  std::int64_t max_pixels = 1 << 20;
  double max_work_rays = 1e12;
  bool stopped = false;
  // When set, scene() and render() throw what it throws.
  std::function<void()> failure;
  // Called once, by the next render (to act while a frame is being rendered); a render whose
  // order's cancel flag is set by then throws RenderCancelled, as the real one does.
  std::function<void()> during_next_render;
  // What a frame "takes": render_ms of the image is this per million pixels (at least 1 ms).
  double ms_per_megapixel = 0;
  std::deque<Task> tasks;
  std::vector<ImageOrder> orders;  // every image rendered, in order

  void check_dataset(const std::string& name) override {
    if (!datasets.count(name)) throw NotFound("dataset", "no data set named '" + name + "'");
  }
  void check_image_size(int width, int height) const override {
    if (std::int64_t(width) * height > max_pixels) throw TooLarge("width", "too many pixels");
  }
  void check_work(const RenderSettings& s, int frames) const override {
    if (double(s.width) * s.height * max_rays_per_pixel(s) * frames > max_work_rays)
      throw TooLarge("accumulate", "too much work");
  }
  bool schedule(Priority priority, std::uint64_t owner, std::function<void()> task) override {
    if (stopped) return false;
    tasks.push_back({priority, owner, std::move(task)});
    return true;
  }
  std::shared_ptr<const CachedScene> scene(const SceneRequest&) override {
    if (failure) failure();
    return std::make_shared<const CachedScene>();
  }
  RenderedImage render(const CachedScene&, const ImageOrder& order, Framebuffer& fb) override {
    if (failure) failure();
    if (auto hook = std::exchange(during_next_render, nullptr)) hook();
    orders.push_back(order);
    if (order.cancel && order.cancel->load()) throw RenderCancelled();
    if (order.reset) fb.reset();
    for (int i = 0; i < order.accumulate; ++i) fb.finish_frame();
    RenderedImage out;
    out.bytes = {0xFF, 0xD8, 0xFF, 0xD9};
    out.render_ms = std::max(1.0, ms_per_megapixel * 1e-6 * double(order.settings.width) * double(order.settings.height));
    out.accumulated = fb.frames();
    out.camera = order.camera.camera;
    return out;
  }

  // Runs the oldest queued task; false if there is none.
  bool run_next() {
    if (tasks.empty()) return false;
    Task t = std::move(tasks.front());
    tasks.pop_front();
    t.run();
    return true;
  }
  // Runs tasks until none is queued; returns how many ran.
  int run_all() {
    int n = 0;
    while (run_next()) ++n;
    return n;
  }
};

class FakeFrameSink final : public FrameSink {
 public:
  std::vector<FrameHeader> frames;
  std::vector<std::shared_ptr<const FrameDepth>> depths;  // each frame's depth section, if any
  std::deque<std::function<void()>> unwritten;            // done() of each frame not yet "written"
  std::vector<std::string> texts;
  std::optional<std::string> closed;

  void send_frame(const SessionFrame& frame, std::function<void()> done) override {
    frames.push_back(frame.header);
    depths.push_back(frame.depth);
    unwritten.push_back(std::move(done));
  }
  void send_text(const std::string& json) override { texts.push_back(json); }
  void close(const std::string& reason) override { closed = reason; }

  // The oldest unwritten frame has been written.
  void write_one() {
    auto done = std::move(unwritten.front());
    unwritten.pop_front();
    done();
  }
};

}  // namespace de
