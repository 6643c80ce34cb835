// Where a session's frames go: a WebSocket connection or an MJPEG stream.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "protocol/cpp/session_messages.h"

namespace de {

struct SessionFrame {
  FrameHeader header;
  std::shared_ptr<const std::vector<unsigned char>> jpeg;
  std::shared_ptr<const FrameDepth> depth;  // when the session's settings ask for it (WebSocket only)
};

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Sends the frame; calls done() once it has been written (the session then may render again).
  virtual void send_frame(const SessionFrame& frame, std::function<void()> done) = 0;
  // A JSON message to the client (errors; WebSocket only).
  virtual void send_text(const std::string& json) = 0;
  // Ends the connection with a reason the client can show.
  virtual void close(const std::string& reason) = 0;
};

}  // namespace de
