// The interactive channel (Boost.Beast; Debian's cpp-httplib has no WebSocket): one connection
// per session at ws://HOST:WS_PORT/api/v1/sessions/{id}/ws?token=T. The upgrade request is
// checked before the handshake: the token and the browser's Origin (access_policy.h), and the
// session. Then text messages from the client
// (protocol/session.md) go to the session, and its frames come back as binary messages.
// Options' limits bound what a client can hold: time to send the upgrade request, connections
// in total and per address, and each connection's queue of outgoing messages.
#pragma once

#include <chrono>
#include <cstddef>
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

    // Limits that keep a hostile client from holding the server's memory or descriptors.
    // The upgrade request must arrive within this time of the connection being accepted.
    std::chrono::milliseconds handshake_timeout{10'000};
    // A connection beyond these (all open connections, those from one remote address) is
    // answered with a 503 and closed at once.
    std::size_t max_connections = 256;
    std::size_t max_connections_per_address = 32;
    // What one connection may have waiting to be sent, the message being written included. A
    // client over either limit does not read and is closed. The bytes must exceed the largest
    // frame (a few MB).
    std::size_t max_queued_messages = 256;
    std::size_t max_queued_bytes = std::size_t(32) << 20;
    // How long a closing connection may take to get its close frame out before its socket is
    // simply closed.
    std::chrono::milliseconds close_timeout{5'000};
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
