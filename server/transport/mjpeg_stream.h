// The fallback for a single forwarded port: a session's frames as an MJPEG stream
// (multipart/x-mixed-replace) on the REST port. The HTTP thread that serves the stream waits
// here for each frame and tells the session when it has been written.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>

#include "server/domain/frame_sink.h"

namespace de {

class MjpegSink : public FrameSink {
 public:
  void send_frame(const SessionFrame& frame, std::function<void()> done) override;
  void send_text(const std::string&) override {}  // a JPEG stream has no place for messages
  void close(const std::string& reason) override;

  // Waits up to `timeout` for the next frame. Returns the frame, or nullopt on timeout or once
  // closed (then closed() is true).
  std::optional<SessionFrame> next(std::chrono::milliseconds timeout, std::function<void()>& done);
  bool closed() const;

 private:
  mutable std::mutex lock_;
  std::condition_variable ready_;
  std::optional<SessionFrame> frame_;
  std::function<void()> done_;
  bool closed_ = false;
};

// One part of the stream: boundary, headers (type, length, the frame header as X-Frame), JPEG.
std::string mjpeg_part(const SessionFrame& frame);
inline constexpr const char* kMjpegBoundary = "deframe";

}  // namespace de
