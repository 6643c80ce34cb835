// The open interactive sessions: created by POST /sessions, found by id (a random 128-bit
// hex string, unguessable by other clients), closed by DELETE, by the client, by the server's
// shutdown, or after being left without a client for the idle limit.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/domain/session.h"

namespace de {

class SessionManager {
 public:
  explicit SessionManager(ServerContext& ctx);

  // Throws ApiError 429 (naming "sessions") at the session cap, or what Session throws.
  std::shared_ptr<Session> create(std::optional<SceneRequest> scene, CameraChoice camera, SessionSettings settings);
  std::shared_ptr<Session> find(const std::string& id) const;
  bool close(const std::string& id, const std::string& reason);
  void close_all(const std::string& reason);
  // Closes sessions left without a client for longer than the idle limit; returns how many.
  std::size_t expire_idle();
  std::vector<std::shared_ptr<Session>> list() const;
  std::size_t count() const;

 private:
  ServerContext& ctx_;
  mutable std::mutex lock_;
  std::map<std::string, std::shared_ptr<Session>> sessions_;
  std::uint64_t next_number_ = 1;
};

// 32 hex digits from the system's random source.
std::string random_hex_id();

}  // namespace de
