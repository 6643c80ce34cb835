// The open interactive sessions: created at a client's request, found by id (a random 128-bit
// hex string, unguessable by other clients), closed at its request, by the server's shutdown, or
// after being left without a client for the idle limit.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/domain/server_limits.h"
#include "server/domain/session.h"

namespace de {

class SessionManager {
 public:
  // limits: max_sessions and idle_session_seconds.
  SessionManager(RenderService& renders, Metrics& metrics, const Clock& clock, const ServerLimits& limits);

  // Throws Busy (naming "sessions") at the session cap, or what Session throws.
  std::shared_ptr<Session> create(std::optional<SceneRequest> scene, CameraChoice camera, SessionSettings settings);
  std::shared_ptr<Session> find(const std::string& id) const;
  bool close(const std::string& id, const std::string& reason);
  void close_all(const std::string& reason);
  // Closes sessions left without a client for longer than the idle limit; returns how many.
  std::size_t expire_idle();
  std::vector<std::shared_ptr<Session>> list() const;
  std::size_t count() const;

 private:
  RenderService& renders_;
  Metrics& metrics_;
  const Clock& clock_;
  const ServerLimits limits_;
  mutable std::mutex lock_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::uint64_t next_number_ = 1;
};

}  // namespace de
