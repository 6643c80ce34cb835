#include "server/domain/session_manager.h"

#include "server/domain/domain_errors.h"
#include "server/domain/random_id.h"

namespace de {

SessionManager::SessionManager(RenderService& renders, Metrics& metrics, const Clock& clock, const ServerLimits& limits)
    : renders_(renders), metrics_(metrics), clock_(clock), limits_(limits) {}

std::shared_ptr<Session> SessionManager::create(std::optional<SceneRequest> scene, CameraChoice camera,
                                                SessionSettings settings) {
  expire_idle();
  std::lock_guard<std::mutex> g(lock_);
  if (int(sessions_.size()) >= limits_.max_sessions) {
    throw Busy("sessions", "this server already has its maximum of " + std::to_string(limits_.max_sessions) + " sessions");
  }
  const std::string id = random_hex_id();
  auto s = std::make_shared<Session>(id, next_number_++, renders_, metrics_, clock_, std::move(scene), camera, settings);
  sessions_[id] = s;
  return s;
}

std::shared_ptr<Session> SessionManager::find(const std::string& id) const {
  std::lock_guard<std::mutex> g(lock_);
  const auto it = sessions_.find(id);
  return it == sessions_.end() || it->second->closed() ? nullptr : it->second;
}

bool SessionManager::close(const std::string& id, const std::string& reason) {
  std::shared_ptr<Session> s;
  {
    std::lock_guard<std::mutex> g(lock_);
    const auto it = sessions_.find(id);
    if (it == sessions_.end()) return false;
    s = it->second;
    sessions_.erase(it);
  }
  s->close(reason);
  return true;
}

void SessionManager::close_all(const std::string& reason) {
  std::map<std::string, std::shared_ptr<Session>> all;
  {
    std::lock_guard<std::mutex> g(lock_);
    all.swap(sessions_);
  }
  for (auto& [id, s] : all) s->close(reason);
}

std::size_t SessionManager::expire_idle() {
  const auto now = clock_.now();
  const auto limit = std::chrono::seconds(limits_.idle_session_seconds);
  std::vector<std::shared_ptr<Session>> gone;
  {
    std::lock_guard<std::mutex> g(lock_);
    for (auto it = sessions_.begin(); it != sessions_.end();) {
      const bool idle = !it->second->has_sink() && now - it->second->last_active() > limit;
      if (it->second->closed() || idle) {
        gone.push_back(it->second);
        it = sessions_.erase(it);
      } else {
        ++it;
      }
    }
  }
  for (auto& s : gone) s->close("idle for too long");
  return gone.size();
}

std::vector<std::shared_ptr<Session>> SessionManager::list() const {
  std::lock_guard<std::mutex> g(lock_);
  std::vector<std::shared_ptr<Session>> out;
  for (const auto& [id, s] : sessions_)
    if (!s->closed()) out.push_back(s);  // closed by their client, not yet swept
  return out;
}

std::size_t SessionManager::count() const { return list().size(); }

}  // namespace de
