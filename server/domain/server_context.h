// What the parts of the server share: the data, the scene cache, the scheduler, the metrics and
// the limits every request is checked against; plus the error type the HTTP layer turns into a
// 4xx answer with a JSON body naming the field.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "protocol/cpp/json_fields.h"
#include "protocol/cpp/render_request.h"
#include "server/domain/dataset_catalog.h"
#include "server/domain/metrics.h"
#include "server/domain/render_scheduler.h"
#include "server/domain/scene_cache.h"

namespace de {

// A request error with its HTTP status (RequestError alone means 400).
class ApiError : public RequestError {
 public:
  ApiError(int status, std::string field, const std::string& message) : RequestError(std::move(field), message), status_(status) {}
  int status() const { return status_; }

 private:
  int status_;
};

struct ServerLimits {
  std::int64_t max_pixels = 4096 * 4096;      // width × height of one image
  int max_sessions = 64;
  std::size_t max_body_bytes = 1 << 20;
  int max_job_frames = 3600;
  int max_jobs = 64;                          // kept (queued, running or finished)
  int idle_session_seconds = 600;             // a session with no client for this long is closed
};

struct ServerContext {
  DatasetCatalog& catalog;
  SceneCache& scenes;
  RenderScheduler& scheduler;
  Metrics& metrics;
  ServerLimits limits;
};

// The data set a request names: 404 naming "dataset" if there is none, 422 if its file is bad.
std::shared_ptr<const Dataset> find_dataset(const ServerContext& ctx, const std::string& name);
// The scene a request selects (404 naming "elements" for an unknown id).
std::shared_ptr<const CachedScene> scene_for(ServerContext& ctx, const SceneRequest& r);
// 413 naming "width" if the image is over the pixel cap.
void check_image_size(const ServerContext& ctx, int width, int height);

}  // namespace de
