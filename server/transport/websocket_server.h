// The interactive channel (Boost.Beast; Debian's cpp-httplib has no WebSocket): one connection
// per session at ws://HOST:WS_PORT/api/v1/sessions/{id}/ws?token=T. The upgrade request is
// checked before the handshake: the token and the browser's Origin (access_policy.h), and the
// session. Then text messages from the client
// (protocol/session.md) go to the session, and its frames come back as binary messages.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/domain/session_manager.h"
#include "server/transport/access_policy.h"

namespace de {

class WebSocketServer {
 public:
  struct Options {
    std::string host = "127.0.0.1";
    int port = 8081;  // 0: any free port
  };
  WebSocketServer(Options options, SessionManager& sessions, const AccessPolicy& access);
  ~WebSocketServer();

  // Binds (throws std::runtime_error naming the address) and starts serving on its own thread.
  void start();
  int port() const;
  // Closes every connection with `reason` (close code 1001, going away) and stops.
  void stop(const std::string& reason);
  std::size_t connections() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace de
