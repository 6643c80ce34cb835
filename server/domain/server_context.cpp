#include "server/domain/server_context.h"

namespace de {

std::shared_ptr<const Dataset> find_dataset(const ServerContext& ctx, const std::string& name) {
  const auto d = ctx.catalog.find(name);
  if (!d) throw NotFound("dataset", "no data set named '" + name + "'");
  if (const auto bad = d->error()) throw InvalidField("dataset", "data set '" + name + "' cannot be read: " + *bad);
  return d;
}

std::shared_ptr<const CachedScene> scene_for(ServerContext& ctx, const SceneRequest& r) {
  const auto d = find_dataset(ctx, r.dataset);
  try {
    return ctx.scenes.get(d, r.elements, r.tubelets);
  } catch (const DeeError& e) {
    throw InvalidField("dataset", e.what());
  }
}

void check_image_size(const ServerLimits& limits, int width, int height) {
  if (std::int64_t(width) * height > limits.max_pixels) {
    throw TooLarge("width", std::to_string(width) + "x" + std::to_string(height) + " is over this server's limit of " +
                                std::to_string(limits.max_pixels) + " pixels an image");
  }
}

}  // namespace de
