// cpp-httplib's server with the connection handling a server open to a network needs and
// Debian's cpp-httplib (0.11.4) lacks: a cap on the connections one address may hold open, a
// deadline for receiving each whole request (its read timeout restarts with every byte, so a
// client sending a byte a second held a worker thread for ever), a way for a handler to drop the
// connection after its answer (a refused body is never read, so the connection cannot be
// reused), and a way for a long handler to notice that its client went away. It replaces only
// the per-connection loop; parsing and routing stay cpp-httplib's.
#pragma once

#include <httplib.h>

#include <chrono>
#include <map>
#include <mutex>
#include <string>

namespace de {

struct ConnectionLimits {
  int per_address = 32;           // open connections from one client address
  int request_seconds = 10;       // to receive one request, head and body
  int keep_alive_seconds = 5;     // an idle connection waits this long for its next request
  int keep_alive_requests = 100;  // requests on one connection
};

class GuardedHttpServer : public httplib::Server {
 public:
  explicit GuardedHttpServer(ConnectionLimits limits);

  // For handlers, about the connection of the request they answer (on its thread):
  // whether the client has closed its side or the connection broke;
  static bool client_gone();
  // that the connection is closed after this answer (the rest of the request is not read).
  static void close_after_response();

 private:
  bool process_and_close_socket(socket_t sock) override;
  bool admit(const std::string& address);
  void release(const std::string& address);

  const ConnectionLimits limits_;
  std::mutex lock_;
  std::map<std::string, int> open_;  // by address
};

}  // namespace de
