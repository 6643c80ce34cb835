// An interactive session (protocol/session.md): the newest camera a client sent, its scene and
// settings, and a framebuffer that accumulates while the camera is still. The session renders
// only when it has something new to show and its previous frame has left (one frame in flight):
// cameras that arrive meanwhile replace each other, so a fast client gets fewer frames, never
// stale ones, and the next frame always answers the newest camera. While the camera moves,
// frames are made to fit a time budget (moving_quality.h), and a newer camera stops a moving
// frame that is not yet half done, and any refinement. Once still, it sends sharper frames
// (accumulated, higher JPEG quality) up to its limit, then stops sending.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "protocol/cpp/responses.h"
#include "protocol/cpp/session_messages.h"
#include "server/domain/clock.h"
#include "server/domain/frame_sink.h"
#include "server/domain/metrics.h"
#include "server/domain/moving_quality.h"
#include "server/domain/render_service.h"

namespace de {

class Session : public std::enable_shared_from_this<Session> {
 public:
  // Throws what RenderService's checks throw for a data set or an image size that cannot be used.
  Session(std::string id, std::uint64_t number, RenderService& renders, Metrics& metrics, const Clock& clock,
          std::optional<SceneRequest> scene, CameraChoice camera, SessionSettings settings);

  const std::string& id() const { return id_; }
  // Applies a client message. Throws a DomainError for a scene or settings that cannot be used
  // (nothing changes then).
  void handle(const ClientMessage& m);
  // The sink frames go to (replacing and closing any earlier one); a session without one does
  // not render.
  void attach(std::shared_ptr<FrameSink> sink);
  // Detaching the sink, or closing the session, stops the frame being rendered.
  void detach(const FrameSink* sink);
  void close(const std::string& reason);
  bool closed() const;
  bool has_sink() const;
  SessionSettings settings() const;

  SessionDescription describe() const;
  Clock::time_point last_active() const;

 private:
  void kick();          // with lock_ held: schedules a render if one is due
  void preempt();       // with lock_ held: stops a refinement in progress, or a moving frame not yet half done
  void stop_running();  // with lock_ held: stops the frame being rendered, whatever it is
  // A render task's frame, in three steps: what to render, taken under the lock (nothing when
  // the task was overtaken or the session closed); the image, rendered without it; the frame,
  // handed to the sink under it.
  struct FrameTask {
    SceneRequest scene;
    CameraChoice camera;
    SessionSettings settings;
    std::uint64_t seq = 0;
    bool moving = false, reset = false;
    MovingQuality::Choice choice;
    double waited_ms = 0;  // in the queue
    bool small = false;    // rendered below full size (a moving frame)
    double cost_ms = 0;    // render and encoding, once rendered
  };
  void render_once(std::uint64_t ticket);
  std::optional<FrameTask> take_frame(std::uint64_t ticket);
  SessionFrame render_frame(FrameTask& t);
  void deliver(SessionFrame frame, const FrameTask& t);
  void fail(const std::string& field, const std::string& message);

  const std::string id_;
  const std::uint64_t number_;  // the scheduler's owner id
  RenderService& renders_;
  Metrics& metrics_;
  const Clock& clock_;

  mutable std::mutex lock_;
  std::optional<SceneRequest> scene_;
  CameraChoice camera_;
  std::uint64_t seq_ = 0;
  SessionSettings settings_;
  bool dirty_ = true;       // something changed since the last frame: start a new image
  bool scheduled_ = false;  // a render is queued or running
  bool running_ = false;    // ... and it is running
  Priority queued_at_ = Priority::interactive;
  Clock::time_point queued_time_;  // when the render task was queued
  std::uint64_t ticket_ = 0;       // of the render task that counts: one replaced by a more urgent one does nothing
  bool in_flight_ = false;         // a frame was handed to the sink and is not written yet
  bool failed_ = false;            // the last render failed: wait for a new message
  bool closed_ = false;
  int accumulated_ = 0;  // frames in the current image
  std::uint64_t frames_sent_ = 0, cameras_received_ = 0;
  std::shared_ptr<FrameSink> sink_;
  Clock::time_point last_active_;
  MovingQuality moving_quality_;  // what frames cost: the moving frame's scale and quality
  // The frame being rendered, when it is a moving one: since when, how long it should take (0:
  // unknown), and the flag that stops it.
  bool running_moving_ = false;
  Clock::time_point started_;
  double expected_ms_ = 0;
  std::atomic<bool> cancel_{false};
  // The last moving frame was stopped: the next one runs to its end, so that cameras arriving
  // faster than frames (60 a second against 40 ms frames) cannot stop every frame.
  bool preempted_last_ = false;
  // Touched only by the render task (scheduled_ keeps it to one at a time).
  std::unique_ptr<Framebuffer> fb_, small_fb_;  // full size; moving frames below it
  bool full_image_stale_ = false;               // fb_ does not show the newest camera
};

}  // namespace de
