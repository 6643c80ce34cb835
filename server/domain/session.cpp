#include "server/domain/session.h"

#include <algorithm>
#include <cmath>

namespace de {

Session::Session(std::string id, std::uint64_t number, RenderService& renders, Metrics& metrics, const Clock& clock,
                 std::optional<SceneRequest> scene, CameraChoice camera, SessionSettings settings)
    : id_(std::move(id)), number_(number), renders_(renders), metrics_(metrics), clock_(clock), scene_(std::move(scene)),
      camera_(camera), settings_(settings), last_active_(clock.now()) {
  if (scene_) renders_.check_dataset(scene_->dataset);
  renders_.check_image_size(settings_.render.width, settings_.render.height);
  renders_.check_work(settings_.render, 1);
}

void Session::handle(const ClientMessage& m) {
  using Kind = ClientMessage::Kind;
  if (m.kind == Kind::scene) renders_.check_dataset(m.scene->dataset);  // before anything changes
  if (m.kind == Kind::settings) {
    renders_.check_image_size(m.settings->render.width, m.settings->render.height);
    renders_.check_work(m.settings->render, 1);
  }
  std::lock_guard<std::mutex> g(lock_);
  last_active_ = clock_.now();
  switch (m.kind) {
    case Kind::camera:
      ++cameras_received_;
      if (m.seq < seq_) {  // older than one already taken: it can only be stale
        metrics_.camera_coalesced();
        return;
      }
      if (dirty_ && (scheduled_ || in_flight_)) metrics_.camera_coalesced();  // replaces one not yet rendered
      seq_ = m.seq;
      camera_ = m.camera;
      preempt();
      break;
    case Kind::scene:
      scene_ = m.scene;
      moving_quality_.forget();
      break;
    case Kind::settings:
      settings_ = *m.settings;
      moving_quality_.forget();
      break;
    case Kind::close:
      closed_ = true;
      stop_running();
      break;
  }
  dirty_ = true;
  failed_ = false;
  kick();
}

void Session::attach(std::shared_ptr<FrameSink> sink) {
  std::shared_ptr<FrameSink> old;
  {
    std::lock_guard<std::mutex> g(lock_);
    old = std::exchange(sink_, std::move(sink));
    in_flight_ = false;  // the old sink's pending frame no longer holds the session
    dirty_ = true;       // the new client has seen nothing yet
    seq_ = 0;            // ... and counts its cameras afresh: an earlier client's seq does not hold it
    last_active_ = clock_.now();
    kick();
  }
  if (old) old->close("another client took over this session");
}

void Session::detach(const FrameSink* sink) {
  std::lock_guard<std::mutex> g(lock_);
  if (sink_.get() != sink) return;
  sink_.reset();
  in_flight_ = false;
  last_active_ = clock_.now();
  stop_running();  // no one to see it; a client that attaches again gets a frame afresh
}

void Session::close(const std::string& reason) {
  std::shared_ptr<FrameSink> sink;
  {
    std::lock_guard<std::mutex> g(lock_);
    closed_ = true;
    sink = std::move(sink_);
    stop_running();
  }
  if (sink) sink->close(reason);
}

void Session::stop_running() {
  if (running_) cancel_ = true;  // the frame ends within a tile (still frames, too, can take minutes)
}

bool Session::closed() const {
  std::lock_guard<std::mutex> g(lock_);
  return closed_;
}

bool Session::has_sink() const {
  std::lock_guard<std::mutex> g(lock_);
  return sink_ != nullptr;
}

SessionSettings Session::settings() const {
  std::lock_guard<std::mutex> g(lock_);
  return settings_;
}

Clock::time_point Session::last_active() const {
  std::lock_guard<std::mutex> g(lock_);
  return last_active_;
}

SessionDescription Session::describe() const {
  std::lock_guard<std::mutex> g(lock_);
  SessionDescription d;
  d.id = id_;
  d.connected = sink_ != nullptr;
  d.seq = seq_;
  d.frames_sent = frames_sent_;
  d.cameras_received = cameras_received_;
  d.accumulated = accumulated_;
  d.width = settings_.render.width;
  d.height = settings_.render.height;
  if (scene_) d.dataset = scene_->dataset;
  return d;
}

void Session::preempt() {
  if (!running_ || cancel_.load()) return;
  if (!running_moving_) {
    // Refinement of a camera that is no longer the newest is worth nothing, and it may take
    // long: other sessions' moving frames run between its parts (run_waiting_above).
    cancel_ = true;
    return;
  }
  if (!(expected_ms_ > 0) || preempted_last_) return;
  const double elapsed = std::chrono::duration<double, std::milli>(clock_.now() - started_).count();
  if (elapsed >= 0.5 * expected_ms_) return;  // nearly done: sooner to finish it
  cancel_ = true;
  preempted_last_ = true;
  metrics_.moving_frame_preempted();
  metrics_.camera_coalesced();  // the stopped frame's camera is never answered
}

void Session::kick() {
  if (closed_ || in_flight_ || failed_ || !sink_ || !scene_) return;
  if (!dirty_ && accumulated_ >= settings_.max_accumulation) return;  // still and sharp: nothing to send
  const Priority p = dirty_ ? Priority::interactive : Priority::refine;
  // A refinement still queued (behind a long REST render, say) is overtaken by a new camera: the
  // new task goes to the interactive queue, and the old one finds its ticket stale.
  if (scheduled_ && (running_ || p != Priority::interactive || queued_at_ == Priority::interactive)) return;
  scheduled_ = true;
  queued_at_ = p;
  queued_time_ = clock_.now();
  const std::uint64_t ticket = ++ticket_;
  std::weak_ptr<Session> self = weak_from_this();
  if (!renders_.schedule(p, number_, [self, ticket] {
        if (auto s = self.lock()) s->render_once(ticket);
      }))
    scheduled_ = false;
}

void Session::fail(const std::string& field, const std::string& message) {
  std::shared_ptr<FrameSink> sink;
  {
    std::lock_guard<std::mutex> g(lock_);
    scheduled_ = running_ = false;
    failed_ = true;
    sink = sink_;
  }
  if (sink) sink->send_text(error_message(field, message));
}

std::optional<Session::FrameTask> Session::take_frame(std::uint64_t ticket) {
  std::lock_guard<std::mutex> g(lock_);
  if (ticket != ticket_ || running_) return std::nullopt;  // overtaken by a more urgent task
  if (closed_ || !scene_) {
    scheduled_ = false;
    return std::nullopt;
  }
  running_ = true;
  FrameTask t;
  t.scene = *scene_;
  t.camera = camera_;
  t.settings = settings_;
  t.seq = seq_;
  t.moving = t.reset = dirty_;
  dirty_ = false;
  t.choice = t.moving ? moving_quality_.choose(t.settings) : MovingQuality::Choice{1, t.settings.quality};
  running_moving_ = t.moving;
  started_ = clock_.now();
  t.waited_ms = std::chrono::duration<double, std::milli>(started_ - queued_time_).count();
  expected_ms_ = t.moving ? moving_quality_.expected_ms(t.choice.scale) : 0;
  cancel_ = false;
  return t;
}

SessionFrame Session::render_frame(FrameTask& t) {
  const std::shared_ptr<const CachedScene> scene = renders_.scene(t.scene);
  // A moving frame may be rendered smaller (its chosen scale); the full-size image then starts
  // afresh with the first still frame.
  t.small = t.choice.scale < 1;
  RenderSettings rs = t.settings.render;
  rs.in_focus = t.scene.in_focus;
  if (t.small) {
    rs.width = std::max(1, int(std::lround(rs.width * t.choice.scale)));
    rs.height = std::max(1, int(std::lround(rs.height * t.choice.scale)));
  }
  std::unique_ptr<Framebuffer>& fb = t.small ? small_fb_ : fb_;
  if (!fb || fb->width() != rs.width || fb->height() != rs.height) {
    fb = std::make_unique<Framebuffer>(rs.width, rs.height);
    t.reset = true;
  }
  if (!t.small && full_image_stale_) t.reset = true;
  full_image_stale_ = t.small;
  ImageOrder order;
  order.camera = t.camera;
  // The camera is fitted to the full image's aspect, so both sizes show the same view.
  order.view_width = t.settings.render.width;
  order.view_height = t.settings.render.height;
  order.settings = rs;
  order.reset = t.reset;
  order.quality = t.choice.quality;
  order.kind = FrameKind::interactive;
  order.priority = t.moving ? Priority::interactive : Priority::refine;
  order.cancel = &cancel_;
  RenderedImage image = renders_.render(*scene, order, *fb);
  t.cost_ms = image.render_ms + image.encode_ms;
  SessionFrame frame;
  frame.header = {.seq = t.seq,
                  .render_ms = image.render_ms,
                  .encode_ms = image.encode_ms,
                  .quality = order.quality,
                  .width = rs.width,
                  .height = rs.height,
                  .accumulated = image.accumulated,
                  .camera = image.camera,
                  .color_by = rs.color_by,
                  .color_range = image.color_range};
  frame.jpeg = std::make_shared<const std::vector<unsigned char>>(std::move(image.bytes));
  if (t.settings.depth)
    frame.depth = std::make_shared<const FrameDepth>(encode_frame_depth(fb->depth().data(), fb->width(), fb->height()));
  return frame;
}

void Session::deliver(SessionFrame frame, const FrameTask& t) {
  std::shared_ptr<FrameSink> sink;
  {
    std::lock_guard<std::mutex> g(lock_);
    scheduled_ = running_ = false;
    moving_quality_.measured(t.choice.scale, t.cost_ms);
    if (t.moving) moving_quality_.waited(t.waited_ms);
    preempted_last_ = false;
    accumulated_ = t.small ? 0 : frame.header.accumulated;  // a small frame leaves the full image to do
    frame.header.still = !dirty_;
    // What kick() asks before it renders again: nothing more is sent until something changes.
    frame.header.final = frame.header.still && accumulated_ >= t.settings.max_accumulation;
    if (!sink_ || closed_) return;
    sink = sink_;
    frame.header.frame = ++frames_sent_;
    in_flight_ = true;
  }
  std::weak_ptr<Session> self = weak_from_this();
  const FrameSink* target = sink.get();
  sink->send_frame(frame, [self, target] {
    auto s = self.lock();
    if (!s) return;
    std::lock_guard<std::mutex> g(s->lock_);
    if (s->sink_.get() != target) return;  // a frame of a sink since replaced
    s->in_flight_ = false;
    s->kick();
  });
}

void Session::render_once(std::uint64_t ticket) {
  std::optional<FrameTask> task = take_frame(ticket);
  if (!task) return;
  try {
    deliver(render_frame(*task), *task);
  } catch (const RenderCancelled&) {
    // Preempted by a newer camera (or the server stops): nothing to send; the newer camera is
    // rendered next, into a framebuffer started afresh (a moving frame always resets, and a
    // stopped refinement leaves the full image stale).
    full_image_stale_ = true;
    std::lock_guard<std::mutex> g(lock_);
    scheduled_ = running_ = false;
  } catch (const DomainError& e) {
    fail(e.field(), e.text());
  } catch (const RequestError& e) {
    fail(e.field(), e.text());
  } catch (const std::exception& e) {
    fail("", e.what());
  }
  // Whatever arrived while rendering (if the frame was not sent, nothing else will kick).
  std::lock_guard<std::mutex> g(lock_);
  kick();
}

}  // namespace de
