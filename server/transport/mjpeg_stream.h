// The fallback for a single forwarded port: a session's frames as an MJPEG stream
// (multipart/x-mixed-replace) on the REST port. The HTTP thread that serves the stream waits
// in MjpegWriter for each frame, writes it, and tells the session when it has been written.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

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

// The writing side of one stream, one step each time the HTTP server asks for the next chunk.
// A still view sends nothing; every `resend` the last part is sent again, so that a client that
// went away is noticed (a failed write) and its thread freed.
class MjpegWriter {
 public:
  using Write = std::function<bool(const char* data, std::size_t size)>;
  enum class Step { going_on, ended, failed };

  explicit MjpegWriter(std::shared_ptr<MjpegSink> sink, std::chrono::milliseconds wait = std::chrono::milliseconds(500),
                       std::chrono::milliseconds resend = std::chrono::seconds(5))
      : sink_(std::move(sink)), wait_(wait), resend_(resend) {}

  // Waits up to `wait` for a frame and writes its part (or the last part again, when due).
  // ended: the session closed the stream; failed: a write failed (the client went away).
  Step next(const Write& write);

 private:
  std::shared_ptr<MjpegSink> sink_;
  const std::chrono::milliseconds wait_, resend_;
  std::string last_part_;
  std::chrono::steady_clock::time_point last_at_;
};

}  // namespace de
