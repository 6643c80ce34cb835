// What the parts of the server share: the data, the scene cache, the scheduler, the metrics and
// the limits every request is checked against.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "protocol/cpp/render_request.h"
#include "server/domain/dataset_catalog.h"
#include "server/domain/domain_errors.h"
#include "server/domain/metrics.h"
#include "server/domain/render_scheduler.h"
#include "server/domain/scene_cache.h"
#include "server/domain/server_limits.h"

namespace de {

struct ServerContext {
  DatasetCatalog& catalog;
  SceneCache& scenes;
  RenderScheduler& scheduler;
  Metrics& metrics;
  ServerLimits limits;
};

// The data set a request names. Throws NotFound naming "dataset" if there is none,
// InvalidField if its file cannot be read.
std::shared_ptr<const Dataset> find_dataset(const ServerContext& ctx, const std::string& name);
// The scene a request selects. Throws what find_dataset throws, NotFound naming "elements" for
// an unknown id, InvalidField naming "dataset" for a file that fails while being read.
std::shared_ptr<const CachedScene> scene_for(ServerContext& ctx, const SceneRequest& r);
// Throws TooLarge naming "width" if the image is over the pixel cap.
void check_image_size(const ServerLimits& limits, int width, int height);
// Throws TooLarge (naming "accumulate", or "ao_samples" for one frame) if `frames` frames of
// these settings could trace more rays than the work limit.
void check_work(const ServerLimits& limits, const RenderSettings& settings, int frames);

}  // namespace de
